# One servomotor per wing, actuating the wing incidence (twist).
name: twist
wing:
  chord: 0.2
  aspect_ratio: 4.0
  x: -0.35
  z: 0.02
  roll: 6
  pitch: -6
  yaw: 2
joints:
  - {kind: twist, servomotor: XC330-M181-T}
propulsion_unit: Hypetrain Blaster 2207 2450Kv Gemfan 5040
controller_weight: 10
