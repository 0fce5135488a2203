# A hand-written scenario showing every feature of the schema (docs/scenarios.md).
# Load it with morphdrone.scenarios.load_scenario("path/to/example_custom.yaml").
schema: 1
name: example-climb-turn
description: Climb over a sphere, turn left through a window, finish level heading north.
knots: 80
initial:                       # state at knot 0; omitted fields are zero
  position: [0, 0, 0]          # m, world frame (z up)
  attitude_deg: [0, 3, 0]      # roll, pitch, yaw in degrees
  velocity: [11, 0, 0]         # m/s, WORLD frame
  # angular_velocity: [0, 0, 0]  rad/s, world frame
  # joint_positions: null        null = all joints at zero
environment:                   # every key optional; these are the defaults except the wind
  wind: [-1, 0.5, 0]
  air_density: 1.225
  air_viscosity: 1.8375e-5
  gravity: 9.81
checkpoints:                   # strictly increasing knots in 1..knots, the last one at knots
- knot: 40
  position: {value: [30, 5, 6], tolerance: [2, 2, 1]}   # hard: within +-tolerance per axis
  orientation: {value: [-20, 0, 20], weight: 0.01}       # soft, degrees: weight * squared error
- knot: 80
  position: {value: [45, 30, 6], tolerance: 0.5}        # a scalar tolerance applies to all axes
  velocity: {value: [10, 0, 0], tolerance: [1, 0.5, 0.5]}
  velocity_frame: body                                   # velocity target in body axes
  angular_velocity: {value: [0, 0, 0], weight: 1.0}      # rad/s, world frame
obstacles:
- {type: sphere, center: [15, 0, 0], radius: 3}
- {type: cylinder, center: [40, 15], radius: 2}        # infinite, vertical axis; center is (x, y)
- {type: half_space, normal: [0, 0, 1], offset: -2}    # allowed: normal . x >= offset (z >= -2)
