# A drone without morphing: the wings are fixed to the fuselage (no joints).
name: rigid_wing
wing:
  chord: 0.25        # m
  aspect_ratio: 3.0  # span of one wing / chord -> 0.75 m per wing
  x: -0.3            # m, wing root behind the nose
  z: 0.0             # m, base z up
  roll: -4           # deg, static orientation of the right wing (the left one mirrors it)
  pitch: -4          # deg, negative pitch = leading edge up (positive incidence)
  yaw: 0             # deg
joints: []
propulsion_unit: T-LF40 2450kv T-5150R propeller
controller_weight: 20
