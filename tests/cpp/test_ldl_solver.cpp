// The LDL^T linear solver on small augmented systems [x, s, c, d] as Ipopt assembles them,
// against dense Eigen solves.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <vector>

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
