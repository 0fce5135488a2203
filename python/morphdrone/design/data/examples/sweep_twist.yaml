# Two servomotors per wing: sweep at the root, then incidence (twist) on the swept link.
name: sweep_twist
wing:
  chord: 0.2
  aspect_ratio: 4.5
  x: -0.35
  z: -0.02
  roll: 8
  pitch: -6
  yaw: 4
joints:
  - {kind: sweep, servomotor: XC330-T288-T}
  - {kind: twist, servomotor: XL330-M288-T}
propulsion_unit: T-LF40 2450kv T-5150R propeller
controller_weight: 50
