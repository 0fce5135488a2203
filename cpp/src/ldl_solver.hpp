// A sparse LDL^T linear solver for Ipopt's augmented (KKT) system, plugged in through Ipopt's
// SparseSymLinearSolverInterface (linear_solver = "ldl" in SolveOptions).
//
// Why: with MUMPS two thirds of a slalom solve went into the linear solver (~17 ms per iteration
// for a 12k-row KKT whose factor has only ~160k nonzeros: MUMPS' multifrontal bookkeeping costs
// more than the arithmetic). A simplicial LDL^T (Eigen) with the fill-reducing ordering computed
// once factors the same matrix in ~3 ms (measured with other jobs on the machine); our supernodal
// LDL^T (supernodal_ldl.hpp, same ordering and pivots) in ~2.6 ms, and the three-joint designs'
// denser factor (opt4) in ~7.2 ms against ~13 ms.
//
// It does not pivot, so it relies on the block layout Ipopt's StdAugSystemSolver assembles,
// [x, s, c, d] (primal variables, slacks, equality and inequality multipliers), in two ways:
// - the multiplier rows get a small negative static regularisation, which makes every pivot of
//   the constraint block nonzero whatever the elimination order; Ipopt's iterative refinement on
//   the unregularised system removes its effect on the step;
// - a dynamic regularisation (SupernodalLdl::set_pivot_control) catches the pivots that are tiny
//   relative to their row (|d| <= threshold * the row's largest input magnitude) and replaces
//   each by a signed delta, - for a multiplier row and + for a primal one: the sign the pivot
//   has in a quasi-definite matrix. They are counted (LdlStatistics::perturbed_pivots).
// What the solver reports, so that Ipopt's own inertia correction works as with MUMPS:
// - the inertia is the count of negative pivots (Sylvester), a wrong count for Ipopt's
//   SYMSOLVER_WRONG_INERTIA;
// - SYMSOLVER_SINGULAR when a pivot is null (its remaining row is numerically zero as well: the
//   matrix is singular) or a primal pivot had to be perturbed (the Hessian block is singular in
//   this order), and for a non-finite pivot; Ipopt then perturbs the system itself (delta_c on
//   the multiplier rows, delta_w on the Hessian) and asks again. Perturbed multiplier pivots are
//   accepted: they are the multiplier block's regularisation, which refinement undoes.
// IncreaseQuality raises the threshold (1e-14, then 1e-12 up to 1e-6; a perturbed pivot gets
// max(1e-10, threshold) times its row's magnitude): more pivots are caught, and the factor's
// entries are bounded by 1 / that. It returns false once the threshold is at its largest (and
// always for the simplicial factorisation, which has only the static regularisation and reports
// an exactly zero pivot as singular).
#pragma once

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "ipopt_ldl.hpp"  // LdlStatistics
#include "supernodal_ldl.hpp"

// Ipopt's plug-in interface (not among the headers Ipopt 3.11 installs; see
// cmake/IpoptPluginHeaders.cmake)
#include "IpSparseSymLinearSolverInterface.hpp"

namespace morphdrone {

class LdlSolver final : public Ipopt::SparseSymLinearSolverInterface {
 public:
  // The NLP's equality and inequality constraint counts locate the multiplier rows. `options`
  // gives SolveOptions' ldl_* fields (factorisation, relaxation, the matrix dump), checked by
  // solve().
  LdlSolver(int n_equalities, int n_inequalities, const SolveOptions& options = SolveOptions{},
            LdlStatistics* statistics = nullptr);

  bool InitializeImpl(const Ipopt::OptionsList& options, const std::string& prefix) override;
  Ipopt::ESymSolverStatus InitializeStructure(Ipopt::Index dim, Ipopt::Index nonzeros,
                                              const Ipopt::Index* ia,
                                              const Ipopt::Index* ja) override;
  double* GetValuesArrayPtr() override { return values_.data(); }
  Ipopt::ESymSolverStatus MultiSolve(bool new_matrix, const Ipopt::Index* ia,
                                     const Ipopt::Index* ja, Ipopt::Index nrhs, double* rhs_vals,
                                     bool check_NegEVals, Ipopt::Index numberOfNegEVals) override;
  Ipopt::Index NumberOfNegEVals() const override { return negative_pivots_; }
  bool IncreaseQuality() override;
  // true once this solver could not help any more: it refused a structure or a matrix (fatal
  // error) or was asked for more quality at its largest threshold. optimize_with_ldl then
  // reruns a failed attempt with MUMPS.
  bool gave_up() const { return gave_up_; }
  double pivot_threshold() const;  // the dynamic regularisation's current threshold
  bool ProvidesInertia() const override { return true; }
  EMatrixFormat MatrixFormat() const override { return CSR_Format_0_Offset; }

 private:
  Ipopt::ESymSolverStatus factorize();

  int n_equalities_, n_inequalities_;
  LdlStatistics* statistics_;  // may be null
  SupernodalLdl::Relaxation relaxation_;
  std::string dump_prefix_;  // SolveOptions::ldl_dump_kkt
  int dim_ = 0, first_multiplier_row_ = 0;
  std::vector<double> values_;       // Ipopt writes the matrix here (its CSR order)
  std::vector<int> position_;        // Ipopt's entry k -> entry of matrix_
  std::vector<int> diagonal_;        // row -> its diagonal entry in matrix_
  // distinct_: no two of Ipopt's entries land on one entry of matrix_; added_: the entries
  // (diagonals) none lands on
  bool distinct_ = false;
  std::vector<int> added_;
  Eigen::SparseMatrix<double> matrix_;  // lower triangle, column major, full diagonal
  // the supernodal factorisation, unless SolveOptions::ldl_factorization = "simplicial"
  bool use_simplicial_ = false;
  SupernodalLdl supernodal_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldl_;
  bool factor_ok_ = false;
  int negative_pivots_ = 0;
  std::vector<signed char> expected_sign_;  // row -> +1 (x, s) or -1 (c, d)
  int quality_level_ = 0;  // index into the thresholds (ldl_solver.cpp)
  bool gave_up_ = false;
};

}  // namespace morphdrone
