# Three servomotors per wing: dihedral, sweep and incidence (twist), from the fuselage outwards.
# The first servomotor is fixed to the fuselage; each next one rides on the link before it.
name: dihedral_sweep_twist
wing:
  chord: 0.3
  aspect_ratio: 2.5
  x: -0.3
  z: 0.01
  roll: 10
  pitch: -4
  yaw: -2
joints:
  - {kind: dihedral, servomotor: XM430-W210}
  - {kind: sweep, servomotor: XC330-M288-T}
  - {kind: twist, servomotor: XL330-M288-T}
propulsion_unit: DYS Samguk Shu Gemfan 5055 Hulkie
controller_weight: 75
aero_models:
  fuselage: null   # null: the shipped model; or a path (relative to this file) to a fitted model
  wing: null
catalog: null      # optional user catalog file (servomotors / propulsion_units), see docs/design.md
