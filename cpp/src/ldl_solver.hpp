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
// [x, s, c, d] (primal variables, slacks, equality and inequality multipliers): the multiplier
// rows get a small negative static regularisation, which makes every pivot of the constraint
// block nonzero whatever the elimination order; Ipopt's iterative refinement on the
// unregularised system removes its effect on the step. The inertia comes from the signs of D
// (Sylvester), so Ipopt's inertia correction works as with MUMPS. A zero pivot is reported as
// a singular matrix, which Ipopt answers by perturbing the system.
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
  bool IncreaseQuality() override { return false; }  // no pivoting to tighten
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
  Eigen::SparseMatrix<double> matrix_;  // lower triangle, column major, full diagonal
  // the supernodal factorisation, unless SolveOptions::ldl_factorization = "simplicial"
  bool use_simplicial_ = false;
  SupernodalLdl supernodal_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldl_;
  bool factor_ok_ = false;
  int negative_pivots_ = 0;
};

}  // namespace morphdrone
