# A custom mission (schema: docs/scenarios.md): fly 50 m round a sphere that sits on the straight
# path, pass a gate 5 m to the left, and arrive level at 10 m/s. The default environment (a 1 m/s
# head wind, sea-level air) applies since `environment` is left out.
schema: 1
name: sphere-and-gate
description: Round a 3 m sphere on the path, through a gate, then level at 10 m/s.
knots: 60                      # N: knots 0..60; the solver picks the time steps
initial:
  position: [0, 0, 0]          # m, world frame, z up
  attitude_deg: [0, 0, 0]      # roll, pitch, yaw [deg]
  velocity: [10, 0, 0]         # m/s, world frame
checkpoints:
- knot: 30                     # the gate: within +-1 m of (25, 5, 0) on each axis
  position: {value: [25, 5, 0], tolerance: 1.0}
- knot: 60                     # the end: within +-0.2 m, at 10 m/s forward (+-0.5 m/s)
  position: {value: [50, 0, 0], tolerance: 0.2}
  velocity: {value: [10, 0, 0], tolerance: 0.5}
  velocity_frame: body
obstacles:
- {type: sphere, center: [15, 0, 0], radius: 3}        # on the straight line from the start
- {type: half_space, normal: [0, 0, 1], offset: -2}    # the ground: z >= -2 m is allowed
