// The Ipopt TNLP adapter over a Transcription (nlp_adapter.hpp).
#include "solver/nlp_adapter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace morphdrone {
namespace detail {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool Nlp::get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                  IndexStyleEnum& style) {
  n = t_.n_variables();
  m = t_.n_constraints();
  nnz_jac = t_.jacobian_nnz();
  nnz_h = t_.hessian_nnz();
  style = C_STYLE;
  return true;
}
bool Nlp::get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) {
  std::copy(t_.x_lower().begin(), t_.x_lower().end(), xl);
  std::copy(t_.x_upper().begin(), t_.x_upper().end(), xu);
  std::copy(t_.g_lower().begin(), t_.g_lower().end(), gl);
  std::copy(t_.g_upper().begin(), t_.g_upper().end(), gu);
  (void)n;
  (void)m;
  return true;
}
bool Nlp::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                        Index m, bool init_lambda, Number* lambda) {
  if (init_x) std::copy(start_.begin(), start_.begin() + n, x);
  if (init_z || init_lambda) {  // warm start: multipliers of a previous solution
    if (static_cast<Index>(z_lower_.size()) != n || static_cast<Index>(lambda_.size()) != m)
      return false;
    if (init_z) {
      std::copy(z_lower_.begin(), z_lower_.end(), z_L);
      std::copy(z_upper_.begin(), z_upper_.end(), z_U);
    }
    if (init_lambda) std::copy(lambda_.begin(), lambda_.end(), lambda);
  }
  return true;
}
bool Nlp::eval_f(Index, const Number* x, bool new_x, Number& f) {
  ScopedTimer timer{eval_seconds_};
  if (new_x) t_.invalidate();
  f = t_.objective(x);
  return std::isfinite(f);
}
bool Nlp::eval_grad_f(Index, const Number* x, bool new_x, Number* g) {
  ScopedTimer timer{eval_seconds_};
  if (new_x) t_.invalidate();
  t_.objective_gradient(x, g);
  return true;
}
bool Nlp::eval_g(Index, const Number* x, bool new_x, Index m, Number* g) {
  ScopedTimer timer{eval_seconds_};
  if (new_x) t_.invalidate();
  t_.constraints(x, g);
  for (Index i = 0; i < m; ++i)
    if (!std::isfinite(g[i])) return false;
  return true;
}
bool Nlp::eval_jac_g(Index, const Number* x, bool new_x, Index, Index nele, Index* row, Index* col,
                Number* values) {
  if (values == nullptr) {
    for (Index i = 0; i < nele; ++i) {
      row[i] = t_.jacobian_rows()[i];
      col[i] = t_.jacobian_cols()[i];
    }
    return true;
  }
  ScopedTimer timer{eval_seconds_};
  if (new_x) t_.invalidate();
  t_.jacobian(x, values);
  return true;
}
bool Nlp::eval_h(Index, const Number* x, bool new_x, Number obj_factor, Index, const Number* lambda,
            bool, Index nele, Index* row, Index* col, Number* values) {
  if (values == nullptr) {
    for (Index i = 0; i < nele; ++i) {
      row[i] = t_.hessian_rows()[i];
      col[i] = t_.hessian_cols()[i];
    }
    return true;
  }
  ScopedTimer timer{eval_seconds_};
  if (new_x) t_.invalidate();
  t_.hessian(x, obj_factor, lambda, values);
  if (log_blocking_bounds_) log_blocking(x);
  return true;
}
bool Nlp::get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n,
                            Number* x_scaling, bool& use_g_scaling, Index m,
                            Number* g_scaling) {
  std::vector<double> xs, gs;
  t_.scaling(xs, gs);
  obj_scaling = 1.0;
  use_x_scaling = use_g_scaling = true;
  std::copy(xs.begin(), xs.begin() + n, x_scaling);
  std::copy(gs.begin(), gs.begin() + m, g_scaling);
  return true;
}
bool Nlp::intermediate_callback(Ipopt::AlgorithmMode mode, Index, Number, Number, Number, Number,
                           Number, Number, Number, Number, Index,
                           const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  // Ipopt 3.11 checks max_cpu_time in its main loop only: a restoration phase could run on
  // past it (seen: 3.5 min of CPU against a 60 s limit). Check it here, in every mode.
  if (max_cpu_seconds_ > 0 && thread_cpu_seconds() - cpu_start_ > max_cpu_seconds_) {
    cpu_exceeded_ = true;
    return false;
  }
  restoration_run_ = mode == Ipopt::RestorationPhaseMode ? restoration_run_ + 1 : 0;
  if (max_restoration_ > 0 && restoration_run_ > max_restoration_) {
    restoration_stalled_ = true;
    return false;  // Ipopt ends with User_Requested_Stop
  }
  return true;
}
void Nlp::finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                       const Number* z_U, Index m, const Number*, const Number* lambda,
                       Number obj, const Ipopt::IpoptData*,
                       Ipopt::IpoptCalculatedQuantities*) {
  solution_.assign(x, x + n);
  z_lower_.assign(z_L, z_L + n);
  z_upper_.assign(z_U, z_U + n);
  lambda_.assign(lambda, lambda + m);
  objective_ = obj;
}

void Nlp::log_blocking(const double* x) {
  const int n = t_.n_variables(), m = t_.n_constraints();
  std::vector<double> g(m);
  t_.constraints(x, g.data());
  if (!prev_x_.empty()) {
    std::vector<std::pair<double, std::string>> hits;
    auto check = [&](double now, double before, double lo, double hi, const std::string& what) {
      if (std::isfinite(lo) && lo > -1e19 && before - lo > 0) {
        double r = (now - lo) / (before - lo);
        if (r < 0.05) hits.emplace_back(r, what + " lower");
      }
      if (std::isfinite(hi) && hi < 1e19 && hi - before > 0) {
        double r = (hi - now) / (hi - before);
        if (r < 0.05) hits.emplace_back(r, what + " upper");
      }
    };
    const int nx = t_.nx();
    for (int i = 0; i < n; ++i) {
      if (t_.x_lower()[i] == t_.x_upper()[i]) continue;
      std::string what = i < (t_.knots() + 1) * nx
                             ? "var k" + std::to_string(i / nx) + " #" + std::to_string(i % nx)
                             : "dt" + std::to_string(i - (t_.knots() + 1) * nx);
      check(x[i], prev_x_[i], t_.x_lower()[i], t_.x_upper()[i], what);
    }
    for (int i = 0; i < m; ++i) {
      if (t_.g_lower()[i] == t_.g_upper()[i]) continue;
      check(g[i], prev_g_[i], t_.g_lower()[i], t_.g_upper()[i], t_.describe_constraint(i));
    }
    std::sort(hits.begin(), hits.end());
    std::fprintf(stderr, "step %d:", ++step_);
    for (size_t h = 0; h < std::min<size_t>(hits.size(), 4); ++h)
      std::fprintf(stderr, " [%.3f %s]", hits[h].first, hits[h].second.c_str());
    std::fprintf(stderr, " (%zu)\n", hits.size());
  }
  prev_x_.assign(x, x + n);
  prev_g_ = g;
}

}  // namespace detail
}  // namespace morphdrone
