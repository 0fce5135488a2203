// A persistent trajectory optimiser: built once for a model and a scenario's structure, then
// re-solved with a new initial state, new model parameters, a scenario of the same structure or
// a warm start, without rebuilding the transcription (its sparsity, row order and variable maps)
// or the Ipopt application.
//
//   morphdrone::Solver solver(model, scenario, limits, options);
//   morphdrone::Trajectory first = solver.solve();       // from the initial guess
//   solver.set_initial_state(next_state);                 // new numbers, same structure
//   morphdrone::Trajectory second = solver.solve();      // from the previous solution
//
// Thread safety: a Solver is not thread safe. Use one Solver per thread; different Solver objects
// may solve at the same time on different threads (as the free solve() may).
#pragma once

#include <memory>
#include <string>

#include "morphdrone/problem.hpp"

namespace morphdrone {

class Solver {
 public:
  // Where solve() starts.
  enum class Start {
    // the last solve's returned point and multipliers (a primal-dual warm start); the initial
    // guess when there is none yet (the first solve, or after reset())
    previous,
    // the initial guess of the current scenario (problem.hpp's solve() without a warm start)
    guess,
  };

  // Validates as solve() does (throws std::invalid_argument naming the field) and builds the
  // transcription for this model and scenario.
  Solver(const Model& model, const Scenario& scenario, const Limits& limits,
         const SolveOptions& options = {});
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  // A new initial state (the same structure, new numbers), validated against the scenario and
  // limits like the constructor's. The previous solution stays the start of Start::previous.
  void set_initial_state(const InitialState& initial);
  // New model parameters (python/morphdrone/model/parameters.py's packing of the same variant).
  // Throws std::invalid_argument naming the expected and given size when they differ, or for a
  // non-finite entry. The scenario's environment still overwrites the environment block.
  void set_parameters(const Eigen::VectorXd& parameters);
  // New limits (the same joint count), validated like the constructor's: another design of the
  // same variant has its own servos and propulsion unit.
  void set_limits(const Limits& limits);
  // A scenario of the same structure: the same knots, the same checkpoints (knots, which
  // quantities each has, hard or soft, velocity axes) and the same obstacles (count and shape,
  // in order). Its numbers (targets, tolerances, weights, obstacle positions and sizes, initial
  // state, environment) may all differ. Throws std::invalid_argument naming the first
  // difference otherwise; build a new Solver for another structure.
  void set_scenario(const Scenario& scenario);

  // One trajectory optimisation, with everything problem.hpp's solve() does (the initial-state
  // check, the retry returning the best attempt, the CPU limit, the statistics). Never throws
  // for a solver failure: the result says so.
  Trajectory solve(Start start = Start::previous);
  // From a given trajectory of this structure (its variables, and its multipliers when they
  // have this problem's sizes). Throws std::invalid_argument when its variables do not have
  // this problem's shape (nx x (knots + 1)).
  Trajectory solve(const Trajectory& warm_start);

  // Forgets the last result: the next Start::previous starts from the guess.
  void reset();
  // Whether a solve has run since construction or reset().
  bool has_last() const;
  // The last solve's result; throws std::logic_error when there is none (has_last()).
  const Trajectory& last() const;

  const Model& model() const;
  const Scenario& scenario() const;
  const Limits& limits() const;
  const SolveOptions& options() const;

 private:
  friend Trajectory solve(const Model&, const Scenario&, const Limits&, const SolveOptions&,
                          const Trajectory*);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace morphdrone
