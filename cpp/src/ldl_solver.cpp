#include "ldl_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <mutex>

#include "IpAlgBuilder.hpp"
#include "IpStdAugSystemSolver.hpp"
#include "IpTNLPAdapter.hpp"
#include "IpTSymLinearSolver.hpp"
#include "ipopt_ldl.hpp"

namespace morphdrone {

namespace {
// Static regularisation of the multiplier rows: a multiplier row eliminated before its variables
// gets this as its pivot, and Ipopt's iterative refinement removes its effect on the step. On
// the 56 solves of `bench/bench_replay.py mixed` 1e-10 needed fewer iterations than 1e-8 (the
// value of OSQP and Clarabel for convex problems): median / p90 42 / 167 against 46 / 380, with
// MUMPS 46 / 155.
constexpr double kRegularization = 1e-10;

// SolveOptions::ldl_relaxation as SupernodalLdl's bounds (solve() checked its six numbers).
SupernodalLdl::Relaxation relaxation_of(const std::vector<double>& given) {
  SupernodalLdl::Relaxation r;
  if (given.size() != 6) return r;
  r.always_merge_columns = static_cast<int>(given[0]);
  r.small_columns = static_cast<int>(given[1]);
  r.small_zero_fraction = given[2];
  r.medium_columns = static_cast<int>(given[3]);
  r.medium_zero_fraction = given[4];
  r.large_zero_fraction = given[5];
  return r;
}

// The orderings computed so far in this process, by matrix pattern: a co-design solves thousands
// of problems with a handful of patterns, and AMD takes half of an analysis (opt4: 19 ms with
// AMD, 9 ms with the ordering known; bench/cpp/bench_ldl prints both).
class OrderingCache {
 public:
  bool find(const Eigen::SparseMatrix<double>& lower, std::vector<int>& position) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& e : entries_)
      if (same_pattern(e, lower)) {
        position = e.position;
        return true;
      }
    return false;
  }
  void add(const Eigen::SparseMatrix<double>& lower, const std::vector<int>& position) {
    const int* outer = lower.outerIndexPtr();
    const int* inner = lower.innerIndexPtr();
    Entry e{std::vector<int>(outer, outer + lower.cols() + 1),
            std::vector<int>(inner, inner + lower.nonZeros()), position};
    std::lock_guard<std::mutex> lock(mutex_);
    if (entries_.size() >= kCapacity) entries_.pop_front();
    entries_.push_back(std::move(e));
  }

 private:
  static constexpr size_t kCapacity = 32;
  struct Entry {
    std::vector<int> outer, inner, position;
  };
  static bool same_pattern(const Entry& e, const Eigen::SparseMatrix<double>& lower) {
    return e.outer.size() == static_cast<size_t>(lower.cols() + 1) &&
           e.inner.size() == static_cast<size_t>(lower.nonZeros()) &&
           std::equal(e.outer.begin(), e.outer.end(), lower.outerIndexPtr()) &&
           std::equal(e.inner.begin(), e.inner.end(), lower.innerIndexPtr());
  }
  std::mutex mutex_;
  std::deque<Entry> entries_;
};

OrderingCache& ordering_cache() {
  static OrderingCache cache;
  return cache;
}

// SolveOptions::ldl_dump_kkt, for bench/cpp/bench_ldl: the matrix (regularised, lower triangle)
// as prefix.mtx. A diagnostic asked for by name, so a failure to write says so.
void dump_matrix(const Eigen::SparseMatrix<double>& lower, const std::string& prefix) {
  const std::string path = prefix + ".mtx";
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "morphdrone: ldl_dump_kkt: cannot write %s\n", path.c_str());
    return;
  }
  std::fprintf(out, "%%%%MatrixMarket matrix coordinate real symmetric\n%ld %ld %ld\n",
               long(lower.rows()), long(lower.cols()), long(lower.nonZeros()));
  for (int c = 0; c < lower.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(lower, c); it; ++it)
      std::fprintf(out, "%ld %d %.17g\n", long(it.row()) + 1, c + 1, it.value());
  std::fclose(out);
}

// adds the wall time of its scope to statistics->seconds
class ScopeTimer {
 public:
  explicit ScopeTimer(LdlStatistics* statistics)
      : statistics_(statistics), start_(std::chrono::steady_clock::now()) {}
  ~ScopeTimer() {
    if (statistics_ != nullptr)
      statistics_->seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  LdlStatistics* statistics_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

LdlSolver::LdlSolver(int n_equalities, int n_inequalities, const SolveOptions& options,
                     LdlStatistics* statistics)
    : n_equalities_(n_equalities),
      n_inequalities_(n_inequalities),
      statistics_(statistics),
      relaxation_(relaxation_of(options.ldl_relaxation)),
      dump_prefix_(options.ldl_dump_kkt),
      use_simplicial_(options.ldl_factorization == "simplicial") {}

bool LdlSolver::InitializeImpl(const Ipopt::OptionsList&, const std::string&) { return true; }

Ipopt::ESymSolverStatus LdlSolver::InitializeStructure(Ipopt::Index dim, Ipopt::Index nonzeros,
                                                       const Ipopt::Index* ia,
                                                       const Ipopt::Index* ja) {
  const ScopeTimer timer(statistics_);
  // The augmented system is [x, s, c, d] with dim = n_x + m_d + m_c + m_d.
  const int n_x = dim - n_equalities_ - 2 * n_inequalities_;
  if (n_x <= 0) return Ipopt::SYMSOLVER_FATAL_ERROR;
  dim_ = dim;
  first_multiplier_row_ = n_x + n_inequalities_;
  // Ipopt's CSR of the upper triangle, row by row, is our lower triangle column by column; add
  // the diagonal wherever Ipopt leaves it out so every row can be regularised.
  std::vector<Eigen::Triplet<double>> pattern;
  pattern.reserve(nonzeros + dim);
  std::vector<char> has_diagonal(dim, 0);
  for (int r = 0; r < dim; ++r)
    for (int k = ia[r]; k < ia[r + 1]; ++k) {
      if (ja[k] < r) return Ipopt::SYMSOLVER_FATAL_ERROR;  // not the format we asked for
      pattern.emplace_back(ja[k], r, 1.0);
      if (ja[k] == r) has_diagonal[r] = 1;
    }
  for (int r = 0; r < dim; ++r)
    if (!has_diagonal[r]) pattern.emplace_back(r, r, 1.0);
  matrix_.resize(dim, dim);
  matrix_.setFromTriplets(pattern.begin(), pattern.end());
  matrix_.makeCompressed();
  // where each of Ipopt's entries lands (duplicates were summed by Ipopt's converter)
  position_.assign(nonzeros, -1);
  diagonal_.assign(dim, -1);
  const int* outer = matrix_.outerIndexPtr();
  const int* inner = matrix_.innerIndexPtr();
  for (int c = 0; c < dim; ++c) {
    for (int k = ia[c]; k < ia[c + 1]; ++k)
      position_[k] = static_cast<int>(std::lower_bound(inner + outer[c], inner + outer[c + 1], ja[k]) - inner);
    for (int q = outer[c]; q < outer[c + 1]; ++q)
      if (inner[q] == c) diagonal_[c] = q;
  }
  values_.assign(nonzeros, 0.0);
  factor_ok_ = false;
  if (!use_simplicial_) {
    supernodal_ = SupernodalLdl(relaxation_);
    std::vector<int> position;
    if (ordering_cache().find(matrix_, position))
      return supernodal_.analyze(matrix_, position) ? Ipopt::SYMSOLVER_SUCCESS
                                                    : Ipopt::SYMSOLVER_FATAL_ERROR;
    if (!supernodal_.analyze(matrix_)) return Ipopt::SYMSOLVER_FATAL_ERROR;
    ordering_cache().add(matrix_, supernodal_.position());
    return Ipopt::SYMSOLVER_SUCCESS;
  }
  ldl_.analyzePattern(matrix_);
  return ldl_.info() == Eigen::Success ? Ipopt::SYMSOLVER_SUCCESS : Ipopt::SYMSOLVER_FATAL_ERROR;
}

Ipopt::ESymSolverStatus LdlSolver::factorize() {
  if (statistics_ != nullptr) ++statistics_->factorizations;
  double* a = matrix_.valuePtr();
  std::fill(a, a + matrix_.nonZeros(), 0.0);
  for (size_t k = 0; k < position_.size(); ++k) a[position_[k]] += values_[k];
  for (int r = first_multiplier_row_; r < dim_; ++r) a[diagonal_[r]] -= kRegularization;
  if (!dump_prefix_.empty() && statistics_ != nullptr && !statistics_->kkt_dumped) {
    statistics_->kkt_dumped = true;  // once per solve: the statistics span its attempts
    dump_matrix(matrix_, dump_prefix_);
  }
  factor_ok_ = false;
  if (!use_simplicial_) {
    // fails on an exactly zero or a non-finite pivot
    if (!supernodal_.factorize(matrix_)) return Ipopt::SYMSOLVER_SINGULAR;
    negative_pivots_ = supernodal_.negative_pivots();
    factor_ok_ = true;
    return Ipopt::SYMSOLVER_SUCCESS;
  }
  ldl_.factorize(matrix_);  // fails on an exactly zero pivot
  if (ldl_.info() != Eigen::Success) return Ipopt::SYMSOLVER_SINGULAR;
  const Eigen::VectorXd& d = ldl_.vectorD();
  if (!d.allFinite()) return Ipopt::SYMSOLVER_SINGULAR;
  negative_pivots_ = static_cast<int>((d.array() < 0).count());
  factor_ok_ = true;
  return Ipopt::SYMSOLVER_SUCCESS;
}

Ipopt::ESymSolverStatus LdlSolver::MultiSolve(bool new_matrix, const Ipopt::Index*,
                                              const Ipopt::Index*, Ipopt::Index nrhs,
                                              double* rhs_vals, bool check_NegEVals,
                                              Ipopt::Index numberOfNegEVals) {
  const ScopeTimer timer(statistics_);
  if (new_matrix || !factor_ok_) {
    const Ipopt::ESymSolverStatus status = factorize();
    if (status != Ipopt::SYMSOLVER_SUCCESS) return status;
  }
  if (check_NegEVals && negative_pivots_ != numberOfNegEVals) return Ipopt::SYMSOLVER_WRONG_INERTIA;
  if (!use_simplicial_) {
    Eigen::Map<Eigen::MatrixXd> b(rhs_vals, dim_, nrhs);
    supernodal_.solve(b);
    return b.allFinite() ? Ipopt::SYMSOLVER_SUCCESS : Ipopt::SYMSOLVER_SINGULAR;
  }
  for (int i = 0; i < nrhs; ++i) {
    Eigen::Map<Eigen::VectorXd> b(rhs_vals + static_cast<size_t>(i) * dim_, dim_);
    b = ldl_.solve(b);
    if (!b.allFinite()) return Ipopt::SYMSOLVER_SINGULAR;
  }
  return Ipopt::SYMSOLVER_SUCCESS;
}

bool ldl_solver_available() { return true; }

Ipopt::ApplicationReturnStatus optimize_with_ldl(Ipopt::IpoptApplication& app,
                                                 const Ipopt::SmartPtr<Ipopt::TNLP>& nlp,
                                                 int n_equalities, int n_inequalities,
                                                 const SolveOptions& options,
                                                 LdlStatistics* statistics) {
  // what OptimizeTNLP does, with Ipopt's "custom" linear solver: our LDL^T behind Ipopt's own
  // assembly of the augmented system (StdAugSystemSolver) and triplet-to-CSR conversion
  Ipopt::SmartPtr<Ipopt::SparseSymLinearSolverInterface> ldl =
      new LdlSolver(n_equalities, n_inequalities, options, statistics);
  Ipopt::SmartPtr<Ipopt::SymLinearSolver> linear = new Ipopt::TSymLinearSolver(ldl, nullptr);
  Ipopt::SmartPtr<Ipopt::AugSystemSolver> augmented = new Ipopt::StdAugSystemSolver(*linear);
  Ipopt::SmartPtr<Ipopt::AlgorithmBuilder> builder = new Ipopt::AlgorithmBuilder(augmented);
  app.Options()->SetStringValue("linear_solver", "custom");
  Ipopt::SmartPtr<Ipopt::NLP> adapter =
      new Ipopt::TNLPAdapter(Ipopt::GetRawPtr(nlp), Ipopt::ConstPtr(app.Jnlst()));
  return app.OptimizeNLP(adapter, builder);
}

}  // namespace morphdrone
