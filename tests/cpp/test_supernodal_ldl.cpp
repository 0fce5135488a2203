// The supernodal LDL^T against dense Eigen and SimplicialLDLT: quasi-definite KKT-like matrices,
// indefinite ones with known inertia, refactorisation on the same pattern, several right-hand
// sides, zero pivots and bad dimensions.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <random>
#include <vector>

#include "supernodal_ldl.hpp"

namespace {

using morphdrone::SupernodalLdl;
using Sparse = Eigen::SparseMatrix<double>;

Sparse random_sparse(int rows, int cols, double density, std::mt19937& rng) {
  std::uniform_real_distribution<double> value(-1.0, 1.0), coin(0.0, 1.0);
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i)
      if (coin(rng) < density) t.emplace_back(i, j, value(rng));
  Sparse m(rows, cols);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

// [H + I, J^T; J, -eps I] with H = B^T B: n + m rows, m negative eigenvalues.
Sparse quasi_definite(int n, int m, double density, double eps, std::mt19937& rng) {
  const Sparse b = random_sparse(n, n, density, rng);
  Sparse h = Sparse(b.transpose()) * b;
  const Sparse j = random_sparse(m, n, density, rng);
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < h.outerSize(); ++c)
    for (Sparse::InnerIterator it(h, c); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, 1.0);
  for (int c = 0; c < j.outerSize(); ++c)
    for (Sparse::InnerIterator it(j, c); it; ++it) {
      t.emplace_back(n + it.row(), it.col(), it.value());
      t.emplace_back(it.col(), n + it.row(), it.value());
    }
  for (int i = 0; i < m; ++i) t.emplace_back(n + i, n + i, -eps);
  Sparse k(n + m, n + m);
  k.setFromTriplets(t.begin(), t.end());
  return k;
}

Sparse lower_of(const Sparse& full) {
  Sparse lower = full.triangularView<Eigen::Lower>();
  lower.makeCompressed();
  return lower;
}

// factor and solve `full` (symmetric) and compare with a dense solve and SimplicialLDLT; the
// tolerance is relative rounding times the growth a small (2,2) block -eps I causes (~1 / eps)
void expect_matches_references(const Sparse& full, SupernodalLdl& ldl, int expected_negative,
                               double tolerance = 1e-10) {
  const Sparse lower = lower_of(full);
  ASSERT_TRUE(ldl.analyze(lower));
  ASSERT_TRUE(ldl.factorize(lower));
  EXPECT_EQ(ldl.negative_pivots(), expected_negative);
  Eigen::SimplicialLDLT<Sparse, Eigen::Lower, Eigen::AMDOrdering<int>> simplicial(lower);
  ASSERT_EQ(simplicial.info(), Eigen::Success);
  EXPECT_EQ(ldl.negative_pivots(), (simplicial.vectorD().array() < 0).count());
  const int n = full.rows();
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(n, 3);
  Eigen::MatrixXd x = b;
  ASSERT_TRUE(ldl.solve(x));
  const Eigen::MatrixXd dense = Eigen::MatrixXd(full).partialPivLu().solve(b);
  // both solutions within rounding times the condition number (1 / eps of the (2,2) block)
  const Eigen::MatrixXd x_simplicial = simplicial.solve(b);
  const double simplicial_error = (x_simplicial - dense).norm() / dense.norm();
  EXPECT_LT((x - dense).norm() / dense.norm(), std::max(tolerance, 10.0 * simplicial_error));
  EXPECT_LT((full * x - b).norm() / b.norm(), tolerance);
  // D is the simplicial one, up to the postorder: compare as sorted sets
  const Eigen::VectorXd pivots = ldl.pivots(), simplicial_pivots = simplicial.vectorD();
  std::vector<double> d_ours(pivots.data(), pivots.data() + n);
  std::vector<double> d_simplicial(simplicial_pivots.data(), simplicial_pivots.data() + n);
  std::sort(d_ours.begin(), d_ours.end());
  std::sort(d_simplicial.begin(), d_simplicial.end());
  for (int i = 0; i < n; ++i)
    EXPECT_NEAR(d_ours[i], d_simplicial[i], tolerance * (1.0 + std::abs(d_simplicial[i])));
}

}  // namespace

TEST(SupernodalLdl, QuasiDefiniteMatchesDenseAndSimplicial) {
  std::mt19937 rng(1);
  for (const double density : {0.01, 0.03, 0.1}) {
    const Sparse k = quasi_definite(150, 60, density, 1e-4, rng);
    SupernodalLdl ldl;
    expect_matches_references(k, ldl, 60);
    // Ipopt's regularisation is far smaller: rounding grows by 1 / eps
    SupernodalLdl small_eps;
    expect_matches_references(quasi_definite(150, 60, density, 1e-8, rng), small_eps, 60, 1e-6);
    EXPECT_GT(ldl.factor_nonzeros(), 0);
    EXPECT_GE(ldl.stored_nonzeros(), ldl.factor_nonzeros());
    EXPECT_GE(ldl.supernodal_multiply_adds(), ldl.factor_multiply_adds());
  }
}

TEST(SupernodalLdl, RelaxationBoundsGiveTheSameFactor) {
  std::mt19937 rng(2);
  const Sparse k = quasi_definite(200, 80, 0.03, 1e-4, rng);
  SupernodalLdl::Relaxation none{0, 0, 0.0, 0, 0.0, 0.0};  // fundamental supernodes only
  SupernodalLdl::Relaxation greedy{64, 200, 1.0, 400, 1.0, 1.0};  // merge whatever can be
  SupernodalLdl exact(none), relaxed(greedy);
  expect_matches_references(k, exact, 80);
  expect_matches_references(k, relaxed, 80);
  EXPECT_EQ(exact.stored_nonzeros(), exact.factor_nonzeros());
  EXPECT_LT(relaxed.supernodes(), exact.supernodes());
}

TEST(SupernodalLdl, WideDenseSupernodes) {
  // a dense 100 x 100 block makes supernodes wider than one panel
  std::mt19937 rng(3);
  const Eigen::MatrixXd r = Eigen::MatrixXd::Random(100, 100);
  Eigen::MatrixXd dense = r * r.transpose() + 100.0 * Eigen::MatrixXd::Identity(100, 100);
  Sparse k = quasi_definite(100, 40, 0.05, 1e-4, rng);
  Eigen::MatrixXd full = Eigen::MatrixXd(k);
  full.topLeftCorner(100, 100) += dense;
  SupernodalLdl ldl;
  expect_matches_references(full.sparseView(), ldl, 40);
}

TEST(SupernodalLdl, IndefiniteWithKnownInertia) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 3; ++trial) {
    // a sparse symmetric matrix with a strong diagonal of mixed signs: no pivot near zero
    const int n = 120;
    const Sparse b = random_sparse(n, n, 0.04, rng);
    Sparse full = Sparse(b.transpose()) + b;
    Eigen::VectorXd diagonal = Eigen::VectorXd::Random(n);
    for (int i = 0; i < n; ++i) diagonal[i] += diagonal[i] < 0 ? -4.0 : 4.0;
    Sparse shift(n, n);
    shift.setIdentity();
    full = full + Sparse(diagonal.asDiagonal() * shift);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig((Eigen::MatrixXd(full)));
    const int negative = (eig.eigenvalues().array() < 0).count();
    ASSERT_GT(negative, 0);
    ASSERT_LT(negative, n);
    SupernodalLdl ldl;
    expect_matches_references(full, ldl, negative);
  }
}

TEST(SupernodalLdl, RefactorsTheSamePatternWithNewValues) {
  std::mt19937 rng(5);
  const Sparse k = quasi_definite(120, 50, 0.04, 1e-8, rng);
  Sparse lower = lower_of(k);
  SupernodalLdl ldl;
  ASSERT_TRUE(ldl.analyze(lower));
  std::uniform_real_distribution<double> scale(0.5, 2.0);
  for (int round = 0; round < 3; ++round) {
    // new values: a congruence with a positive diagonal keeps the inertia
    Eigen::VectorXd s(k.rows());
    for (int i = 0; i < s.size(); ++i) s[i] = scale(rng);
    const Sparse scaled = s.asDiagonal() * k * s.asDiagonal();
    const Sparse new_lower = lower_of(scaled);
    ASSERT_EQ(new_lower.nonZeros(), lower.nonZeros());
    ASSERT_TRUE(ldl.factorize(new_lower));
    EXPECT_EQ(ldl.negative_pivots(), 50);
    const Eigen::MatrixXd b = Eigen::MatrixXd::Random(k.rows(), 4);
    Eigen::MatrixXd x = b;
    ASSERT_TRUE(ldl.solve(x));
    EXPECT_LT((scaled * x - b).norm() / b.norm(), 1e-7);  // eps = 1e-8: cond ~ 1e8
  }
}

TEST(SupernodalLdl, ExactlyZeroOrNonFinitePivotFails) {
  std::mt19937 rng(6);
  Sparse k = quasi_definite(30, 10, 0.1, 1e-8, rng);
  Eigen::MatrixXd dense(k);
  dense.row(3).setZero();  // a variable that appears nowhere: its pivot is exactly zero
  dense.col(3).setZero();
  Sparse lower = lower_of(dense.sparseView());
  lower.insert(3, 3) = 0.0;  // stored, but zero
  lower.makeCompressed();
  SupernodalLdl ldl;
  ASSERT_TRUE(ldl.analyze(lower));
  EXPECT_FALSE(ldl.factorize(lower));
  Eigen::VectorXd x = Eigen::VectorXd::Ones(lower.rows());
  EXPECT_FALSE(ldl.solve(x));  // no factor

  Sparse with_nan = lower_of(k);
  with_nan.coeffRef(5, 5) = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(ldl.analyze(with_nan));
  EXPECT_FALSE(ldl.factorize(with_nan));
  // a missing diagonal entry is a zero pivot too
  Eigen::MatrixXd no_diagonal = Eigen::MatrixXd(k);
  no_diagonal(0, 0) = 0.0;
  no_diagonal.row(0).setZero();
  no_diagonal.col(0).setZero();
  no_diagonal(0, 1) = no_diagonal(1, 0) = 0.0;
  const Sparse missing = lower_of(no_diagonal.sparseView());
  ASSERT_TRUE(ldl.analyze(missing));
  EXPECT_FALSE(ldl.factorize(missing));
}

TEST(SupernodalLdl, RejectsBadDimensions) {
  SupernodalLdl ldl;
  EXPECT_FALSE(ldl.analyze(Sparse(3, 4)));
  Sparse upper(3, 3);
  upper.insert(0, 0) = 1.0;
  upper.insert(0, 2) = 1.0;  // above the diagonal
  upper.makeCompressed();
  EXPECT_FALSE(ldl.analyze(upper));

  std::mt19937 rng(7);
  const Sparse lower = lower_of(quasi_definite(20, 5, 0.2, 1e-8, rng));
  ASSERT_TRUE(ldl.analyze(lower));
  const Sparse other = lower_of(quasi_definite(21, 5, 0.2, 1e-8, rng));
  EXPECT_FALSE(ldl.factorize(other));
  ASSERT_TRUE(ldl.factorize(lower));
  Eigen::MatrixXd wrong_rows = Eigen::MatrixXd::Ones(24, 2);
  EXPECT_FALSE(ldl.solve(wrong_rows));
  Eigen::MatrixXd right_rows = Eigen::MatrixXd::Ones(25, 2);
  EXPECT_TRUE(ldl.solve(right_rows));
  // the empty matrix
  SupernodalLdl empty;
  ASSERT_TRUE(empty.analyze(Sparse(0, 0)));
  Sparse zero(0, 0);
  zero.makeCompressed();
  EXPECT_TRUE(empty.factorize(zero));
  EXPECT_EQ(empty.negative_pivots(), 0);
}

TEST(SupernodalLdl, KnownOrderingGivesTheSameFactor) {
  // what LdlSolver's ordering cache relies on: analysing again with position() reproduces the
  // factor of the AMD analysis exactly
  std::mt19937 rng(8);
  const Sparse lower = lower_of(quasi_definite(200, 80, 0.03, 1e-4, rng));
  SupernodalLdl amd, known;
  ASSERT_TRUE(amd.analyze(lower));
  ASSERT_TRUE(known.analyze(lower, amd.position()));
  EXPECT_EQ(known.position(), amd.position());
  EXPECT_EQ(known.supernodes(), amd.supernodes());
  EXPECT_EQ(known.stored_nonzeros(), amd.stored_nonzeros());
  ASSERT_TRUE(amd.factorize(lower));
  ASSERT_TRUE(known.factorize(lower));
  EXPECT_EQ(known.pivots(), amd.pivots());
  EXPECT_EQ(known.negative_pivots(), 80);
}

TEST(SupernodalLdl, GivenOrderingMustBeAPermutation) {
  std::mt19937 rng(9);
  const Sparse lower = lower_of(quasi_definite(30, 10, 0.1, 1e-4, rng));
  std::vector<int> reversed(40);
  for (int i = 0; i < 40; ++i) reversed[i] = 39 - i;
  SupernodalLdl ldl;
  ASSERT_TRUE(ldl.analyze(lower, reversed));  // any permutation factors, with more fill or not
  ASSERT_TRUE(ldl.factorize(lower));
  EXPECT_EQ(ldl.negative_pivots(), 10);
  std::vector<int> repeated = reversed;
  repeated[3] = repeated[4];
  EXPECT_FALSE(ldl.analyze(lower, repeated));
  std::vector<int> out_of_range = reversed;
  out_of_range[0] = 40;
  EXPECT_FALSE(ldl.analyze(lower, out_of_range));
  EXPECT_FALSE(ldl.analyze(lower, std::vector<int>(39, 0)));
}

namespace {

// +1 on the first n rows, -1 on the next m: the pivot signs of a quasi-definite [n, m] matrix
std::vector<signed char> block_signs(int n, int m) {
  std::vector<signed char> sign(n + m, 1);
  std::fill(sign.begin() + n, sign.end(), -1);
  return sign;
}

// [0, A^T; A, 0] with A = I + sparse: nonsingular, n positive and n negative eigenvalues, and a
// zero pivot first whenever a row of either block is eliminated before its neighbours
Sparse saddle_point(int n, std::mt19937& rng) {
  Sparse a = random_sparse(n, n, 0.1, rng);
  for (int i = 0; i < n; ++i) a.coeffRef(i, i) += 2.0;
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < a.outerSize(); ++c)
    for (Sparse::InnerIterator it(a, c); it; ++it) {
      t.emplace_back(n + it.row(), it.col(), it.value());
      t.emplace_back(it.col(), n + it.row(), it.value());
    }
  for (int i = 0; i < 2 * n; ++i) t.emplace_back(i, i, 0.0);  // stored zeros, as Ipopt gives
  Sparse k(2 * n, 2 * n);
  k.setFromTriplets(t.begin(), t.end());
  return k;
}

// x after `steps` corrections x += K^-1 (b - A x) with the (perturbed) factor; its relative
// residual
double refine(const SupernodalLdl& ldl, const Sparse& full, const Eigen::VectorXd& b,
              Eigen::VectorXd& x, int steps) {
  for (int i = 0; i < steps; ++i) {
    Eigen::VectorXd r = b - full * x;
    ldl.solve(r);
    x += r;
  }
  return (full * x - b).norm() / b.norm();
}

}  // namespace

TEST(SupernodalLdl, PivotControlLeavesAQuasiDefiniteFactorAlone) {
  // the normal path: no pivot is tiny, so the factor is bit for bit the uncontrolled one
  std::mt19937 rng(10);
  const Sparse lower = lower_of(quasi_definite(300, 120, 0.02, 1e-8, rng));
  SupernodalLdl plain, controlled;
  ASSERT_TRUE(plain.analyze(lower));
  ASSERT_TRUE(controlled.analyze(lower));
  ASSERT_TRUE(controlled.set_pivot_control(block_signs(300, 120), 1e-14, 1e-10));
  ASSERT_TRUE(plain.factorize(lower));
  ASSERT_TRUE(controlled.factorize(lower));
  EXPECT_EQ(controlled.perturbed_pivots(), 0);
  EXPECT_EQ(controlled.null_pivots(), 0);
  EXPECT_EQ(controlled.pivots(), plain.pivots());
  EXPECT_EQ(controlled.negative_pivots(), 120);
}

TEST(SupernodalLdl, PivotControlGivesOrderDependentZeroPivotsTheirBlockSign) {
  std::mt19937 rng(11);
  const int n = 40;
  const Sparse full = saddle_point(n, rng);
  const Sparse lower = lower_of(full);
  std::vector<int> natural(2 * n);  // primal rows first: the first pivot is exactly zero
  for (int i = 0; i < 2 * n; ++i) natural[i] = i;
  for (const bool amd : {false, true}) {
    SupernodalLdl ldl;
    ASSERT_TRUE(amd ? ldl.analyze(lower) : ldl.analyze(lower, natural));
    EXPECT_FALSE(ldl.factorize(lower));  // without control: unusable
    ASSERT_TRUE(ldl.set_pivot_control(block_signs(n, n), 1e-14, 1e-8));
    ASSERT_TRUE(ldl.factorize(lower));
    EXPECT_GT(ldl.perturbed_pivots(), 0);
    EXPECT_LE(ldl.perturbed_positive_pivots(), ldl.perturbed_pivots());
    EXPECT_TRUE(ldl.pivots().allFinite());
    EXPECT_EQ(ldl.null_pivots(), 0);  // the matrix is not singular
    EXPECT_EQ(ldl.negative_pivots(), n);  // its inertia (n, n, 0)
    // the perturbed factor is a preconditioner good enough for refinement to converge
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(2 * n, -1.0, 1.0);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * n);
    EXPECT_LT(refine(ldl, full, b, x, 5), 1e-12) << (amd ? "AMD" : "natural order");
  }
}

TEST(SupernodalLdl, PivotControlCountsNullPivotsOfASingularMatrix) {
  // H = [1 1; 1 1] (singular) beside a well-posed block: the second of the pair leaves an exact
  // zero pivot with nothing below it, a null pivot
  std::mt19937 rng(12);
  Eigen::MatrixXd dense = Eigen::MatrixXd(quasi_definite(20, 6, 0.2, 1e-8, rng));
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(28, 28);
  k.topLeftCorner(26, 26) = dense;
  k.bottomRightCorner(2, 2) << 1e6, 1e6, 1e6, 1e6;  // magnitudes far from the rest
  std::vector<signed char> sign = block_signs(20, 6);
  sign.push_back(1);
  sign.push_back(1);
  const Sparse lower = lower_of(k.sparseView());
  SupernodalLdl ldl;
  ASSERT_TRUE(ldl.analyze(lower));
  ASSERT_TRUE(ldl.set_pivot_control(sign, 1e-14, 1e-10));
  ASSERT_TRUE(ldl.factorize(lower));
  EXPECT_EQ(ldl.null_pivots(), 1);
  EXPECT_EQ(ldl.perturbed_pivots(), 1);
  EXPECT_EQ(ldl.perturbed_positive_pivots(), 1);
  EXPECT_TRUE(ldl.pivots().allFinite());
}

TEST(SupernodalLdl, PivotControlMeasuresARowByItsRowAndItsColumn) {
  // a pivot is tiny against its row's largest input entry, which lies left of the diagonal
  // (in an earlier column of the lower triangle) in the first matrix and below it in the second
  auto lower = [](double a00, double a10, double a11) {
    const std::vector<Eigen::Triplet<double>> t{{0, 0, a00}, {1, 0, a10}, {1, 1, a11}};
    Sparse m(2, 2);
    m.setFromTriplets(t.begin(), t.end());
    m.makeCompressed();
    return m;
  };
  const std::vector<int> natural{0, 1};
  {
    // pivot 1: 0 - 1e3^2 / 1e20 = -1e-14 against its row's 1e3; nothing below it: null
    const Sparse a = lower(1e20, 1e3, 0.0);
    SupernodalLdl ldl;
    ASSERT_TRUE(ldl.analyze(a, natural));
    ASSERT_TRUE(ldl.set_pivot_control({1, 1}, 1e-14, 1e-10));
    ASSERT_TRUE(ldl.factorize(a));
    EXPECT_EQ(ldl.perturbed_pivots(), 1);
    EXPECT_EQ(ldl.null_pivots(), 1);
    EXPECT_DOUBLE_EQ(ldl.pivots()[1], 1e-10 * 1e3);
  }
  {
    // pivot 0: 1e-20 against its column's 1 (below it, so not null)
    const Sparse a = lower(1e-20, 1.0, -1.0);
    SupernodalLdl ldl;
    ASSERT_TRUE(ldl.analyze(a, natural));
    ASSERT_TRUE(ldl.set_pivot_control({1, -1}, 1e-14, 1e-10));
    ASSERT_TRUE(ldl.factorize(a));
    EXPECT_EQ(ldl.perturbed_pivots(), 1);
    EXPECT_EQ(ldl.perturbed_positive_pivots(), 1);
    EXPECT_EQ(ldl.null_pivots(), 0);
    EXPECT_DOUBLE_EQ(ldl.pivots()[0], 1e-10);
    EXPECT_EQ(ldl.negative_pivots(), 1);
  }
}

TEST(SupernodalLdl, PivotControlArguments) {
  std::mt19937 rng(13);
  const Sparse lower = lower_of(quasi_definite(10, 4, 0.3, 1e-8, rng));
  SupernodalLdl ldl;
  EXPECT_FALSE(ldl.set_pivot_control(block_signs(10, 4), 1e-14, 1e-10));  // no analysis yet
  ASSERT_TRUE(ldl.analyze(lower));
  EXPECT_FALSE(ldl.set_pivot_control(block_signs(10, 3), 1e-14, 1e-10));  // size
  std::vector<signed char> zero_sign = block_signs(10, 4);
  zero_sign[2] = 0;
  EXPECT_FALSE(ldl.set_pivot_control(zero_sign, 1e-14, 1e-10));
  EXPECT_FALSE(ldl.set_pivot_control(block_signs(10, 4), 0.0, 1e-10));
  EXPECT_FALSE(ldl.set_pivot_control(block_signs(10, 4), 1e-8, 1e-10));  // delta < threshold
  EXPECT_FALSE(ldl.set_pivot_control(block_signs(10, 4), 1e-6, 1.0));
  EXPECT_TRUE(ldl.set_pivot_control(block_signs(10, 4), 1e-6, 1e-6));
  // a new analysis may be another order: the control is off until set again
  const Sparse saddle = lower_of(saddle_point(6, rng));
  SupernodalLdl again;
  ASSERT_TRUE(again.analyze(saddle));
  ASSERT_TRUE(again.set_pivot_control(block_signs(6, 6), 1e-14, 1e-10));
  EXPECT_TRUE(again.factorize(saddle));
  ASSERT_TRUE(again.analyze(saddle));
  EXPECT_FALSE(again.factorize(saddle));  // its zero pivot, uncontrolled
}
