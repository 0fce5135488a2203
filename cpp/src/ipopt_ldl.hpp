// Ipopt with our LDL^T linear solver (ldl_solver.hpp), selected by SolveOptions::linear_solver
// = "ldl". Kept apart from the solver class so that solve.cpp needs none of Ipopt's plug-in
// headers, which a build may lack (then ldl_solver_unavailable.cpp is built instead).
#pragma once

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <mutex>
#include <string>

#include "morphdrone/problem.hpp"  // ldl_solver_available()

namespace morphdrone {

// What the linear solver did, added to by each solve (all its attempts).
struct LdlStatistics {
  int factorizations = 0;
  double seconds = 0.0;  // analysis, factorisations and solves
  bool kkt_dumped = false;  // SolveOptions::ldl_dump_kkt: the first matrix is written
  // pivots replaced by the dynamic regularisation, summed over the factorisations
  int perturbed_pivots = 0;
  int quality_increases = 0;  // IncreaseQuality calls that raised the threshold
  int mumps_fallbacks = 0;    // runs redone with MUMPS (optimize_with_ldl)
};

// app.OptimizeTNLP(nlp) with the LDL^T solver in place of Ipopt's own linear solvers. The NLP's
// equality and inequality constraint counts locate the multiplier rows; `options` gives the
// ldl_* fields (checked by solve()). Throws std::runtime_error when the build has no LDL^T
// solver.
//
// When the run fails for numerical reasons (Ipopt's Error_In_Step_Computation, or a failure after
// the LDL^T refused a matrix or ran out of quality increases), it is run again with
// linear_solver = "mumps" from the same start (the x, z and lambda the first run was given),
// the count goes to statistics->mumps_fallbacks and the first one in the process prints a
// warning on stderr. The app's linear_solver option is restored afterwards.
Ipopt::ApplicationReturnStatus optimize_with_ldl(Ipopt::IpoptApplication& app,
                                                 const Ipopt::SmartPtr<Ipopt::TNLP>& nlp,
                                                 int n_equalities, int n_inequalities,
                                                 const SolveOptions& options,
                                                 LdlStatistics* statistics = nullptr);

// Debian's MUMPS (5.5, sequential) keeps module-level state (its load-balancing arrays): two
// MUMPS factorisations at once in one process crash it ("Attempt to DEALLOCATE unallocated
// 'load_flops'", test_ldl_solver.cpp's thread test without this). Every Ipopt run with MUMPS in
// morphdrone holds this lock: threads then take turns for MUMPS, and run in parallel with our
// LDL^T or another of Ipopt's linear solvers.
inline std::mutex& mumps_mutex() {
  static std::mutex mutex;
  return mutex;
}

// app.OptimizeTNLP(nlp) with Ipopt's own linear solver (the app's linear_solver option), holding
// mumps_mutex() when that is MUMPS.
inline Ipopt::ApplicationReturnStatus optimize_with_ipopt_solver(
    Ipopt::IpoptApplication& app, const Ipopt::SmartPtr<Ipopt::TNLP>& nlp) {
  std::string linear_solver;
  app.Options()->GetStringValue("linear_solver", linear_solver, "");
  if (linear_solver != "mumps" && !linear_solver.empty()) return app.OptimizeTNLP(nlp);
  const std::lock_guard<std::mutex> lock(mumps_mutex());  // unset: Ipopt's default, MUMPS here
  return app.OptimizeTNLP(nlp);
}

}  // namespace morphdrone
