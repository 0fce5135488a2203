# A small co-design (run-file schema: docs/codesign.md) over a narrow design space around the
# custom design of examples/custom_design, with a user catalog. 8 designs x 2 generations over two
# slalom missions: at most 24 designs and 48 trajectory optimisations.
name: small
population: 8                  # a multiple of 4
generations: 2                 # offspring generations after the initial population
crossover_probability: 0.9
mutation_probability: 1/15
seed: 1
scenarios:                     # built-in names or scenario YAML files (relative to this file)
  - slalom:v=10,pitch=0
  - slalom:v=12,pitch=0
screening: all                 # a design that fails the first mission is not flown through the next
precheck: true                 # a design that cannot fly level at 8-14 m/s is failed without a solve
initial_designs: [../custom_design/my_drone.yaml]   # must lie in the design space below
solver:                        # any SolveOptions field (docs/optimiser.md)
  max_iterations: 200
  retry: false
design_space:
  catalog: my_catalog.yaml     # extends the shipped catalogs (relative to this file)
  chord: [0.2, 0.25]           # a list of values, or {min, max, step}
  aspect_ratio: [4.0, 4.5]     # each needs a wing aerodynamic model (shipped: 1.0, 1.5, ..., 5.0)
  x: [-0.35]
  z: [0.02]
  roll: [6]
  pitch: [-6, -4]
  yaw: [2]
  joint_kinds: [fixed, twist]  # per joint slot: no joint, or an incidence joint
  joint_slots: 1
  servomotors: [XC330-M181-T, my-servo-light]
  propulsion_units: [Hypetrain Blaster 2207 2450Kv Gemfan 5040, my-propulsion-4N]
  controller_weights: [10, 50]
