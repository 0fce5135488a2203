# A custom morphing drone (schema: docs/design.md). One twist (incidence) joint per wing, on a
# wing of aspect ratio 4.0, one of the aspect ratios with a shipped aerodynamic model
# (1.0, 1.5, ..., 5.0). Every value below lies on the co-design grid of the paper's Table I.
name: my_drone
wing:
  chord: 0.25                # m
  aspect_ratio: 4.0          # span of ONE wing / chord: each wing is 1.0 m long
  x: -0.35                   # m, wing root behind the nose
  z: 0.02                    # m, above the fuselage axis
  roll: 6                    # deg, static orientation of the right wing (positive: anhedral)
  pitch: -4                  # deg, negative raises the leading edge (positive incidence)
  yaw: 2                     # deg
joints:                      # from the fuselage outwards, the same chain on both wings
  - {kind: twist, servomotor: XC330-M181-T}
propulsion_unit: Hypetrain Blaster 2207 2450Kv Gemfan 5040
controller_weight: 10        # psi: cost = psi * time + energy
