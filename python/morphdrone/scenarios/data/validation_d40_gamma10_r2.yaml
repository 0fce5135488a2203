# One of the 972 validation scenarios (paper VI.B), as get_scenario() builds it.
schema: 1
name: validation:d=40,gamma=10,r=2,v=10,pitch=0
description: 'Validation scenario (paper VI.B): apex (40 m at 10 deg), end on the x axis at 78.78 m, two
  spheres of radius 2 m mid-leg; start at 10 m/s, pitch 0 deg.'
knots: 110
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
- knot: 55
  position:
    value: [39.39231012048832, 6.945927106677213, 0.0]
    tolerance: [0.1, 0.1, 0.1]
- knot: 110
  position:
    value: [78.78462024097664, 0.0, 0.0]
    tolerance: [0.1, 0.1, 0.1]
  velocity:
    value: [10.0, 0.0, 0.0]
    weight: 5.0
  velocity_frame: body
obstacles:
- type: sphere
  center: [19.69615506024416, 3.4729635533386065, 0.0]
  radius: 2.0
- type: sphere
  center: [59.088465180732484, 3.4729635533386065, 0.0]
  radius: 2.0
