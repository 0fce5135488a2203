# The paper's search as closely as this tool can run it (paper VI.A and its published code):
# 100 designs x 100 generations, single-point crossover 0.9 at gene-group boundaries, uniform
# mutation 1/15 per gene, a random first generation, the five slalom scenarios, the full design
# space of Table I with both catalogs, the paper's cost (psi * time + energy) and the paper's
# Ipopt convergence settings. Every design flies every scenario, one attempt each, no shortcut.
# What still differs (our aerodynamic models, our transcription and linear solver, the exact
# Hessian), and the options of the `paper-fast` preset that trade this for speed: docs/presets.md.
# Slow: at the iteration counts of a paper-fast run this is tens of hours on two cores.
name: paper
population: 100
generations: 100
crossover_probability: 0.9
mutation_probability: 1/15
seed: 1
# the published code's order (the order changes no fitness without screening)
scenarios:
  - slalom:v=8,pitch=0
  - slalom:v=10,pitch=0
  - slalom:v=12,pitch=0
  - slalom:v=10,pitch=5
  - slalom:v=10,pitch=-5
# The published code's Ipopt settings that decide when a TO has converged, and its one attempt of
# at most 1000 iterations without a CPU-time limit (max_cpu_time 1e6 s: a TO is bounded by its
# iterations). A TO counts as flown at Ipopt's "acceptable" level, as there: CasADi's success flag
# is true for Solved_To_Acceptable_Level. No joint-acceleration cost: the paper's objective.
solver:
  tolerance: 1.0e-3
  acceptable_tolerance: 1.0
  acceptable_is_success: true
  max_iterations: 1000
  max_cpu_time: 1.0e+6
  retry: false
  max_restoration_iterations: 0
  joint_acceleration_weight: 0.0
  ipopt: {dual_inf_tol: 1000.0, compl_inf_tol: 1.0e-2, constr_viol_tol: 1.0e-4,
          acceptable_iter: 2, acceptable_compl_inf_tol: 1.0}
# each child solved from our initial guess (the published code had no warm start)
warm_start: false
screening: false
precheck: false
initial_designs: []
failure_value: 1000000.0
design_space:
  x: {min: -0.4, max: -0.1, step: 0.05}
  z: {min: -0.03, max: 0.03, step: 0.01}
  roll: {min: -10, max: 10, step: 2}
  pitch: {min: -10, max: 10, step: 2}
  yaw: {min: -10, max: 10, step: 2}
  chord: {min: 0.1, max: 0.4, step: 0.05}
  aspect_ratio: {min: 2, max: 5, step: 0.5}
  joint_kinds: [fixed, dihedral, sweep, twist]
  joint_slots: 3
  servomotors: all
  propulsion_units: all
  controller_weights: [1, 5, 10, 20, 50, 75, 100]
