#include "ldl_solver.hpp"

#include <algorithm>
#include <atomic>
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

// The dynamic regularisation's thresholds, one per quality level (IncreaseQuality moves up).
// 1e-14 leaves the static regularisation's pivots alone (-1e-10 against rows of magnitude up to
// 1e4) and catches pivots that cancellation has left at rounding level; at 1e-6 the factor's
// entries are bounded by 1e6, and a larger perturbation is no longer undone by refinement.
constexpr double kPivotThresholds[] = {1e-14, 1e-12, 1e-10, 1e-8, 1e-6};
constexpr int kQualityLevels = sizeof(kPivotThresholds) / sizeof(kPivotThresholds[0]);

// A perturbed pivot's magnitude relative to its row (and column): the static regularisation's,
// or the threshold when that is larger.
double pivot_delta(double threshold) { return std::max(kRegularization, threshold); }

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
  if (n_x <= 0) {
    gave_up_ = true;
    return Ipopt::SYMSOLVER_FATAL_ERROR;
  }
  dim_ = dim;
  first_multiplier_row_ = n_x + n_inequalities_;
  // Ipopt's CSR of the upper triangle, row by row, is our lower triangle column by column; add
  // the diagonal wherever Ipopt leaves it out so every row can be regularised.
  std::vector<Eigen::Triplet<double>> pattern;
  pattern.reserve(nonzeros + dim);
  std::vector<char> has_diagonal(dim, 0);
  for (int r = 0; r < dim; ++r)
    for (int k = ia[r]; k < ia[r + 1]; ++k) {
      if (ja[k] < r) {  // not the format we asked for
        gave_up_ = true;
        return Ipopt::SYMSOLVER_FATAL_ERROR;
      }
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
  // Ipopt's entries distinct (its converter sums duplicates): factorize() then writes each
  // entry once instead of clearing the matrix and adding
  std::vector<char> hit(matrix_.nonZeros(), 0);
  distinct_ = true;
  for (int p : position_) {
    distinct_ = distinct_ && !hit[p];
    hit[p] = 1;
  }
  added_.clear();
  for (int q = 0; q < matrix_.nonZeros(); ++q)
    if (!hit[q]) added_.push_back(q);
  values_.assign(nonzeros, 0.0);
  factor_ok_ = false;
  expected_sign_.assign(dim, 1);
  std::fill(expected_sign_.begin() + first_multiplier_row_, expected_sign_.end(), -1);
  if (!use_simplicial_) {
    supernodal_ = SupernodalLdl(relaxation_);
    std::vector<int> position;
    bool analysed;
    if (ordering_cache().find(matrix_, position)) {
      analysed = supernodal_.analyze(matrix_, position);
    } else {
      analysed = supernodal_.analyze(matrix_);
      if (analysed) ordering_cache().add(matrix_, supernodal_.position());
    }
    if (!analysed || !supernodal_.set_pivot_control(expected_sign_, pivot_threshold(),
                                                  pivot_delta(pivot_threshold()))) {
      gave_up_ = true;
      return Ipopt::SYMSOLVER_FATAL_ERROR;
    }
    return Ipopt::SYMSOLVER_SUCCESS;
  }
  ldl_.analyzePattern(matrix_);
  if (ldl_.info() == Eigen::Success) return Ipopt::SYMSOLVER_SUCCESS;
  gave_up_ = true;
  return Ipopt::SYMSOLVER_FATAL_ERROR;
}

double LdlSolver::pivot_threshold() const { return kPivotThresholds[quality_level_]; }

bool LdlSolver::IncreaseQuality() {
  if (use_simplicial_ || quality_level_ + 1 >= kQualityLevels) {
    gave_up_ = true;
    return false;
  }
  ++quality_level_;
  if (statistics_ != nullptr) ++statistics_->quality_increases;
  // the next MultiSolve factors again, with the larger threshold
  factor_ok_ = false;
  if (dim_ > 0 && !supernodal_.set_pivot_control(expected_sign_, pivot_threshold(),
                                                  pivot_delta(pivot_threshold()))) {
    gave_up_ = true;
    return false;
  }
  return true;
}

Ipopt::ESymSolverStatus LdlSolver::factorize() {
  if (statistics_ != nullptr) ++statistics_->factorizations;
  double* a = matrix_.valuePtr();
  if (distinct_) {
    for (int q : added_) a[q] = 0.0;
    for (size_t k = 0; k < position_.size(); ++k) a[position_[k]] = values_[k];
  } else {
    std::fill(a, a + matrix_.nonZeros(), 0.0);
    for (size_t k = 0; k < position_.size(); ++k) a[position_[k]] += values_[k];
  }
  for (int r = first_multiplier_row_; r < dim_; ++r) a[diagonal_[r]] -= kRegularization;
  if (!dump_prefix_.empty() && statistics_ != nullptr && !statistics_->kkt_dumped) {
    statistics_->kkt_dumped = true;  // once per solve: the statistics span its attempts
    dump_matrix(matrix_, dump_prefix_);
  }
  factor_ok_ = false;
  if (!use_simplicial_) {
    // fails on a non-finite pivot (tiny ones are perturbed)
    if (!supernodal_.factorize(matrix_)) return Ipopt::SYMSOLVER_SINGULAR;
    if (statistics_ != nullptr) statistics_->perturbed_pivots += supernodal_.perturbed_pivots();
    negative_pivots_ = supernodal_.negative_pivots();
    // A null pivot: the matrix is singular. A perturbed primal pivot: the Hessian block is
    // singular in this elimination order (a variable with a zero Hessian entry, eliminated
    // before its constraints); a local perturbation would change the step behind Ipopt's back
    // (on opt1's slalom: 55 iterations instead of 37), so Ipopt is told, and perturbs the whole
    // Hessian block itself (delta_w) as with any singular matrix. Perturbed multiplier pivots
    // are the multiplier block's regularisation, which Ipopt's refinement undoes.
    if (supernodal_.null_pivots() > 0 || supernodal_.perturbed_positive_pivots() > 0)
      return Ipopt::SYMSOLVER_SINGULAR;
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

namespace {

using Ipopt::Index;
using Ipopt::Number;

// A TNLP that forwards to another and keeps the start it gave first (x, and the multipliers when
// Ipopt asked for them): a rerun then starts where the first run started, although the first
// run's finalize_solution has overwritten the warm-start multipliers the wrapped TNLP holds.
class StartReplay final : public Ipopt::TNLP {
 public:
  explicit StartReplay(const Ipopt::SmartPtr<Ipopt::TNLP>& inner) : inner_(inner) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    return inner_->get_nlp_info(n, m, nnz_jac_g, nnz_h_lag, index_style);
  }
  bool get_var_con_metadata(Index n, StringMetaDataMapType& var_string_md,
                            IntegerMetaDataMapType& var_integer_md,
                            NumericMetaDataMapType& var_numeric_md, Index m,
                            StringMetaDataMapType& con_string_md,
                            IntegerMetaDataMapType& con_integer_md,
                            NumericMetaDataMapType& con_numeric_md) override {
    return inner_->get_var_con_metadata(n, var_string_md, var_integer_md, var_numeric_md, m,
                                        con_string_md, con_integer_md, con_numeric_md);
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    return inner_->get_bounds_info(n, x_l, x_u, m, g_l, g_u);
  }
  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n, Number* x_scaling,
                              bool& use_g_scaling, Index m, Number* g_scaling) override {
    return inner_->get_scaling_parameters(obj_scaling, use_x_scaling, n, x_scaling, use_g_scaling,
                                          m, g_scaling);
  }
  bool get_variables_linearity(Index n, LinearityType* var_types) override {
    return inner_->get_variables_linearity(n, var_types);
  }
  bool get_constraints_linearity(Index m, LinearityType* const_types) override {
    return inner_->get_constraints_linearity(m, const_types);
  }
  // Ipopt may ask for the parts in separate calls (x, then the multipliers): each part comes from
  // the wrapped TNLP the first time it is asked for, and from the record afterwards.
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    const bool new_x = init_x && !have_x_, new_z = init_z && !have_z_,
               new_lambda = init_lambda && !have_lambda_;
    if (new_x || new_z || new_lambda) {
      if (!inner_->get_starting_point(n, new_x, x, new_z, z_L, z_U, m, new_lambda, lambda))
        return false;
      if (new_x) x_.assign(x, x + n);
      if (new_z) {
        z_lower_.assign(z_L, z_L + n);
        z_upper_.assign(z_U, z_U + n);
      }
      if (new_lambda) lambda_.assign(lambda, lambda + m);
      have_x_ = have_x_ || new_x;
      have_z_ = have_z_ || new_z;
      have_lambda_ = have_lambda_ || new_lambda;
    }
    auto replay = [](bool wanted, const std::vector<double>& from, Number* to, Index size) {
      if (!wanted) return true;
      if (static_cast<Index>(from.size()) != size) return false;
      std::copy(from.begin(), from.end(), to);
      return true;
    };
    return replay(init_x, x_, x, n) && replay(init_z, z_lower_, z_L, n) &&
           replay(init_z, z_upper_, z_U, n) && replay(init_lambda, lambda_, lambda, m);
  }
  bool get_warm_start_iterate(Ipopt::IteratesVector& warm_start_iterate) override {
    return inner_->get_warm_start_iterate(warm_start_iterate);
  }
  bool eval_f(Index n, const Number* x, bool new_x, Number& obj_value) override {
    return inner_->eval_f(n, x, new_x, obj_value);
  }
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad_f) override {
    return inner_->eval_grad_f(n, x, new_x, grad_f);
  }
  bool eval_g(Index n, const Number* x, bool new_x, Index m, Number* g) override {
    return inner_->eval_g(n, x, new_x, m, g);
  }
  bool eval_jac_g(Index n, const Number* x, bool new_x, Index m, Index nele_jac, Index* iRow,
                  Index* jCol, Number* values) override {
    return inner_->eval_jac_g(n, x, new_x, m, nele_jac, iRow, jCol, values);
  }
  bool eval_h(Index n, const Number* x, bool new_x, Number obj_factor, Index m,
              const Number* lambda, bool new_lambda, Index nele_hess, Index* iRow, Index* jCol,
              Number* values) override {
    return inner_->eval_h(n, x, new_x, obj_factor, m, lambda, new_lambda, nele_hess, iRow, jCol,
                          values);
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number* g, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override {
    inner_->finalize_solution(status, n, x, z_L, z_U, m, g, lambda, obj_value, ip_data, ip_cq);
  }
  void finalize_metadata(Index n, const StringMetaDataMapType& var_string_md,
                         const IntegerMetaDataMapType& var_integer_md,
                         const NumericMetaDataMapType& var_numeric_md, Index m,
                         const StringMetaDataMapType& con_string_md,
                         const IntegerMetaDataMapType& con_integer_md,
                         const NumericMetaDataMapType& con_numeric_md) override {
    inner_->finalize_metadata(n, var_string_md, var_integer_md, var_numeric_md, m, con_string_md,
                              con_integer_md, con_numeric_md);
  }
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj_value,
                             Number inf_pr, Number inf_du, Number mu, Number d_norm,
                             Number regularization_size, Number alpha_du, Number alpha_pr,
                             Index ls_trials, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override {
    return inner_->intermediate_callback(mode, iter, obj_value, inf_pr, inf_du, mu, d_norm,
                                         regularization_size, alpha_du, alpha_pr, ls_trials,
                                         ip_data, ip_cq);
  }
  Index get_number_of_nonlinear_variables() override {
    return inner_->get_number_of_nonlinear_variables();
  }
  bool get_list_of_nonlinear_variables(Index num_nonlin_vars, Index* pos_nonlin_vars) override {
    return inner_->get_list_of_nonlinear_variables(num_nonlin_vars, pos_nonlin_vars);
  }

 private:
  Ipopt::SmartPtr<Ipopt::TNLP> inner_;
  bool have_x_ = false, have_z_ = false, have_lambda_ = false;
  std::vector<double> x_, z_lower_, z_upper_, lambda_;
};

// Failures that a different linear solver may avoid: a step the linear algebra could not
// compute, always; the ends a bad step leads to, when the LDL^T gave up during the run. Not the
// limits (iterations, time), not an infeasible problem, not a bad evaluation or option.
bool needs_mumps_fallback(Ipopt::ApplicationReturnStatus status, bool ldl_gave_up) {
  switch (status) {
    case Ipopt::Error_In_Step_Computation:
      return true;
    case Ipopt::Restoration_Failed:
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Unrecoverable_Exception:
    case Ipopt::NonIpopt_Exception_Thrown:
    case Ipopt::Internal_Error:
      return ldl_gave_up;
    default:
      return false;
  }
}

std::atomic<bool> fallback_warned{false};

}  // namespace

Ipopt::ApplicationReturnStatus optimize_with_ldl(Ipopt::IpoptApplication& app,
                                                 const Ipopt::SmartPtr<Ipopt::TNLP>& nlp,
                                                 int n_equalities, int n_inequalities,
                                                 const SolveOptions& options,
                                                 LdlStatistics* statistics) {
  std::string linear_solver;
  const bool had_linear_solver = app.Options()->GetStringValue("linear_solver", linear_solver, "");
  const Ipopt::SmartPtr<Ipopt::TNLP> replay = new StartReplay(nlp);
  // what OptimizeTNLP does, with Ipopt's "custom" linear solver: our LDL^T behind Ipopt's own
  // assembly of the augmented system (StdAugSystemSolver) and triplet-to-CSR conversion
  const Ipopt::SmartPtr<LdlSolver> ldl =
      new LdlSolver(n_equalities, n_inequalities, options, statistics);
  Ipopt::SmartPtr<Ipopt::SymLinearSolver> linear =
      new Ipopt::TSymLinearSolver(Ipopt::GetRawPtr(ldl), nullptr);
  Ipopt::SmartPtr<Ipopt::AugSystemSolver> augmented = new Ipopt::StdAugSystemSolver(*linear);
  Ipopt::SmartPtr<Ipopt::AlgorithmBuilder> builder = new Ipopt::AlgorithmBuilder(augmented);
  app.Options()->SetStringValue("linear_solver", "custom");
  Ipopt::SmartPtr<Ipopt::NLP> adapter =
      new Ipopt::TNLPAdapter(Ipopt::GetRawPtr(replay), Ipopt::ConstPtr(app.Jnlst()));
  Ipopt::ApplicationReturnStatus status = app.OptimizeNLP(adapter, builder);
  if (needs_mumps_fallback(status, ldl->gave_up())) {
    if (!fallback_warned.exchange(true))
      std::fprintf(stderr,
                   "morphdrone: warning: the LDL^T linear solver failed (Ipopt status %d); the "
                   "attempt is rerun with MUMPS from the same start. Trajectory.mumps_fallbacks "
                   "counts these reruns; this warning is printed once per process.\n",
                   static_cast<int>(status));
    if (statistics != nullptr) ++statistics->mumps_fallbacks;
    app.Options()->SetStringValue("linear_solver", "mumps");
    status = optimize_with_ipopt_solver(app, replay);
  }
  // a later OptimizeTNLP on this app uses the linear solver it had (OptionsList cannot unset)
  if (!had_linear_solver) {
    const Ipopt::SmartPtr<const Ipopt::RegisteredOption> option =
        app.RegOptions()->GetOption("linear_solver");
    linear_solver = Ipopt::IsValid(option) ? option->DefaultString() : "mumps";
  }
  app.Options()->SetStringValue("linear_solver", linear_solver);
  return status;
}

}  // namespace morphdrone
