#include "supernodal_ldl.hpp"

#include <Eigen/OrderingMethods>
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace morphdrone {

namespace {

using Matrix = Eigen::Map<Eigen::MatrixXd>;
using ConstMatrix = Eigen::Map<const Eigen::MatrixXd>;

// Columns factored one at a time (GEMV) before the rest of the supernode is updated at once
// (GEMM); 32 keeps a panel of a few hundred rows in L2.
constexpr int kPanelWidth = 32;

// Compressed columns of an n x n pattern given as (row, column, tag) entries.
struct Columns {
  std::vector<int> start, row, tag;
  Columns(int n, const std::vector<int>& rows, const std::vector<int>& cols,
          const std::vector<int>& tags)
      : start(n + 1, 0), row(rows.size()), tag(rows.size()) {
    for (int c : cols) ++start[c + 1];
    for (int c = 0; c < n; ++c) start[c + 1] += start[c];
    std::vector<int> next(start.begin(), start.end() - 1);
    for (size_t e = 0; e < rows.size(); ++e) {
      const int q = next[cols[e]]++;
      row[q] = rows[e];
      tag[q] = tags[e];
    }
  }
};

// Elimination tree of the symmetric matrix whose strictly upper triangle is `upper` (Liu's
// algorithm with path compression).
std::vector<int> elimination_tree(int n, const Columns& upper) {
  std::vector<int> parent(n, -1), ancestor(n, -1);
  for (int k = 0; k < n; ++k)
    for (int q = upper.start[k]; q < upper.start[k + 1]; ++q)
      for (int i = upper.row[q]; i != -1 && i < k;) {
        const int next = ancestor[i];
        ancestor[i] = k;
        if (next == -1) parent[i] = k;
        i = next;
      }
  return parent;
}

// post[k] = the k-th node of a depth-first postorder of the forest
std::vector<int> postorder(const std::vector<int>& parent) {
  const int n = static_cast<int>(parent.size());
  std::vector<int> head(n, -1), next(n, -1), post(n), stack(n);
  for (int j = n - 1; j >= 0; --j)
    if (parent[j] != -1) {
      next[j] = head[parent[j]];
      head[parent[j]] = j;
    }
  int k = 0;
  for (int root = 0; root < n; ++root) {
    if (parent[root] != -1) continue;
    int top = 0;
    stack[0] = root;
    while (top >= 0) {
      const int p = stack[top];
      const int child = head[p];
      if (child == -1) {
        --top;
        post[k++] = p;
      } else {
        head[p] = next[child];
        stack[++top] = child;
      }
    }
  }
  return post;
}

// Supernodes this narrow are factored and their Schur complements scattered by the plain loops
// below: at a few columns Eigen's kernels spend more in set-up and packing than in arithmetic,
// and most supernodes of a KKT matrix are that narrow (opt2: 5520 supernodes for 13626 columns).
constexpr int kNarrowColumns = 8;

// The Schur complement of a supernode of K columns, straight into its ancestor's block: for
// update column c (row c of L21), target[relative[i]] -= sum_k L21(i, k) D(k) L21(c, k), i >= c.
template <int K>
void subtract_narrow_update(const double* l21, int stride, const double* d, int c, int below,
                            const int* relative, double* target) {
  double w[K];
  for (int k = 0; k < K; ++k) w[k] = l21[k * stride + c] * d[k];
  for (int i = c; i < below; ++i) {
    double sum = 0.0;
    for (int k = 0; k < K; ++k) sum += l21[k * stride + i] * w[k];
    target[relative[i]] -= sum;
  }
}

using NarrowUpdate = void (*)(const double*, int, const double*, int, int, const int*, double*);
template <int... K>
constexpr std::array<NarrowUpdate, sizeof...(K)> narrow_updates(std::integer_sequence<int, K...>) {
  return {&subtract_narrow_update<K + 1>...};
}
// kNarrowUpdate[K - 1] for K columns
constexpr auto kNarrowUpdate = narrow_updates(std::make_integer_sequence<int, kNarrowColumns>{});

bool lower_triangular(const Eigen::SparseMatrix<double>& lower) {
  if (lower.rows() != lower.cols() || !lower.isCompressed()) return false;
  const int* outer = lower.outerIndexPtr();
  const int* inner = lower.innerIndexPtr();
  for (int c = 0; c < lower.cols(); ++c)
    for (int k = outer[c]; k < outer[c + 1]; ++k)
      if (inner[k] < c) return false;
  return true;
}

}  // namespace

bool SupernodalLdl::analyze(const Eigen::SparseMatrix<double>& lower) {
  factored_ = false;
  if (!lower_triangular(lower)) return false;
  // The fill-reducing ordering exactly as SimplicialLDLT computes it, so that both factor the
  // same permuted matrix.
  const int n = static_cast<int>(lower.rows());
  std::vector<int> position(n);
  if (n > 0) {
    Eigen::SparseMatrix<double> full;
    full = lower.selfadjointView<Eigen::Lower>();
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> inverse;
    Eigen::AMDOrdering<int>()(full, inverse);
    const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> forward = inverse.inverse();
    for (int i = 0; i < n; ++i) position[i] = forward.indices()[i];
  }
  return analyze_ordered(lower, position);
}

bool SupernodalLdl::analyze(const Eigen::SparseMatrix<double>& lower,
                            const std::vector<int>& position) {
  factored_ = false;
  if (!lower_triangular(lower)) return false;
  const int n = static_cast<int>(lower.rows());
  if (static_cast<int>(position.size()) != n) return false;
  std::vector<char> seen(n, 0);
  for (int p : position) {
    if (p < 0 || p >= n || seen[p]) return false;
    seen[p] = 1;
  }
  return analyze_ordered(lower, position);
}

bool SupernodalLdl::analyze_ordered(const Eigen::SparseMatrix<double>& lower,
                                    const std::vector<int>& position) {
  const int n = static_cast<int>(lower.rows());
  const int* outer = lower.outerIndexPtr();
  const int* inner = lower.innerIndexPtr();
  n_ = n;
  input_nonzeros_ = lower.nonZeros();

  // each entry as (row >= column) of the permuted matrix
  const int nnz = static_cast<int>(input_nonzeros_);
  std::vector<int> entry_row(nnz), entry_col(nnz), entry_tag(nnz);
  auto permuted_entries = [&](const std::vector<int>& index) {
    for (int c = 0; c < n; ++c)
      for (int k = outer[c]; k < outer[c + 1]; ++k) {
        const int a = index[inner[k]], b = index[c];
        entry_row[k] = std::max(a, b);
        entry_col[k] = std::min(a, b);
        entry_tag[k] = k;
      }
  };
  // the strictly upper triangle: column = the larger index
  auto upper_columns = [&]() {
    std::vector<int> rows, cols, tags;
    rows.reserve(nnz);
    cols.reserve(nnz);
    tags.reserve(nnz);
    for (int k = 0; k < nnz; ++k)
      if (entry_row[k] != entry_col[k]) {
        rows.push_back(entry_col[k]);
        cols.push_back(entry_row[k]);
        tags.push_back(k);
      }
    return Columns(n, rows, cols, tags);
  };

  // Postordering the elimination tree changes neither the fill nor the pivots, and makes every
  // supernode a range of consecutive columns.
  permuted_entries(position);
  const std::vector<int> ordered_parent = elimination_tree(n, upper_columns());
  const std::vector<int> post = postorder(ordered_parent);
  std::vector<int> position_in_post(n);
  for (int k = 0; k < n; ++k) position_in_post[post[k]] = k;
  new_index_.resize(n);
  for (int i = 0; i < n; ++i) new_index_[i] = position_in_post[position[i]];
  std::vector<int> parent(n, -1);
  for (int a = 0; a < n; ++a)
    if (ordered_parent[a] != -1) parent[position_in_post[a]] = position_in_post[ordered_parent[a]];
  permuted_entries(new_index_);
  const Columns upper = upper_columns();
  expected_sign_.clear();  // the pivot control is in the old order

  // Column counts: row i of L is the union of the tree paths from each k with A(i, k) != 0 up
  // to i (its row subtree), O(nnz(L)).
  std::vector<int> below_count(n, 0), mark(n, -1), children(n, 0);
  for (int i = 0; i < n; ++i) {
    mark[i] = i;
    for (int q = upper.start[i]; q < upper.start[i + 1]; ++q)
      for (int j = upper.row[q]; mark[j] != i; j = parent[j]) {
        mark[j] = i;
        ++below_count[j];
      }
  }
  factor_nonzeros_ = n;
  factor_multiply_adds_ = 0.0;
  for (int j = 0; j < n; ++j) {
    factor_nonzeros_ += below_count[j];
    factor_multiply_adds_ += 0.5 * below_count[j] * (below_count[j] + 1.0);
    if (parent[j] != -1) ++children[parent[j]];
  }

  // Fundamental supernodes (a chain of columns whose structures nest exactly), merged while
  // the relaxation allows: a supernode on the stack merges into the next one up when it ends
  // right before it and its top column's parent is one of its columns.
  struct Range {
    int first, end, below;  // columns [first, end); rows below `end`
    std::int64_t nonzeros;  // of L, without explicit zeros
  };
  std::vector<Range> ranges;
  auto merge_allowed = [&](const Range& child, const Range& top) {
    const double columns = top.end - child.first;
    const double stored = 0.5 * columns * (columns + 1.0) + columns * top.below;
    const double zero_fraction = 1.0 - (child.nonzeros + top.nonzeros) / stored;
    const Relaxation& r = relaxation_;
    return columns <= r.always_merge_columns ||
           (columns <= r.small_columns && zero_fraction < r.small_zero_fraction) ||
           (columns <= r.medium_columns && zero_fraction < r.medium_zero_fraction) ||
           zero_fraction < r.large_zero_fraction;
  };
  for (int j = 0; j < n; ++j) {
    const bool continues = j > 0 && parent[j - 1] == j && children[j] == 1 &&
                           below_count[j - 1] == below_count[j] + 1;
    if (continues) {
      ranges.back().end = j + 1;
      ranges.back().below = below_count[j];
      ranges.back().nonzeros += below_count[j] + 1;
    } else {
      ranges.push_back({j, j + 1, below_count[j], below_count[j] + 1});
    }
    // merge once the supernode is complete (the next column does not continue it)
    const bool complete = j + 1 == n || !(parent[j] == j + 1 && children[j + 1] == 1 &&
                                          below_count[j] == below_count[j + 1] + 1);
    if (!complete) continue;
    while (ranges.size() >= 2) {
      const Range& top = ranges.back();
      const Range& child = ranges[ranges.size() - 2];
      const int child_parent = parent[child.end - 1];
      if (child.end != top.first || child_parent < top.first || child_parent >= top.end ||
          !merge_allowed(child, top))
        break;
      const Range merged{child.first, top.end, top.below, child.nonzeros + top.nonzeros};
      ranges.pop_back();
      ranges.back() = merged;
    }
  }

  const int supernode_count = static_cast<int>(ranges.size());
  first_column_.resize(supernode_count + 1);
  supernode_of_.resize(n);
  for (int s = 0; s < supernode_count; ++s) {
    first_column_[s] = ranges[s].first;
    for (int j = ranges[s].first; j < ranges[s].end; ++j) supernode_of_[j] = s;
  }
  first_column_[supernode_count] = n;

  // Rows of each supernode: its columns, then the union of the rows of A in its columns and
  // the rows of its child supernodes, below its last column (children come first in postorder).
  std::vector<int> lower_rows, lower_cols, lower_tags;
  lower_rows.reserve(nnz);
  lower_cols.reserve(nnz);
  lower_tags.reserve(nnz);
  for (int k = 0; k < nnz; ++k) {
    lower_rows.push_back(entry_row[k]);
    lower_cols.push_back(entry_col[k]);
    lower_tags.push_back(k);
  }
  const Columns lower_by_column(n, lower_rows, lower_cols, lower_tags);
  std::vector<int> child_head(supernode_count, -1), child_next(supernode_count, -1);
  for (int s = supernode_count - 1; s >= 0; --s) {
    const int top_parent = parent[first_column_[s + 1] - 1];
    if (top_parent == -1) continue;
    const int p = supernode_of_[top_parent];
    child_next[s] = child_head[p];
    child_head[p] = s;
  }
  row_start_.assign(supernode_count + 1, 0);
  row_index_.clear();
  std::fill(mark.begin(), mark.end(), -1);
  for (int s = 0; s < supernode_count; ++s) {
    const int first = first_column_[s], end = first_column_[s + 1];
    row_start_[s] = static_cast<int>(row_index_.size());
    for (int j = first; j < end; ++j) row_index_.push_back(j);
    const size_t below_begin = row_index_.size();
    auto add = [&](int row) {
      if (row >= end && mark[row] != s) {
        mark[row] = s;
        row_index_.push_back(row);
      }
    };
    for (int j = first; j < end; ++j)
      for (int q = lower_by_column.start[j]; q < lower_by_column.start[j + 1]; ++q)
        add(lower_by_column.row[q]);
    for (int c = child_head[s]; c != -1; c = child_next[c]) {
      const int child_columns = first_column_[c + 1] - first_column_[c];
      for (int q = row_start_[c] + child_columns; q < row_start_[c + 1]; ++q) add(row_index_[q]);
    }
    std::sort(row_index_.begin() + below_begin, row_index_.end());
  }
  row_start_[supernode_count] = static_cast<int>(row_index_.size());

  // dense blocks, where each entry of A lands, workspace sizes, statistics
  block_start_.resize(supernode_count + 1);
  block_start_[0] = 0;
  stored_nonzeros_ = 0;
  supernodal_multiply_adds_ = 0.0;
  max_below_rows_ = 0;
  std::int64_t max_scaled = 0;
  value_target_.resize(nnz);
  std::vector<int>& local_row = mark;
  for (int s = 0; s < supernode_count; ++s) {
    const int first = first_column_[s], columns = first_column_[s + 1] - first;
    const int rows = row_start_[s + 1] - row_start_[s], below = rows - columns;
    block_start_[s + 1] = block_start_[s] + static_cast<std::int64_t>(rows) * columns;
    for (int q = 0; q < rows; ++q) local_row[row_index_[row_start_[s] + q]] = q;
    for (int j = first; j < first + columns; ++j)
      for (int q = lower_by_column.start[j]; q < lower_by_column.start[j + 1]; ++q)
        value_target_[lower_by_column.tag[q]] =
            block_start_[s] + static_cast<std::int64_t>(j - first) * rows +
            local_row[lower_by_column.row[q]];
    for (int c = 0; c < columns; ++c) {
      const double height = rows - c - 1.0;  // below the diagonal
      stored_nonzeros_ += rows - c;
      supernodal_multiply_adds_ += 0.5 * height * (height + 1.0);
    }
    max_below_rows_ = std::max(max_below_rows_, below);
    max_scaled = std::max(max_scaled, static_cast<std::int64_t>(rows) * columns);
  }
  // Where each supernode's Schur complement goes: its columns in groups by target supernode,
  // and for each group the rows of the update inside the target's block (symbolic, so once).
  group_start_.assign(supernode_count + 1, 0);
  groups_.clear();
  relative_rows_.clear();
  for (int s = 0; s < supernode_count; ++s) {
    group_start_[s] = static_cast<int>(groups_.size());
    const int columns = first_column_[s + 1] - first_column_[s];
    const int below = row_start_[s + 1] - row_start_[s] - columns;
    const int* rows = row_index_.data() + row_start_[s] + columns;
    for (int j = 0; j < below;) {
      const int t = supernode_of_[rows[j]];
      const int t_first = first_column_[t], t_end = first_column_[t + 1];
      const int* t_rows = row_index_.data() + row_start_[t];
      int j_end = j;
      while (j_end < below && rows[j_end] < t_end) ++j_end;
      groups_.push_back({t, j, j_end, static_cast<int>(relative_rows_.size())});
      int q = t_end - t_first;
      for (int i = j; i < below; ++i) {
        if (rows[i] < t_end) {
          relative_rows_.push_back(rows[i] - t_first);
        } else {
          while (t_rows[q] != rows[i]) ++q;
          relative_rows_.push_back(q);
        }
      }
      j = j_end;
    }
  }
  group_start_[supernode_count] = static_cast<int>(groups_.size());
  blocks_.assign(block_start_[supernode_count], 0.0);
  d_.setZero(n);
  update_.resize(max_below_rows_, max_below_rows_);
  scaled_.resize(max_scaled);
  return true;
}

bool SupernodalLdl::set_pivot_control(const std::vector<signed char>& expected_sign,
                                      double threshold, double delta) {
  if (static_cast<int>(expected_sign.size()) != n_ || static_cast<int>(new_index_.size()) != n_ ||
      !(threshold > 0.0 && threshold <= delta && delta < 1.0))
    return false;
  std::vector<signed char> ordered(n_);
  for (int i = 0; i < n_; ++i) {
    if (expected_sign[i] != 1 && expected_sign[i] != -1) return false;
    ordered[new_index_[i]] = expected_sign[i];
  }
  expected_sign_ = std::move(ordered);
  pivot_threshold_ = threshold;
  pivot_delta_ = delta;
  return true;
}

double SupernodalLdl::perturbed_pivot(int j, const double* below, int count) {
  // rare: only now is the column's magnitude worth a pass
  const double r = row_magnitude_[j];
  double c = 0.0;
  for (int i = 0; i < count; ++i) c = std::max(c, std::abs(below[i]));
  ++perturbed_pivots_;
  if (expected_sign_[j] > 0) ++perturbed_positive_pivots_;
  if (c <= pivot_threshold_ * r) ++null_pivots_;
  const double magnitude = std::max(r, c) > 0.0 ? pivot_delta_ * std::max(r, c) : pivot_delta_;
  return expected_sign_[j] * magnitude;
}

// inline: it runs once per column, the rare replacement out of line
inline bool SupernodalLdl::accept_pivot(int j, double pivot, const double* below, int count) {
  if (!std::isfinite(pivot)) return false;
  if (expected_sign_.empty()) {
    if (pivot == 0.0) return false;
  } else if (!(std::abs(pivot) > pivot_threshold_ * row_magnitude_[j])) {
    pivot = perturbed_pivot(j, below, count);
  }
  d_[j] = pivot;
  if (pivot < 0.0) ++negative_pivots_;
  return true;
}

bool SupernodalLdl::factorize(const Eigen::SparseMatrix<double>& lower) {
  factored_ = false;
  if (lower.rows() != n_ || lower.cols() != n_ || lower.nonZeros() != input_nonzeros_ ||
      !lower.isCompressed())
    return false;
  std::fill(blocks_.begin(), blocks_.end(), 0.0);
  const double* values = lower.valuePtr();
  if (expected_sign_.empty()) {
    for (Eigen::Index k = 0; k < input_nonzeros_; ++k) blocks_[value_target_[k]] += values[k];
  } else {
    // Scattered and measured in one pass over the input, column by column: a column's largest
    // entry is kept in a register, and only its rows' maxima are written at random. Row c's
    // magnitude is complete after column c (no later column of a lower triangle has row c).
    const int* outer = lower.outerIndexPtr();
    const int* inner = lower.innerIndexPtr();
    row_maximum_.assign(n_, 0.0);
    row_magnitude_.resize(n_);
    for (int c = 0; c < n_; ++c) {
      double column = 0.0;
      for (int k = outer[c]; k < outer[c + 1]; ++k) {
        blocks_[value_target_[k]] += values[k];
        const double v = std::abs(values[k]);
        double& r = row_maximum_[inner[k]];
        r = std::max(r, v);
        column = std::max(column, v);
      }
      row_magnitude_[new_index_[c]] = std::max(row_maximum_[c], column);
    }
  }
  negative_pivots_ = 0;
  perturbed_pivots_ = 0;
  perturbed_positive_pivots_ = 0;
  null_pivots_ = 0;
  for (int s = 0; s + 1 < static_cast<int>(first_column_.size()); ++s)
    if (!factor_supernode(s)) return false;
  factored_ = true;
  return true;
}

bool SupernodalLdl::factor_narrow_supernode(int s) {
  const int first = first_column_[s], columns = first_column_[s + 1] - first;
  const int rows = row_start_[s + 1] - row_start_[s], below = rows - columns;
  double* a = blocks_.data() + block_start_[s];
  // column by column, each updated by the supernode's earlier columns (left-looking)
  for (int j = 0; j < columns; ++j) {
    double* column = a + static_cast<std::int64_t>(j) * rows;
    for (int c = 0; c < j; ++c) {
      const double* earlier = a + static_cast<std::int64_t>(c) * rows;
      const double w = d_[first + c] * earlier[j];
      for (int i = j; i < rows; ++i) column[i] -= earlier[i] * w;
    }
    if (!accept_pivot(first + j, column[j], column + j + 1, rows - j - 1)) return false;
    const double pivot = d_[first + j];
    for (int i = j + 1; i < rows; ++i) column[i] /= pivot;
  }
  if (below == 0) return true;
  const double* l21 = a + columns;
  const NarrowUpdate update = kNarrowUpdate[columns - 1];
  const int* below_rows = row_index_.data() + row_start_[s] + columns;
  for (int g = group_start_[s]; g < group_start_[s + 1]; ++g) {
    const UpdateGroup& group = groups_[g];
    const int t = group.target;
    const int t_first = first_column_[t];
    const int t_height = row_start_[t + 1] - row_start_[t];
    const int* relative = relative_rows_.data() + group.relative_start - group.begin;
    for (int c = group.begin; c < group.end; ++c) {
      double* target = blocks_.data() + block_start_[t] +
                       static_cast<std::int64_t>(below_rows[c] - t_first) * t_height;
      update(l21, rows, d_.data() + first, c, below, relative, target);
    }
  }
  return true;
}

bool SupernodalLdl::factor_supernode(int s) {
  const int first = first_column_[s], columns = first_column_[s + 1] - first;
  if (columns <= kNarrowColumns) return factor_narrow_supernode(s);
  const int rows = row_start_[s + 1] - row_start_[s], below = rows - columns;
  Matrix block(blocks_.data() + block_start_[s], rows, columns);
  // Panels of columns, each factored column by column (a GEMV with the panel's earlier columns
  // per column), then the supernode's later columns updated by the whole panel (a GEMM).
  for (int p = 0; p < columns; p += kPanelWidth) {
    const int width = std::min(kPanelWidth, columns - p);
    for (int j = p; j < p + width; ++j) {
      const int done = j - p;
      if (done > 0) {
        Eigen::Map<Eigen::VectorXd> scaled_row(scaled_.data(), done);
        for (int c = 0; c < done; ++c) scaled_row[c] = d_[first + p + c] * block(j, p + c);
        block.col(j).segment(j, rows - j).noalias() -=
            block.block(j, p, rows - j, done) * scaled_row;
      }
      if (!accept_pivot(first + j, block(j, j), &block(j, j) + 1, rows - j - 1)) return false;
      block.col(j).segment(j + 1, rows - j - 1) /= d_[first + j];
    }
    const int rest = columns - p - width;
    if (rest > 0) {
      // W = L(later columns, panel) D(panel)
      Matrix scaled(scaled_.data(), rest, width);
      scaled.noalias() = block.block(p + width, p, rest, width) *
                         d_.segment(first + p, width).asDiagonal();
      block.block(p + width, p + width, rest, rest).triangularView<Eigen::Lower>() -=
          block.block(p + width, p, rest, width) * scaled.transpose();
      if (rows > columns)
        block.block(columns, p + width, below, rest).noalias() -=
            block.block(columns, p, below, width) * scaled.transpose();
    }
  }
  if (below == 0) return true;
  // Schur complement L21 D1 L21^T (lower triangle), subtracted from the ancestors' blocks
  Matrix scaled(scaled_.data(), below, columns);
  const auto l21 = block.bottomRows(below);
  scaled.noalias() = l21 * d_.segment(first, columns).asDiagonal();
  auto update = update_.topLeftCorner(below, below);
  update.triangularView<Eigen::Lower>() = l21 * scaled.transpose();
  scatter_update(s, below);
  return true;
}

void SupernodalLdl::scatter_update(int s, int below) {
  const double* update = update_.data();
  const Eigen::Index stride = update_.rows();
  for (int g = group_start_[s]; g < group_start_[s + 1]; ++g) {
    const UpdateGroup& group = groups_[g];
    const int t = group.target;
    const int t_first = first_column_[t];
    const int t_height = row_start_[t + 1] - row_start_[t];
    const int* rows = row_index_.data() + row_start_[s] + (first_column_[s + 1] - first_column_[s]);
    // relative[i - group.begin] = place of the update's row i in t's block
    const int* relative = relative_rows_.data() + group.relative_start - group.begin;
    for (int c = group.begin; c < group.end; ++c) {
      double* target = blocks_.data() + block_start_[t] +
                       static_cast<std::int64_t>(rows[c] - t_first) * t_height;
      const double* source = update + c * stride;
      for (int i = c; i < below; ++i) target[relative[i]] -= source[i];
    }
  }
}

bool SupernodalLdl::solve(Eigen::Ref<Eigen::MatrixXd> rhs) const {
  if (!factored_ || rhs.rows() != n_) return false;
  // one right-hand side at a time: Eigen's vector kernels (TRSV, GEMV) cost less per call than
  // its matrix ones on these small supernodes, and Ipopt mostly solves for one
  Eigen::VectorXd x(n_), gathered(max_below_rows_);
  const int supernode_count = supernodes();
  for (Eigen::Index column = 0; column < rhs.cols(); ++column) {
    for (int i = 0; i < n_; ++i) x[new_index_[i]] = rhs(i, column);
    // L y = b
    for (int s = 0; s < supernode_count; ++s) {
      const int first = first_column_[s], columns = first_column_[s + 1] - first;
      const int rows = row_start_[s + 1] - row_start_[s], below = rows - columns;
      if (columns <= kNarrowColumns) {
        const double* a = blocks_.data() + block_start_[s];
        const int* below_rows = row_index_.data() + row_start_[s] + columns;
        double* xs = x.data() + first;
        for (int j = 0; j < columns; ++j) {
          const double* column = a + static_cast<std::int64_t>(j) * rows;
          const double xj = xs[j];
          for (int i = j + 1; i < columns; ++i) xs[i] -= column[i] * xj;
          for (int i = 0; i < below; ++i) x[below_rows[i]] -= column[columns + i] * xj;
        }
        continue;
      }
      ConstMatrix block(blocks_.data() + block_start_[s], rows, columns);
      auto xs = x.segment(first, columns);
      block.topRows(columns).triangularView<Eigen::UnitLower>().solveInPlace(xs);
      if (below == 0) continue;
      auto product = gathered.head(below);
      product.noalias() = block.bottomRows(below) * xs;
      const int* below_rows = row_index_.data() + row_start_[s] + columns;
      for (int i = 0; i < below; ++i) x[below_rows[i]] -= product[i];
    }
    x.array() /= d_.array();
    // L^T x = y
    for (int s = supernode_count - 1; s >= 0; --s) {
      const int first = first_column_[s], columns = first_column_[s + 1] - first;
      const int rows = row_start_[s + 1] - row_start_[s], below = rows - columns;
      if (columns <= kNarrowColumns) {
        const double* a = blocks_.data() + block_start_[s];
        const int* below_rows = row_index_.data() + row_start_[s] + columns;
        double* xs = x.data() + first;
        for (int j = columns - 1; j >= 0; --j) {
          const double* column = a + static_cast<std::int64_t>(j) * rows;
          double sum = 0.0;
          for (int i = 0; i < below; ++i) sum += column[columns + i] * x[below_rows[i]];
          for (int i = j + 1; i < columns; ++i) sum += column[i] * xs[i];
          xs[j] -= sum;
        }
        continue;
      }
      ConstMatrix block(blocks_.data() + block_start_[s], rows, columns);
      auto xs = x.segment(first, columns);
      if (below > 0) {
        auto values = gathered.head(below);
        const int* below_rows = row_index_.data() + row_start_[s] + columns;
        for (int i = 0; i < below; ++i) values[i] = x[below_rows[i]];
        xs.noalias() -= block.bottomRows(below).transpose() * values;
      }
      block.topRows(columns).transpose().triangularView<Eigen::UnitUpper>().solveInPlace(xs);
    }
    for (int i = 0; i < n_; ++i) rhs(i, column) = x[new_index_[i]];
  }
  return true;
}

}  // namespace morphdrone
