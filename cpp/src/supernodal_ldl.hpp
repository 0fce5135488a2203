// A supernodal sparse LDL^T without pivoting, for the quasi-definite KKT systems LdlSolver
// factors (same ordering, same pivots as Eigen's SimplicialLDLT, up to rounding), with an
// optional dynamic regularisation of the pivots that come out too small (set_pivot_control).
//
// Why: the three-joint designs' factor (opt4: 401k nonzeros, 31.5M flops) is too dense
// for a column-by-column factorisation; grouping columns with (nearly) the same structure into
// supernodes lets dense kernels (GEMM, GEMV, triangular solves) do the arithmetic. Supernodes of
// up to 8 columns, most of them, use plain loops instead: at that width Eigen's kernels cost more
// in set-up than in arithmetic.
//
// analyze(): AMD ordering of the pattern (Eigen's, as SimplicialLDLT computes it), elimination
// tree, postorder, column counts, fundamental supernodes merged further while the explicit zeros
// they add stay within the relaxation bounds, then each supernode's row structure. factorize():
// right-looking: each supernode is factored as a dense block (L11 D1 L11^T, L21 = A21 L11^-T
// D1^-1) and its Schur complement L21 D1 L21^T is scattered into the ancestors' blocks.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

namespace morphdrone {

class SupernodalLdl {
 public:
  // Relaxed amalgamation: a child supernode is merged into its parent when the merged supernode
  // has at most `always_merge_columns` columns, or at most `small/medium_columns` columns and a
  // fraction of explicit zeros below `small/medium_zero_fraction`, or any width and a fraction
  // below `large_zero_fraction`. CHOLMOD merges more (4, 16, 0.8, 48, 0.1, 0.05); on the KKT
  // matrices of opt1, opt2 and opt4 (bench/cpp/bench_ldl with each set) these bounds factor
  // about 8 % faster: the explicit zeros cost more than the fewer, larger supernodes save.
  struct Relaxation {
    int always_merge_columns = 1;
    int small_columns = 4;
    double small_zero_fraction = 0.5;
    int medium_columns = 16;
    double medium_zero_fraction = 0.1;
    double large_zero_fraction = 0.05;
  };

  SupernodalLdl() = default;
  explicit SupernodalLdl(const Relaxation& relaxation) : relaxation_(relaxation) {}

  // The pattern of the lower triangle (column major, compressed, no entries above the diagonal;
  // diagonal entries may be missing). False on a non-square or not lower-triangular matrix.
  bool analyze(const Eigen::SparseMatrix<double>& lower);
  // The same with a known ordering instead of AMD: position[i] = the place of row i in the
  // elimination order, such as position() of an earlier analysis of the same pattern, which
  // gives the same factor without computing AMD again. False when `position` is not a
  // permutation of 0..n-1.
  bool analyze(const Eigen::SparseMatrix<double>& lower, const std::vector<int>& position);
  // Dynamic regularisation for the next factorisations (the analysis must come first; a new
  // analysis switches it off). Without pivoting, the elimination order can meet a pivot that is
  // small only because of the order (a primal row whose Hessian entry is zero, eliminated before
  // its constraint rows), and dividing by it makes the factor useless. With this set, a pivot d
  // of row i with |d| <= threshold * r, where r is the largest magnitude of row i in the input
  // matrix, is replaced by expected_sign[i] * delta * max(r, c), c = the largest magnitude below
  // it in its column of L before the division (so |L| <= 1 / delta there), and counted in
  // perturbed_pivots() (and in perturbed_positive_pivots() when expected_sign[i] is +1). When
  // c <= threshold * r as well, the row of the remaining Schur complement is numerically zero:
  // the matrix is singular, and the pivot is also counted in null_pivots() (a zero row gets
  // delta itself, so the factor stays finite). expected_sign (+1 or -1 per row of the input, in
  // its order) is the pivot sign of the row's block in a quasi-definite matrix. False when the
  // sizes do not match, a sign is not +-1, or not 0 < threshold <= delta < 1.
  bool set_pivot_control(const std::vector<signed char>& expected_sign, double threshold,
                         double delta);
  // New values on the analysed pattern. False on a mismatched matrix or when a pivot is not
  // finite, or exactly zero without pivot control (the factor is then unusable).
  bool factorize(const Eigen::SparseMatrix<double>& lower);
  // Overwrites the columns of rhs (rows() rows) with the solutions. False without a factor or on
  // wrong dimensions.
  bool solve(Eigen::Ref<Eigen::MatrixXd> rhs) const;

  int rows() const { return n_; }
  // the place of each row in the elimination order (AMD's or the given one, postordered)
  const std::vector<int>& position() const { return new_index_; }
  int negative_pivots() const { return negative_pivots_; }
  // pivots of the last factorisation replaced by the pivot control; among them those expected
  // positive, and the null ones
  int perturbed_pivots() const { return perturbed_pivots_; }
  int perturbed_positive_pivots() const { return perturbed_positive_pivots_; }
  int null_pivots() const { return null_pivots_; }
  const Eigen::VectorXd& pivots() const { return d_; }  // D, in the elimination order
  int supernodes() const { return static_cast<int>(first_column_.size()) - 1; }
  // nonzeros of L (with its unit diagonal) and the multiply-adds of a column-by-column
  // factorisation, both without the explicit zeros of the relaxed supernodes
  std::int64_t factor_nonzeros() const { return factor_nonzeros_; }
  double factor_multiply_adds() const { return factor_multiply_adds_; }
  // the same including the explicit zeros: what the supernodal factorisation stores and does
  std::int64_t stored_nonzeros() const { return stored_nonzeros_; }
  double supernodal_multiply_adds() const { return supernodal_multiply_adds_; }

 private:
  bool analyze_ordered(const Eigen::SparseMatrix<double>& lower, const std::vector<int>& position);
  bool factor_supernode(int s);
  bool factor_narrow_supernode(int s);  // the same in plain loops, for a few columns
  // the pivot of column j (elimination order), `below` its entries under the diagonal (count
  // entries): false when it cannot be used, else the (possibly perturbed) pivot in d_[j]
  bool accept_pivot(int j, double pivot, const double* below, int count);
  // the replacement of column j's pivot when it is too small (counted)
  double perturbed_pivot(int j, const double* below, int count);
  void scatter_update(int s, int below);

  Relaxation relaxation_;
  int n_ = 0;
  Eigen::Index input_nonzeros_ = 0;
  std::vector<int> new_index_;          // original row -> position in the elimination order
  std::vector<int> first_column_;       // supernode s owns columns [first_column_[s], [s + 1])
  std::vector<int> supernode_of_;       // column -> its supernode
  std::vector<int> row_start_;          // rows of s: row_index_[row_start_[s], row_start_[s + 1])
  std::vector<int> row_index_;          // (its own columns first, then the rows below, sorted)
  std::vector<std::int64_t> block_start_;  // s's dense block (rows x columns, column major)
  std::vector<std::int64_t> value_target_;  // input entry k -> its place in blocks_
  std::vector<double> blocks_;
  Eigen::VectorXd d_;
  int max_below_rows_ = 0;
  Eigen::MatrixXd update_;       // workspace: a supernode's Schur complement
  std::vector<double> scaled_;   // workspace: columns of L times D
  // supernode s's Schur complement: columns [begin, end) go to supernode `target`
  struct UpdateGroup {
    int target, begin, end, relative_start;
  };
  std::vector<int> group_start_;    // s's groups: groups_[group_start_[s], [s + 1])
  std::vector<UpdateGroup> groups_;
  std::vector<int> relative_rows_;  // rows of each group's update inside the target's block
  bool factored_ = false;
  int negative_pivots_ = 0;
  // pivot control: expected signs and row magnitudes in the elimination order (empty: off)
  std::vector<signed char> expected_sign_;
  double pivot_threshold_ = 0.0, pivot_delta_ = 0.0;
  Eigen::VectorXd row_magnitude_;
  std::vector<double> row_maximum_;  // workspace: the same in the input's order, by rows only
  int perturbed_pivots_ = 0, perturbed_positive_pivots_ = 0, null_pivots_ = 0;
  std::int64_t factor_nonzeros_ = 0, stored_nonzeros_ = 0;
  double factor_multiply_adds_ = 0.0, supernodal_multiply_adds_ = 0.0;
};

}  // namespace morphdrone
