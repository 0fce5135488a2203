# The co-design slalom of the paper (VI.A), as get_scenario("slalom:v=10,pitch=0") builds it.
schema: 1
name: slalom:v=10,pitch=0
description: Slalom between two infinite vertical cylinders of radius 4 m at x = 20 and 40 m over the
  ground z >= -2 m; start at 10 m/s, pitch 0 deg; finish at (60, 0, 0) at 10 m/s (paper VI.A).
knots: 90
initial:
  position: [0.0, 0.0, 0.0]
  attitude_deg: [0.0, 0.0, 0.0]
  velocity: [10.0, 0.0, 0.0]
  angular_velocity: [0.0, 0.0, 0.0]
  joint_positions: null
environment:
  wind: [-1.0, 0.0, 0.0]
  air_density: 1.225
  air_viscosity: 1.8375e-05
  gravity: 9.81
checkpoints:
- knot: 30
  position:
    value: [20.0, 6.0, 0.0]
    tolerance: [4.0, 4.0, 4.0]
- knot: 60
  position:
    value: [40.0, -6.0, 0.0]
    tolerance: [4.0, 4.0, 4.0]
- knot: 90
  position:
    value: [60.0, 0.0, 0.0]
    tolerance: [0.1, 0.1, 0.1]
  velocity:
    value: [10.0, 0.0, 0.0]
    tolerance: [0.1, 0.1, 0.1]
  velocity_frame: world
obstacles:
- type: cylinder
  center: [20.0, 0.0]
  radius: 4.0
- type: cylinder
  center: [40.0, 0.0]
  radius: 4.0
- type: half_space
  normal: [0.0, 0.0, 1.0]
  offset: -2.0
