// The Ipopt TNLP adapter over a Transcription: bounds, start point (with multipliers for a
// warm start), the callbacks, our scaling, the CPU and restoration limits checked at every
// iterate, and the solution with its multipliers.
#pragma once

#include <IpTNLP.hpp>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "transcription.hpp"

namespace morphdrone {
namespace detail {

using Ipopt::Index;
using Ipopt::Number;

// CPU time of the calling thread: solves on other threads do not count against a solve's limit.
double thread_cpu_seconds();

struct ScopedTimer {
  double& total;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~ScopedTimer() {
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

// Ipopt TNLP over a Transcription.
class Nlp : public Ipopt::TNLP {
 public:
  Nlp(Transcription& t, std::vector<double> start) : t_(t), start_(std::move(start)) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override;
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override;
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override;
  bool eval_f(Index, const Number* x, bool new_x, Number& f) override;
  bool eval_grad_f(Index, const Number* x, bool new_x, Number* g) override;
  bool eval_g(Index, const Number* x, bool new_x, Index m, Number* g) override;
  bool eval_jac_g(Index, const Number* x, bool new_x, Index, Index nele, Index* row, Index* col,
                  Number* values) override;
  bool eval_h(Index, const Number* x, bool new_x, Number obj_factor, Index, const Number* lambda,
              bool, Index nele, Index* row, Index* col, Number* values) override;
  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n,
                              Number* x_scaling, bool& use_g_scaling, Index m,
                              Number* g_scaling) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override;
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda,
                         Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override;

  // multipliers: set before a warm start, filled by finalize_solution
  std::vector<double> z_lower_, z_upper_, lambda_;

  std::vector<double> solution_;
  int max_restoration_ = 0, restoration_run_ = 0;
  bool log_blocking_bounds_ = false;  // SolveOptions::log_blocking_bounds
  bool restoration_stalled_ = false, cpu_exceeded_ = false;
  double max_cpu_seconds_ = 0.0, cpu_start_ = thread_cpu_seconds();
  double objective_ = 0.0;
  double eval_seconds_ = 0.0;  // wall time in our callbacks (generated functions and assembly)

 private:
  // SolveOptions::log_blocking_bounds: at each new iterate, the bounds that the
  // last step came within 5 % of, closest first: the ones that cut it short through Ipopt's
  // fraction-to-the-boundary rule. "var kK #I" is knot K's variable I (layout::KnotVariables).
  void log_blocking(const double* x);
  std::vector<double> prev_x_, prev_g_;
  int step_ = 0;

  Transcription& t_;
  std::vector<double> start_;
};

}  // namespace detail
}  // namespace morphdrone
