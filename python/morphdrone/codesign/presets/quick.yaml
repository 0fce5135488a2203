# A short search to try the tool, the default of `morphdrone codesign`: the paper-fast preset made
# small, 24 designs x 6 generations (at most 168 designs, 840 solves) over the five slalom
# scenarios and the full design space of the paper (docs/presets.md).
name: quick
population: 24
generations: 6
crossover_probability: 0.9
mutation_probability: 1/15
seed: 1
# Flown in this order (screening: all): the nominal slalom, then the others by how often designs
# that fly the nominal one fail them (in an 8-generation paper-fast run 108 of 136 such designs
# failed pitch +5 deg, 40 pitch -5 deg, 40 at 12 m/s, 7 at 8 m/s). The order changes no fitness.
scenarios:
  - slalom:v=10,pitch=0
  - slalom:v=10,pitch=5
  - slalom:v=10,pitch=-5
  - slalom:v=12,pitch=0
  - slalom:v=8,pitch=0
# Bounded by iterations rather than CPU time, so that a loaded machine gives the same results,
# and one attempt: most random designs cannot fly the slalom and would otherwise cost 2 x 60 s of
# CPU time each. The flying examples need 40-125 iterations, opt1-opt4 29-180 on these five
# scenarios (bench/bench_replay.py mixed, docs/optimiser.md).
# An attempt also ends after 30 iterations in a row in restoration (where a design that cannot
# fly spends its budget): on the paper-fast preset's first 4 generations the same 635 solves and
# front in 19% less time; on the quick preset the same front (docs/presets.md).
# A TO also ends, as a success, once it is as feasible as a converged one (Ipopt's default
# constr_viol_tol, 1e-4) and its objective has changed by less than 1e-4 (relative) in each of
# 5 iterations: a slow solve spends most of its iterations creeping towards the optimum with the
# Hessian perturbed (docs/optimiser.md). On 280 missions of a paper-fast run: 15-16 % fewer
# iterations, the same missions solved (one more), objective within 1.3e-4 of the converged one
# at the 90th percentile and 0.4 % at worst (docs/presets.md).
# A small cost on the joint accelerations, 0.01 (s_ddot / s_ddot_max)^2 per knot and joint:
# without it they ride their bounds bang-bang, and Ipopt moves the switching knots about one per
# iteration. On 320 missions of a paper-fast run: 7-14 % fewer iterations, 283 solved against
# 281, energy 0.14-0.22 % off in the median (docs/optimiser.md, "Joint accelerations").
solver:
  joint_acceleration_weight: 0.01
  max_iterations: 200
  retry: false
  max_restoration_iterations: 30
  acceptable_is_success: true
  acceptable_tolerance: 1.0
  ipopt: {acceptable_iter: 5, acceptable_constr_viol_tol: 1.0e-4, acceptable_obj_change_tol: 1.0e-4,
          acceptable_compl_inf_tol: 1.0e-3}
# Children are solved cold, from our initial guess, not from a parent's trajectory: replayed on
# 60 warm-started solves of a paper-fast run, cold took 131 s against 163 s with the same 45
# successes (bench/bench_replay.py RUN --mode warm-start), and the paper-fast preset's
# generations 4-7 took 27 % less (docs/decisions.md). A design's result then no longer depends on
# its parents.
warm_start: false
# The scenarios are flown one after the other over the generation's new designs; a design that
# fails one is not flown through the later ones, which count as failed (a design that fails any
# scenario is dominated by every design that flies all five). On the paper-fast preset's
# generations 4-8: 171-214 s per generation against 236-336 s screening on the first scenario
# only; this
# preset's small generations take as long either way (185 s against 181 s in all).
screening: all
# A design that cannot fly level at the mission's speeds +- 2 m/s (morphdrone trim) is judged
# failed without a TO (docs/codesign.md).
precheck: true
# Generation 0 starts from the three shipped examples (which fly these missions) and 21 random
# designs: random designs of this space rarely fly the slalom (0 of 24 with seed 1), and a search
# with no design that flies has no front to improve.
initial_designs: [twist, sweep_twist, dihedral_sweep_twist]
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
