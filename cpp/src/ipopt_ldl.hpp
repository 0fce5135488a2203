// Ipopt with our LDL^T linear solver (ldl_solver.hpp), selected by SolveOptions::linear_solver
// = "ldl". Kept apart from the solver class so that solve.cpp needs none of Ipopt's plug-in
// headers, which a build may lack (then ldl_solver_unavailable.cpp is built instead).
#pragma once

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include "morphdrone/problem.hpp"  // ldl_solver_available()

namespace morphdrone {

// Where the linear solver's time went, added to by each solve.
struct LdlStatistics {
  int factorizations = 0;
  double seconds = 0.0;  // analysis, factorisations and solves
  bool kkt_dumped = false;  // SolveOptions::ldl_dump_kkt: the first matrix is written
};

// app.OptimizeTNLP(nlp) with the LDL^T solver in place of Ipopt's own linear solvers. The NLP's
// equality and inequality constraint counts locate the multiplier rows; `options` gives the
// ldl_* fields (checked by solve()). Throws std::runtime_error when the build has no LDL^T
// solver.
Ipopt::ApplicationReturnStatus optimize_with_ldl(Ipopt::IpoptApplication& app,
                                                 const Ipopt::SmartPtr<Ipopt::TNLP>& nlp,
                                                 int n_equalities, int n_inequalities,
                                                 const SolveOptions& options,
                                                 LdlStatistics* statistics = nullptr);

}  // namespace morphdrone
