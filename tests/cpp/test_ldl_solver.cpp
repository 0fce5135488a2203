// The LDL^T linear solver on small augmented systems [x, s, c, d] as Ipopt assembles them,
// against dense Eigen solves: well-posed, rank-deficient, singular and ill-conditioned ones, its
// quality levels, and the fallback to MUMPS of optimize_with_ldl.
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "ipopt_ldl.hpp"
#include "ldl_solver.hpp"

namespace {

using morphdrone::LdlSolver;

// The upper triangle of a dense symmetric matrix as the 0-offset CSR Ipopt hands over (zeros
// left out, except on the diagonal when keep_diagonal).
struct Csr {
  std::vector<int> ia, ja;
  std::vector<double> values;
};

Csr upper_csr(const Eigen::MatrixXd& a, bool keep_diagonal) {
  Csr out;
  out.ia.push_back(0);
  for (int r = 0; r < a.rows(); ++r) {
    for (int c = r; c < a.cols(); ++c)
      if (a(r, c) != 0.0 || (keep_diagonal && r == c)) {
        out.ja.push_back(c);
        out.values.push_back(a(r, c));
      }
    out.ia.push_back(static_cast<int>(out.ja.size()));
  }
  return out;
}

// [H + D_x, 0, J_c^T, J_d^T; 0, D_s, 0, -I; J_c, 0, 0, 0; J_d, -I, 0, 0]
Eigen::MatrixXd augmented(const Eigen::MatrixXd& h, const Eigen::MatrixXd& jc,
                          const Eigen::MatrixXd& jd, const Eigen::VectorXd& ds) {
  const int n = h.rows(), mc = jc.rows(), md = jd.rows();
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n + 2 * md + mc, n + 2 * md + mc);
  k.topLeftCorner(n, n) = h;
  k.block(n, n, md, md) = ds.asDiagonal();
  k.block(n + md, 0, mc, n) = jc;
  k.block(n + md + mc, 0, md, n) = jd;
  k.block(n + md + mc, n, md, md) = -Eigen::MatrixXd::Identity(md, md);
  return k.selfadjointView<Eigen::Lower>();
}

struct Problem {
  Eigen::MatrixXd kkt;
  int mc, md;
};

Problem random_problem(int n, int mc, int md, double hessian_shift, unsigned seed) {
  std::srand(seed);
  Eigen::MatrixXd r = Eigen::MatrixXd::Random(n, n);
  Eigen::MatrixXd h = r * r.transpose() / n + hessian_shift * Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd jc = Eigen::MatrixXd::Random(mc, n), jd = Eigen::MatrixXd::Random(md, n);
  // sparse-ish constraint rows, as in a transcription
  for (int i = 0; i < mc; ++i)
    for (int j = 0; j < n; ++j)
      if ((i + j) % 3 == 0) jc(i, j) = 0.0;
  Eigen::VectorXd ds = Eigen::VectorXd::Random(md).cwiseAbs().array() + 0.1;
  return {augmented(h, jc, jd, ds), mc, md};
}

// The structure, then the values, as TSymLinearSolver hands them over.
bool prepare(LdlSolver& solver, const Csr& csr) {
  const int dim = static_cast<int>(csr.ia.size()) - 1;
  if (solver.InitializeStructure(dim, csr.ja.size(), csr.ia.data(), csr.ja.data()) !=
      Ipopt::SYMSOLVER_SUCCESS)
    return false;
  std::copy(csr.values.begin(), csr.values.end(), solver.GetValuesArrayPtr());
  return true;
}

// Iterative refinement on the unregularised matrix, as Ipopt does after every solve: returns
// the relative residual after `steps` corrections.
double refined_residual(LdlSolver& solver, const Csr& csr, const Eigen::MatrixXd& kkt,
                        const Eigen::VectorXd& b, Eigen::VectorXd& x, int steps) {
  for (int i = 0; i < steps; ++i) {
    Eigen::VectorXd r = b - kkt * x;
    solver.MultiSolve(false, csr.ia.data(), csr.ja.data(), 1, r.data(), false, 0);
    x += r;
  }
  return (kkt * x - b).norm() / b.norm();
}

}  // namespace

TEST(LdlSolver, SolvesAugmentedSystemWithItsInertia) {
  const Problem p = random_problem(12, 4, 3, 0.5, 1);
  const int dim = p.kkt.rows();
  const Csr csr = upper_csr(p.kkt, false);
  LdlSolver solver(p.mc, p.md);
  ASSERT_TRUE(prepare(solver, csr));
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(dim, -1.0, 2.0);
  Eigen::VectorXd x = b;
  // a convex problem: one negative eigenvalue per multiplier row
  ASSERT_EQ(solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 1, x.data(), true, p.mc + p.md),
            Ipopt::SYMSOLVER_SUCCESS);
  EXPECT_EQ(solver.NumberOfNegEVals(), p.mc + p.md);
  // the static regularisation of the multiplier rows costs accuracy; Ipopt's iterative
  // refinement recovers it
  EXPECT_LT((p.kkt * x - b).norm() / b.norm(), 1e-4);
  EXPECT_LT(refined_residual(solver, csr, p.kkt, b, x, 3), 1e-12);
  const Eigen::VectorXd exact = p.kkt.fullPivLu().solve(b);
  EXPECT_LT((x - exact).norm() / exact.norm(), 1e-10);
}

TEST(LdlSolver, ReportsWrongInertiaOfANonConvexHessian) {
  // H = R R^T / n - 3 I is negative definite: more negative eigenvalues than multipliers
  const Problem p = random_problem(10, 2, 2, -3.0, 2);
  const int dim = p.kkt.rows();
  const Csr csr = upper_csr(p.kkt, false);
  LdlSolver solver(p.mc, p.md);
  ASSERT_TRUE(prepare(solver, csr));
  Eigen::VectorXd x = Eigen::VectorXd::Ones(dim);
  EXPECT_EQ(solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 1, x.data(), true, p.mc + p.md),
            Ipopt::SYMSOLVER_WRONG_INERTIA);
  // Sylvester: the pivots' signs are the eigenvalues' signs
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(p.kkt);
  EXPECT_EQ(solver.NumberOfNegEVals(), (eig.eigenvalues().array() < 0).count());
}

TEST(LdlSolver, NewValuesOnTheSamePatternAndSeveralRightHandSides) {
  const Problem p = random_problem(9, 3, 2, 1.0, 3);
  const Problem q = random_problem(9, 3, 2, 2.0, 4);  // other values, same dimensions
  const int dim = p.kkt.rows();
  // the pattern Ipopt gives is the union; entries that are zero in one matrix stay in it
  Eigen::MatrixXd pattern = p.kkt.cwiseAbs() + q.kkt.cwiseAbs();
  Csr csr = upper_csr(pattern, true);
  LdlSolver solver(p.mc, p.md);
  ASSERT_TRUE(prepare(solver, csr));
  for (const Problem* m : {&p, &q}) {
    for (int r = 0; r < dim; ++r)
      for (int k = csr.ia[r]; k < csr.ia[r + 1]; ++k) solver.GetValuesArrayPtr()[k] = m->kkt(r, csr.ja[k]);
    Eigen::MatrixXd b = Eigen::MatrixXd::Random(dim, 2), x = b;
    ASSERT_EQ(solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 2, x.data(), false, 0),
              Ipopt::SYMSOLVER_SUCCESS);
    for (int j = 0; j < 2; ++j) {
      Eigen::VectorXd xj = x.col(j);
      EXPECT_LT((m->kkt * xj - b.col(j)).norm() / b.col(j).norm(), 1e-4);
      EXPECT_LT(refined_residual(solver, csr, m->kkt, b.col(j), xj, 3), 1e-12);
    }
  }
}

TEST(LdlSolver, ZeroRowIsSingular) {
  Problem p = random_problem(6, 2, 1, 1.0, 5);
  const int dim = p.kkt.rows();
  p.kkt.row(0).setZero();  // a primal variable that appears nowhere
  p.kkt.col(0).setZero();
  const Csr csr = upper_csr(p.kkt, false);
  LdlSolver solver(p.mc, p.md);
  ASSERT_TRUE(prepare(solver, csr));
  Eigen::VectorXd x = Eigen::VectorXd::Ones(dim);
  EXPECT_EQ(solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 1, x.data(), false, 0),
            Ipopt::SYMSOLVER_SINGULAR);
}

TEST(LdlSolver, RejectsDimensionsThatCannotHoldTheMultipliers) {
  const std::vector<int> ia = {0, 1, 2}, ja = {0, 1};
  LdlSolver solver(2, 1);  // needs at least 2 + 2 * 1 + 1 rows
  EXPECT_EQ(solver.InitializeStructure(2, 2, ia.data(), ja.data()), Ipopt::SYMSOLVER_FATAL_ERROR);
}

namespace {

// [H, A^T; A, -delta I]: equality constraints only, as Ipopt assembles them with its own
// perturbation delta_c on the multiplier rows (0 until it suspects singularity)
Eigen::MatrixXd equality_kkt(const Eigen::MatrixXd& h, const Eigen::MatrixXd& a, double delta) {
  const int n = h.rows(), m = a.rows();
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n + m, n + m);
  k.topLeftCorner(n, n) = h;
  k.bottomLeftCorner(m, n) = a;
  k.topRightCorner(n, m) = a.transpose();
  k.bottomRightCorner(m, m) = -delta * Eigen::MatrixXd::Identity(m, m);
  return k;
}

int negative_eigenvalues(const Eigen::MatrixXd& k) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(k);
  return static_cast<int>((eig.eigenvalues().array() < 0).count());
}

// Ipopt's measure of a solution's quality (PDFullSpaceSolver::ComputeResidualRatio, in the max
// norm): residual / (solution + right-hand side)
double residual_ratio(const Eigen::MatrixXd& k, const Eigen::VectorXd& x,
                      const Eigen::VectorXd& b) {
  return (k * x - b).lpNorm<Eigen::Infinity>() /
         (x.lpNorm<Eigen::Infinity>() + b.lpNorm<Eigen::Infinity>());
}

// Ipopt's iterative refinement (at most 10 steps, as its max_refinement_steps) until the residual
// ratio is below 1e-10 (its residual_ratio_max); returns the ratio reached
double refine_like_ipopt(LdlSolver& solver, const Csr& csr, const Eigen::MatrixXd& k,
                         const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  for (int i = 0; i < 10 && residual_ratio(k, x, b) > 1e-10; ++i) {
    Eigen::VectorXd r = b - k * x;
    solver.MultiSolve(false, csr.ia.data(), csr.ja.data(), 1, r.data(), false, 0);
    x += r;
  }
  return residual_ratio(k, x, b);
}

}  // namespace

TEST(LdlSolver, DependentConstraintRowsWithAConsistentRightHandSide) {
  // rank-deficient A (row 2 = row 0 + row 1, row 4 = 2 row 3): the exact KKT matrix is singular
  // but the system with a right-hand side in its range has solutions; the static regularisation
  // of the multiplier rows factors it with the inertia of the regularised matrix, and refinement
  // finds a solution, with Ipopt's delta_c and without
  std::srand(21);
  const int n = 8, m = 5;
  Eigen::MatrixXd r = Eigen::MatrixXd::Random(n, n);
  const Eigen::MatrixXd h = r * r.transpose() / n + Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(m, n);
  a.row(2) = a.row(0) + a.row(1);
  a.row(4) = 2.0 * a.row(3);
  for (const double delta : {0.0, 1e-8}) {
    const Eigen::MatrixXd k = equality_kkt(h, a, delta);
    const Csr csr = upper_csr(k, false);
    LdlSolver solver(m, 0);
    ASSERT_TRUE(prepare(solver, csr));
    const Eigen::VectorXd b = k * Eigen::VectorXd::LinSpaced(n + m, 1.0, 2.0);  // in the range
    Eigen::VectorXd x = b;
    ASSERT_EQ(solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 1, x.data(), true, m),
              Ipopt::SYMSOLVER_SUCCESS)
        << "delta_c = " << delta;
    EXPECT_EQ(solver.NumberOfNegEVals(), m);
    EXPECT_LT(refine_like_ipopt(solver, csr, k, b, x), 1e-10) << "delta_c = " << delta;
  }
}

TEST(LdlSolver, InertiaWithAHessianIndefiniteOnTheNullSpace) {
  // H = diag(1, -1, 1, 1) with one constraint x1 = 0: H is indefinite, but positive definite on
  // the null space of A, so the KKT matrix has the inertia Ipopt wants (n, m, 0) whatever the
  // order. With a constraint that leaves the negative direction free (x0 = 0), it has one
  // negative eigenvalue too many, which must be reported as wrong inertia.
  const Eigen::MatrixXd h = Eigen::Vector4d(1.0, -1.0, 1.0, 1.0).asDiagonal();
  Eigen::MatrixXd good(1, 4), bad(1, 4);
  good << 0.0, 1.0, 0.0, 0.0;
  bad << 1.0, 0.0, 0.0, 0.0;
  for (const bool convex_on_null_space : {true, false}) {
    const Eigen::MatrixXd k = equality_kkt(h, convex_on_null_space ? good : bad, 0.0);
    const Csr csr = upper_csr(k, true);
    LdlSolver solver(1, 0);
    ASSERT_TRUE(prepare(solver, csr));
    Eigen::VectorXd x = Eigen::VectorXd::Ones(5);
    const Ipopt::ESymSolverStatus status =
        solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 1, x.data(), true, 1);
    EXPECT_EQ(solver.NumberOfNegEVals(), negative_eigenvalues(k));
    if (convex_on_null_space) {
      EXPECT_EQ(status, Ipopt::SYMSOLVER_SUCCESS);
      EXPECT_LT(residual_ratio(k, x, Eigen::VectorXd::Ones(5)), 1e-10);
    } else {
      EXPECT_EQ(status, Ipopt::SYMSOLVER_WRONG_INERTIA);
    }
  }
}

TEST(LdlSolver, ZeroHessianPivotsGoToIpoptsHessianPerturbation) {
  // H = 0 (an LP's KKT) and x0 in one constraint only, so that AMD eliminates it first: its
  // pivot is exactly zero, although the matrix is not singular (A square, full rank). The
  // solver perturbs it, counts it and reports the matrix singular in this order; with the
  // Hessian perturbation delta_w that Ipopt answers with, it factors with the inertia (n, n)
  // and refinement solves the perturbed system.
  std::srand(22);
  const int n = 12;
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n) + 3.0 * Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if ((i * 7 + j) % 4 != 0 && i != j) a(i, j) = 0.0;
  a.col(0).tail(n - 1).setZero();
  morphdrone::LdlStatistics statistics;
  LdlSolver solver(n, 0, morphdrone::SolveOptions{}, &statistics);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(2 * n, -1.0, 1.0);
  bool structure = false;
  for (const double delta_w : {0.0, 1e-4}) {
    const Eigen::MatrixXd k =
        equality_kkt(delta_w * Eigen::MatrixXd::Identity(n, n), a, 0.0);
    const Csr csr = upper_csr(k, true);  // the same pattern for both
    if (!structure) {
      ASSERT_TRUE(prepare(solver, csr));
      structure = true;
    } else {
      std::copy(csr.values.begin(), csr.values.end(), solver.GetValuesArrayPtr());
    }
    Eigen::VectorXd x = b;
    const Ipopt::ESymSolverStatus status =
        solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 1, x.data(), true, n);
    if (delta_w == 0.0) {
      EXPECT_EQ(status, Ipopt::SYMSOLVER_SINGULAR);
      EXPECT_GT(statistics.perturbed_pivots, 0);
    } else {
      ASSERT_EQ(status, Ipopt::SYMSOLVER_SUCCESS);
      EXPECT_EQ(solver.NumberOfNegEVals(), n);
      EXPECT_LT(refine_like_ipopt(solver, csr, k, b, x), 1e-10);
    }
  }
}

TEST(LdlSolver, HessianSingularOnTheNullSpaceIsSingular) {
  // H = 1e6 [1 1; 1 1] on two variables no constraint touches: the KKT matrix is singular
  // (the direction (1, -1) is free and flat), and no regularisation may hide that
  std::srand(23);
  const int n = 6, m = 2;
  Eigen::MatrixXd h = Eigen::MatrixXd::Identity(n, n);
  h.bottomRightCorner(2, 2) << 1e6, 1e6, 1e6, 1e6;
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(m, n);
  a.rightCols(2).setZero();
  const Eigen::MatrixXd k = equality_kkt(h, a, 0.0);
  const Csr csr = upper_csr(k, false);
  LdlSolver solver(m, 0);
  ASSERT_TRUE(prepare(solver, csr));
  Eigen::VectorXd x = Eigen::VectorXd::Ones(n + m);
  EXPECT_EQ(solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 1, x.data(), true, m),
            Ipopt::SYMSOLVER_SINGULAR);
}

TEST(LdlSolver, IllConditionedEntriesFromTenToTheMinus12ToTheTwelve) {
  // A convex problem whose Hessian diagonal and constraint rows span 24 orders of magnitude,
  // with inequality slacks near their bounds and far from them. Solved as Ipopt does: the
  // matrix as it is; when reported singular, delta_c = 1e-8 on the multiplier rows; then also
  // delta_w = 1e-4 on the Hessian, 8 times more each time. The solver may report singular only
  // with a perturbed pivot to show for it, and must end with the inertia (n + m_d, m_c + m_d)
  // and a solution refinement brings to Ipopt's residual ratio.
  std::srand(24);
  const int n = 16, mc = 5, md = 4;
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) h(i, i) = std::pow(10.0, -12.0 + 24.0 * i / (n - 1));
  h(3, 4) = h(4, 3) = 0.5 * std::sqrt(h(3, 3) * h(4, 4));  // still positive definite
  Eigen::MatrixXd jc = Eigen::MatrixXd::Random(mc, n), jd = Eigen::MatrixXd::Random(md, n);
  for (int i = 0; i < mc; ++i) jc.row(i) *= std::pow(10.0, -6.0 + 3.0 * i);
  for (int i = 0; i < md; ++i) jd.row(i) *= std::pow(10.0, 4.0 - 3.0 * i);
  Eigen::VectorXd ds(md);
  ds << 1e-12, 1e-3, 1.0, 1e8;
  const int dim = n + 2 * md + mc;
  morphdrone::LdlStatistics statistics;
  LdlSolver solver(mc, md, morphdrone::SolveOptions{}, &statistics);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(dim, -1.0, 1.0);
  double delta_w = 0.0, delta_c = 0.0;
  Ipopt::ESymSolverStatus status = Ipopt::SYMSOLVER_SINGULAR;
  Eigen::MatrixXd k;
  Csr csr;
  Eigen::VectorXd x;
  for (int trial = 0; trial < 8 && status != Ipopt::SYMSOLVER_SUCCESS; ++trial) {
    k = augmented(h + delta_w * Eigen::MatrixXd::Identity(n, n), jc, jd, ds);
    k.bottomRightCorner(mc + md, mc + md).diagonal().array() -= delta_c;
    csr = upper_csr(k, true);  // the full diagonal: the same pattern every time
    if (trial == 0)
      ASSERT_TRUE(prepare(solver, csr));
    else
      std::copy(csr.values.begin(), csr.values.end(), solver.GetValuesArrayPtr());
    const int perturbed_before = statistics.perturbed_pivots;
    x = b;
    status = solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 1, x.data(), true, mc + md);
    ASSERT_NE(status, Ipopt::SYMSOLVER_WRONG_INERTIA) << "trial " << trial;
    if (status == Ipopt::SYMSOLVER_SINGULAR) {
      EXPECT_GT(statistics.perturbed_pivots, perturbed_before) << "trial " << trial;
      if (delta_c == 0.0)
        delta_c = 1e-8;
      else
        delta_w = delta_w == 0.0 ? 1e-4 : 8.0 * delta_w;
    }
  }
  ASSERT_EQ(status, Ipopt::SYMSOLVER_SUCCESS);
  EXPECT_EQ(solver.NumberOfNegEVals(), mc + md);
  EXPECT_EQ(negative_eigenvalues(k), mc + md);
  EXPECT_LT(refine_like_ipopt(solver, csr, k, b, x), 1e-10);
}

TEST(LdlSolver, IncreaseQualityRaisesTheThresholdUntilItCannot) {
  const Problem p = random_problem(10, 3, 2, 1.0, 25);
  const Csr csr = upper_csr(p.kkt, false);
  morphdrone::LdlStatistics statistics;
  LdlSolver solver(p.mc, p.md, morphdrone::SolveOptions{}, &statistics);
  ASSERT_TRUE(prepare(solver, csr));
  Eigen::VectorXd x = Eigen::VectorXd::Ones(p.kkt.rows());
  ASSERT_EQ(solver.MultiSolve(true, csr.ia.data(), csr.ja.data(), 1, x.data(), false, 0),
            Ipopt::SYMSOLVER_SUCCESS);
  EXPECT_EQ(solver.pivot_threshold(), 1e-14);
  std::vector<double> thresholds;
  while (solver.IncreaseQuality()) {
    thresholds.push_back(solver.pivot_threshold());
    // each level factors again (new_matrix = false: the solver knows its factor is stale)
    const int before = statistics.factorizations;
    x.setOnes();
    ASSERT_EQ(solver.MultiSolve(false, csr.ia.data(), csr.ja.data(), 1, x.data(), false, 0),
              Ipopt::SYMSOLVER_SUCCESS);
    EXPECT_EQ(statistics.factorizations, before + 1);
    EXPECT_LT(refine_like_ipopt(solver, csr, p.kkt, Eigen::VectorXd::Ones(p.kkt.rows()), x),
              1e-10);
  }
  EXPECT_EQ(thresholds, (std::vector<double>{1e-12, 1e-10, 1e-8, 1e-6}));
  EXPECT_EQ(statistics.quality_increases, 4);
  EXPECT_TRUE(solver.gave_up());
  EXPECT_FALSE(solver.IncreaseQuality());

  morphdrone::SolveOptions simplicial;
  simplicial.ldl_factorization = "simplicial";  // static regularisation only
  LdlSolver other(p.mc, p.md, simplicial);
  ASSERT_TRUE(prepare(other, csr));
  EXPECT_FALSE(other.IncreaseQuality());
}

namespace {

// Hock-Schittkowski 71 (Ipopt's example): min x0 x3 (x0 + x1 + x2) + x2 subject to
// x0 x1 x2 x3 >= 25, sum x_i^2 = 40, 1 <= x <= 5; optimum 17.0140173. Like our Nlp, it keeps
// the multipliers of its last solution and starts the next run from them.
class Hs071 : public Ipopt::TNLP {
 public:
  int finals = 0;
  std::vector<double> x_solution, z_lower{0, 0, 0, 0}, z_upper{0, 0, 0, 0}, lambda{0, 0};
  std::vector<std::vector<double>> lambdas_given;  // at each get_starting_point
  double objective = 0.0;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac,
                    Ipopt::Index& nnz_h, IndexStyleEnum& style) override {
    n = 4;
    m = 2;
    nnz_jac = 8;
    nnz_h = 10;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, double* xl, double* xu, Ipopt::Index, double* gl,
                       double* gu) override {
    for (int i = 0; i < 4; ++i) {
      xl[i] = 1.0;
      xu[i] = 5.0;
    }
    gl[0] = 25.0;
    gu[0] = 2e19;
    gl[1] = gu[1] = 40.0;
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool init_x, double* x, bool init_z, double* zl,
                          double* zu, Ipopt::Index, bool init_lambda, double* l) override {
    if (init_x) {
      const double x0[4] = {1.0, 5.0, 5.0, 1.0};
      std::copy(x0, x0 + 4, x);
    }
    if (init_z) {
      std::copy(z_lower.begin(), z_lower.end(), zl);
      std::copy(z_upper.begin(), z_upper.end(), zu);
    }
    if (init_lambda) std::copy(lambda.begin(), lambda.end(), l);
    lambdas_given.push_back(lambda);
    return true;
  }
  bool eval_f(Ipopt::Index, const double* x, bool, double& f) override {
    f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const double* x, bool, double* g) override {
    g[0] = x[0] * x[3] + x[3] * (x[0] + x[1] + x[2]);
    g[1] = x[0] * x[3];
    g[2] = x[0] * x[3] + 1.0;
    g[3] = x[0] * (x[0] + x[1] + x[2]);
    return true;
  }
  bool eval_g(Ipopt::Index, const double* x, bool, Ipopt::Index, double* g) override {
    g[0] = x[0] * x[1] * x[2] * x[3];
    g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const double* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* row, Ipopt::Index* col, double* v) override {
    if (v == nullptr) {
      for (int k = 0; k < 8; ++k) {
        row[k] = k / 4;
        col[k] = k % 4;
      }
      return true;
    }
    v[0] = x[1] * x[2] * x[3];
    v[1] = x[0] * x[2] * x[3];
    v[2] = x[0] * x[1] * x[3];
    v[3] = x[0] * x[1] * x[2];
    for (int i = 0; i < 4; ++i) v[4 + i] = 2.0 * x[i];
    return true;
  }
  bool eval_h(Ipopt::Index, const double* x, bool, double s, Ipopt::Index, const double* l,
              bool, Ipopt::Index, Ipopt::Index* row, Ipopt::Index* col, double* v) override {
    if (v == nullptr) {
      int k = 0;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c <= r; ++c) {
          row[k] = r;
          col[k] = c;
          ++k;
        }
      return true;
    }
    v[0] = s * 2 * x[3] + l[1] * 2;
    v[1] = s * x[3] + l[0] * x[2] * x[3];
    v[2] = l[1] * 2;
    v[3] = s * x[3] + l[0] * x[1] * x[3];
    v[4] = l[0] * x[0] * x[3];
    v[5] = l[1] * 2;
    v[6] = s * (2 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
    v[7] = s * x[0] + l[0] * x[0] * x[2];
    v[8] = s * x[0] + l[0] * x[0] * x[1];
    v[9] = l[1] * 2;
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const double* x, const double* zl,
                         const double* zu, Ipopt::Index, const double*, const double* l,
                         double f, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    ++finals;
    x_solution.assign(x, x + 4);
    z_lower.assign(zl, zl + 4);
    z_upper.assign(zu, zu + 4);
    lambda.assign(l, l + 2);
    objective = f;
  }
};

Ipopt::SmartPtr<Ipopt::IpoptApplication> quiet_app() {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  EXPECT_EQ(app->Initialize(), Ipopt::Solve_Succeeded);
  return app;
}

}  // namespace

TEST(OptimizeWithLdl, SolvesWithoutFallback) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = quiet_app();
  Ipopt::SmartPtr<Hs071> nlp = new Hs071;
  morphdrone::LdlStatistics statistics;
  const Ipopt::ApplicationReturnStatus status = morphdrone::optimize_with_ldl(
      *app, Ipopt::GetRawPtr(nlp), 1, 1, morphdrone::SolveOptions{}, &statistics);
  EXPECT_EQ(status, Ipopt::Solve_Succeeded);
  EXPECT_NEAR(nlp->objective, 17.0140173, 1e-6);
  EXPECT_EQ(statistics.mumps_fallbacks, 0);
  EXPECT_GT(statistics.factorizations, 0);
}

TEST(OptimizeWithLdl, FallsBackToMumpsFromTheSameStartWhenTheLdlGivesUp) {
  // Constraint counts that the augmented system cannot hold (10 equalities in a problem of 4
  // variables and 2 constraints): the plug-in refuses the structure it cannot lay out, Ipopt
  // cannot compute a step, and the attempt is rerun with MUMPS. The TNLP starts from the
  // multipliers of an earlier solution (a warm start) and overwrites them when a run ends: the
  // rerun must start from what the first run was given, not from what it ended with.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = quiet_app();
  app->Options()->SetStringValue("warm_start_init_point", "yes");
  Ipopt::SmartPtr<Hs071> nlp = new Hs071;
  nlp->lambda = {-0.55, 0.16};  // near the optimum's
  nlp->z_lower = {1.0, 0.0, 0.0, 0.0};
  const std::vector<double> given = nlp->lambda;
  morphdrone::LdlStatistics statistics;
  const Ipopt::ApplicationReturnStatus status = morphdrone::optimize_with_ldl(
      *app, Ipopt::GetRawPtr(nlp), 10, 1, morphdrone::SolveOptions{}, &statistics);
  EXPECT_EQ(status, Ipopt::Solve_Succeeded);
  EXPECT_EQ(statistics.mumps_fallbacks, 1);
  EXPECT_NEAR(nlp->objective, 17.0140173, 1e-6);
  EXPECT_EQ(nlp->finals, 2);  // the failed run and the rerun
  // the rerun's start is the recorded one: the TNLP, which now holds the first run's
  // multipliers, was never asked again
  ASSERT_GE(nlp->lambdas_given.size(), 1u);
  for (const std::vector<double>& l : nlp->lambdas_given) EXPECT_EQ(l, given);
  // the app's linear solver is what it was (Ipopt's default), not "custom" or the fallback's
  std::string linear_solver;
  ASSERT_TRUE(app->Options()->GetStringValue("linear_solver", linear_solver, ""));
  EXPECT_EQ(linear_solver, "mumps");

  // the same app, right counts: our LDL^T again, no fallback
  Ipopt::SmartPtr<Hs071> again = new Hs071;
  morphdrone::LdlStatistics second;
  app->Options()->SetStringValue("warm_start_init_point", "no");
  EXPECT_EQ(morphdrone::optimize_with_ldl(*app, Ipopt::GetRawPtr(again), 1, 1,
                                          morphdrone::SolveOptions{}, &second),
            Ipopt::Solve_Succeeded);
  EXPECT_EQ(second.mumps_fallbacks, 0);
  EXPECT_GT(second.factorizations, 0);
}

TEST(OptimizeWithLdl, SeveralThreadsSolveAtOnceWithEachLinearSolver) {
  // each thread its own application and TNLP, as morphdrone::solve gives every call: our LDL^T
  // (its ordering cache is shared), MUMPS (through optimize_with_ipopt_solver, as solve() runs
  // it: MUMPS itself crashes when two threads factor at once), and the LDL^T's fallback to
  // MUMPS, all at once
  constexpr int kThreads = 6, kSolves = 8;
  std::vector<int> solved(kThreads, 0), fallbacks(kThreads, 0);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i)
    threads.emplace_back([i, &solved, &fallbacks] {
      const int kind = i % 3;  // 0: ldl, 1: mumps, 2: ldl falling back to mumps
      for (int k = 0; k < kSolves; ++k) {
        Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
        app->Options()->SetIntegerValue("print_level", 0);
        app->Options()->SetStringValue("sb", "yes");
        if (app->Initialize() != Ipopt::Solve_Succeeded) return;
        Ipopt::SmartPtr<Hs071> nlp = new Hs071;
        morphdrone::LdlStatistics statistics;
        Ipopt::ApplicationReturnStatus status;
        if (kind == 1) {
          app->Options()->SetStringValue("linear_solver", "mumps");
          status = morphdrone::optimize_with_ipopt_solver(*app, Ipopt::GetRawPtr(nlp));
        } else {
          status = morphdrone::optimize_with_ldl(*app, Ipopt::GetRawPtr(nlp), kind == 2 ? 10 : 1,
                                                 1, morphdrone::SolveOptions{}, &statistics);
        }
        if (status == Ipopt::Solve_Succeeded && std::abs(nlp->objective - 17.0140173) < 1e-6)
          ++solved[i];
        fallbacks[i] += statistics.mumps_fallbacks;
      }
    });
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kThreads; ++i) {
    EXPECT_EQ(solved[i], kSolves) << "thread " << i;
    EXPECT_EQ(fallbacks[i], i % 3 == 2 ? kSolves : 0) << "thread " << i;
  }
}
