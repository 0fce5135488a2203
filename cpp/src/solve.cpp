// Ipopt interface, initial guess and result extraction of one trajectory optimisation.
#include <IpIpoptApplication.hpp>
#include <IpRegOptions.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "ipopt_ldl.hpp"
#include "transcription.hpp"

namespace morphdrone {
namespace {

using Ipopt::Index;
using Ipopt::Number;

std::string field_error(const std::string& field, const std::string& what) {
  return "scenario field '" + field + "': " + what;
}

void check_finite(const Eigen::MatrixXd& v, const std::string& field) {
  if (!v.allFinite()) throw std::invalid_argument(field_error(field, "has NaN or infinite values"));
}

struct ScopedTimer {
  double& total;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~ScopedTimer() {
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

// CPU time of the calling thread: solves on other threads do not count against a solve's limit.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Ipopt TNLP over a Transcription.
class Nlp : public Ipopt::TNLP {
 public:
  Nlp(Transcription& t, std::vector<double> start) : t_(t), start_(std::move(start)) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = t_.n_variables();
    m = t_.n_constraints();
    nnz_jac = t_.jacobian_nnz();
    nnz_h = t_.hessian_nnz();
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    std::copy(t_.x_lower().begin(), t_.x_lower().end(), xl);
    std::copy(t_.x_upper().begin(), t_.x_upper().end(), xu);
    std::copy(t_.g_lower().begin(), t_.g_lower().end(), gl);
    std::copy(t_.g_upper().begin(), t_.g_upper().end(), gu);
    (void)n;
    (void)m;
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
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
  bool eval_f(Index, const Number* x, bool new_x, Number& f) override {
    ScopedTimer timer{eval_seconds_};
    if (new_x) t_.invalidate();
    f = t_.objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* x, bool new_x, Number* g) override {
    ScopedTimer timer{eval_seconds_};
    if (new_x) t_.invalidate();
    t_.objective_gradient(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool new_x, Index m, Number* g) override {
    ScopedTimer timer{eval_seconds_};
    if (new_x) t_.invalidate();
    t_.constraints(x, g);
    for (Index i = 0; i < m; ++i)
      if (!std::isfinite(g[i])) return false;
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool new_x, Index, Index nele, Index* row, Index* col,
                  Number* values) override {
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
  bool eval_h(Index, const Number* x, bool new_x, Number obj_factor, Index, const Number* lambda,
              bool, Index nele, Index* row, Index* col, Number* values) override {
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
  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n,
                              Number* x_scaling, bool& use_g_scaling, Index m,
                              Number* g_scaling) override {
    std::vector<double> xs, gs;
    t_.scaling(xs, gs);
    obj_scaling = 1.0;
    use_x_scaling = use_g_scaling = true;
    std::copy(xs.begin(), xs.begin() + n, x_scaling);
    std::copy(gs.begin(), gs.begin() + m, g_scaling);
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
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
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda,
                         Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    solution_.assign(x, x + n);
    z_lower_.assign(z_L, z_L + n);
    z_upper_.assign(z_U, z_U + n);
    lambda_.assign(lambda, lambda + m);
    objective_ = obj;
  }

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
  void log_blocking(const double* x) {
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
  std::vector<double> prev_x_, prev_g_;
  int step_ = 0;

  Transcription& t_;
  std::vector<double> start_;
};

Eigen::Vector4d quat_multiply(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  Eigen::Vector4d r;
  r[0] = a[0] * b[0] - a.tail<3>().dot(b.tail<3>());
  r.tail<3>() = a[0] * b.tail<3>() + b[0] * a.tail<3>() + a.tail<3>().cross(b.tail<3>());
  return r;
}

Eigen::Vector4d quat_from_yaw_pitch(double yaw, double pitch) {
  Eigen::Vector4d qz(std::cos(yaw / 2), 0, 0, std::sin(yaw / 2));
  Eigen::Vector4d qy(std::cos(pitch / 2), 0, std::sin(pitch / 2), 0);
  return quat_multiply(qz, qy);
}

Eigen::Vector4d quat_from_rpy(double roll, double pitch, double yaw) {
  Eigen::Vector4d qx(std::cos(roll / 2), std::sin(roll / 2), 0, 0);
  return quat_multiply(quat_from_yaw_pitch(yaw, pitch), qx);
}

// Z-Y-X roll, pitch, yaw of a unit quaternion (w x y z).
Eigen::Vector3d rpy_from_quat(const Eigen::Vector4d& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double sp = std::min(std::max(2 * (w * y - z * x), -1.0), 1.0);
  return {std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)), std::asin(sp),
          std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))};
}

Eigen::Vector4d quat_conjugate(const Eigen::Vector4d& q) {
  return Eigen::Vector4d(q[0], -q[1], -q[2], -q[3]);
}

// Rotation vector of a unit quaternion (the inverse of the exponential map).
Eigen::Vector3d quat_log(Eigen::Vector4d q) {
  if (q[0] < 0) q = -q;
  double s = q.tail<3>().norm();
  if (s < 1e-12) return 2.0 * q.tail<3>();
  return 2.0 * std::atan2(s, q[0]) * q.tail<3>() / s;
}

// Cubic Hermite segment.
Eigen::Vector3d hermite(const Eigen::Vector3d& p0, const Eigen::Vector3d& m0,
                        const Eigen::Vector3d& p1, const Eigen::Vector3d& m1, double t) {
  double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * p1 +
         (t3 - t2) * m1;
}

// Makes the lifted air velocities of knots first..last consistent with their states: the outputs
// are lifted minus kinematic value, and the kinematic value does not depend on the lifted
// variables.
void make_lifted_consistent(Transcription& t, std::vector<double>& x, int nj, int first,
                            int last) {
  layout::KnotVariables xv{nj};
  layout::KnotOutputs yo{nj};
  for (int k = first; k <= last; ++k) {  // knot by knot: only these knots are evaluated
    const Eigen::VectorXd y = t.knot_outputs(x.data(), k);
    double* xk = x.data() + t.variable(k, 0);
    for (int i = 0; i < 9; ++i) xk[xv.air_velocity() + i] -= y[yo.air_velocity() + i];
  }
  t.invalidate();
}

// Pushes a guess path out of the spheres and vertical cylinders it crosses: a smooth bump
// (cos^2 in arc length) perpendicular to the path, clear of the obstacle by the drone's extent
// plus a margin, that vanishes at the checkpoint knots. A straight guess through the middle of
// an obstacle leaves Ipopt no side to prefer, and it can end in a point of local infeasibility
// (it did for opt1 on validation:d=30,gamma=0,r=4,v=10,pitch=0, which now solves in 33
// iterations).
void deform_around_obstacles(std::vector<Eigen::Vector3d>& curve, const std::vector<int>& fixed,
                             const std::vector<Obstacle>& obstacles, double extent,
                             bool over_spheres) {
  const int N = static_cast<int>(curve.size()) - 1;
  if (N < 2) return;
  for (const auto& ob : obstacles) {
    if (ob.kind == Obstacle::Kind::HalfSpace) continue;
    const bool cylinder = ob.kind == Obstacle::Kind::Cylinder;
    auto rel_of = [&](int k) {
      Eigen::Vector3d r = curve[k] - ob.center;
      if (cylinder) r.z() = 0.0;
      return r;
    };
    int kc = 0;
    for (int k = 1; k <= N; ++k)
      if (rel_of(k).norm() < rel_of(kc).norm()) kc = k;
    const double need = ob.radius + extent + 0.5;
    if (rel_of(kc).norm() >= need) continue;
    Eigen::Vector3d tangent = curve[std::min(kc + 1, N)] - curve[std::max(kc - 1, 0)];
    if (cylinder) tangent.z() = 0.0;
    if (tangent.norm() < 1e-9) continue;
    tangent.normalize();
    Eigen::Vector3d rel = rel_of(kc);
    Eigen::Vector3d n = rel - rel.dot(tangent) * tangent;
    const double perp = n.norm();
    if (perp < 1e-3) {
      // The path runs through the centre: over a sphere (a winged drone climbs by pitching, where
      // going round needs a bank in and out under the angular-rate bound: on the paper-table
      // sweep of opt1 this solved 47 of 50 such failures), round a cylinder on the left.
      const bool round = cylinder || std::abs(tangent.z()) > 0.7;  // round a climbing path too
      n = round ? Eigen::Vector3d(-tangent.y(), tangent.x(), 0.0)
                : Eigen::Vector3d(0.0, 0.0, over_spheres ? 1.0 : -1.0);
    }
    if (n.norm() < 1e-9) n = Eigen::Vector3d::UnitZ();
    n.normalize();
    const double amount = need - perp;
    if (amount <= 0) continue;
    // arc length from kc, and the room on each side before a fixed knot
    std::vector<double> arc(N + 1, 0.0);
    for (int k = kc + 1; k <= N; ++k) arc[k] = arc[k - 1] + (curve[k] - curve[k - 1]).norm();
    for (int k = kc - 1; k >= 0; --k) arc[k] = arc[k + 1] - (curve[k + 1] - curve[k]).norm();
    double before = 2.5 * need, after = 2.5 * need;
    for (int f : fixed) {
      if (f < 0 || f > N) continue;
      if (f <= kc) before = std::min(before, -arc[f]);
      if (f >= kc) after = std::min(after, arc[f]);
    }
    if (before <= 0 || after <= 0) continue;  // an obstacle at a checkpoint: nothing to bend
    for (int k = 0; k <= N; ++k) {
      const double span = arc[k] < 0 ? before : after;
      const double u = std::abs(arc[k]) / span;
      if (u >= 1.0) continue;
      const double w = std::cos(0.5 * M_PI * u);
      curve[k] += amount * w * w * n;
    }
  }
}

// Initial guess: flight at the initial speed along a smooth (Hermite) curve through the checkpoint
// positions, trimmed in pitch and thrust for straight flight, banked for each turn as in a
// coordinated turn, with every integration constraint met exactly (velocities, angular rates and
// accelerations by differences) and the joint torques that hold the wings. What is left for Ipopt
// is the dynamics of the manoeuvre itself.
std::vector<double> initial_guess(Transcription& t, const Model& model, const Scenario& sc,
                                  const Limits& limits, bool over_spheres = true) {
  const int N = sc.knots, nj = model.n_joints();
  layout::KnotVariables xv{nj};
  std::vector<double> x(t.n_variables(), 0.0);
  std::vector<int> wk = {0};
  std::vector<Eigen::Vector3d> wp = {sc.initial.position};
  const double speed = std::max(sc.initial.velocity.norm(), 3.0);
  for (const auto& c : sc.checkpoints) {
    Eigen::Vector3d p;
    if (c.position) {
      p = c.position->value;
    } else {  // no position: continue straight at the initial speed for 0.05 s a knot
      Eigen::Vector3d dir = wp.size() > 1 ? (wp.back() - wp[wp.size() - 2]).normalized()
                                          : sc.initial.velocity.normalized();
      p = wp.back() + dir * speed * 0.05 * (c.knot - wk.back());
    }
    wk.push_back(c.knot);
    wp.push_back(p);
  }
  const int m = static_cast<int>(wp.size()) - 1;
  // tangents per unit of segment parameter: initial velocity at the start, Catmull-Rom inside,
  // the final velocity target (if any) at the end
  std::vector<Eigen::Vector3d> tan(m + 1);
  for (int i = 0; i <= m; ++i) {
    double len_prev = i > 0 ? (wp[i] - wp[i - 1]).norm() : 0.0;
    double len_next = i < m ? (wp[i + 1] - wp[i]).norm() : len_prev;
    if (i == 0) {
      tan[i] = sc.initial.velocity.normalized() * len_next;
    } else if (i == m) {
      const auto& c = sc.checkpoints.back();
      Eigen::Vector3d d = (wp[i] - wp[i - 1]).normalized();
      if (c.velocity && !c.velocity_in_body && c.velocity->value.norm() > 1e-6)
        d = c.velocity->value.normalized();
      tan[i] = d * len_prev;
    } else {
      Eigen::Vector3d d = (wp[i + 1] - wp[i - 1]).normalized();
      tan[i] = d * 0.5 * (len_prev + len_next);
    }
  }
  // knots equally spaced in arc length along each segment, so the speed is constant within a
  // segment and does not jump where two segments meet (a jump is a large force residual)
  std::vector<Eigen::Vector3d> curve(N + 1);
  for (int s = 0; s < m; ++s) {
    const int n = wk[s + 1] - wk[s], fine = 40 * n;
    std::vector<double> arc(fine + 1, 0.0);
    Eigen::Vector3d prev = wp[s];
    for (int i = 1; i <= fine; ++i) {
      Eigen::Vector3d pt = hermite(wp[s], tan[s], wp[s + 1], tan[s + 1], double(i) / fine);
      arc[i] = arc[i - 1] + (pt - prev).norm();
      prev = pt;
    }
    for (int k = wk[s]; k <= wk[s + 1]; ++k) {
      const double target = arc[fine] * double(k - wk[s]) / n;
      const int i = std::min<int>(
          static_cast<int>(std::lower_bound(arc.begin(), arc.end(), target) - arc.begin()), fine);
      const double a0 = i > 0 ? arc[i - 1] : 0.0, a1 = arc[i];
      const double frac = a1 > a0 ? (target - a0) / (a1 - a0) : 0.0;
      const double u = (std::max(i - 1, 0) + (i > 0 ? frac : 0.0)) / fine;
      curve[k] = hermite(wp[s], tan[s], wp[s + 1], tan[s + 1], u);
    }
  }
  {  // the drone's extent: its collision points around the base at knot 0
    double* x0 = x.data();
    x0[xv.q()] = 1.0;
    x0[xv.v()] = speed;
    const Eigen::VectorXd y = t.knot_outputs(x.data(), 0);
    layout::KnotOutputs yo{nj};
    double extent = 0.0;
    for (int i = 0; i < 6; ++i)
      extent = std::max(extent, y.segment<3>(yo.collision_points() + 3 * i).norm());
    std::fill(x.begin(), x.begin() + t.nx(), 0.0);
    t.invalidate();
    deform_around_obstacles(curve, wk, sc.obstacles, extent, over_spheres);
  }
  for (int s = 0; s < m; ++s) {
    double len = 0.0;
    for (int k = wk[s] + 1; k <= wk[s + 1]; ++k) len += (curve[k] - curve[k - 1]).norm();
    double dt = len / (speed * (wk[s + 1] - wk[s]));
    dt = std::min(std::max(dt, limits.time_step_min), limits.time_step_max);
    for (int k = wk[s] + 1; k <= wk[s + 1]; ++k) x[t.time_step_variable(k)] = dt;
  }
  auto dt_of = [&](int k) { return x[t.time_step_variable(k)]; };
  // heading, turn rate and bank along the curve
  const double g = sc.environment.gravity;
  std::vector<double> yaw(N + 1), climb(N + 1);
  for (int k = 0; k <= N; ++k) {
    Eigen::Vector3d d = k < N ? curve[k + 1] - curve[k] : curve[k] - curve[k - 1];
    if (k == 0) d = sc.initial.velocity;
    yaw[k] = std::atan2(d.y(), d.x());
    climb[k] = std::atan2(d.z(), d.head<2>().norm());
    if (k > 0)
      while (yaw[k] - yaw[k - 1] > M_PI) yaw[k] -= 2 * M_PI;
    if (k > 0)
      while (yaw[k] - yaw[k - 1] < -M_PI) yaw[k] += 2 * M_PI;
  }
  // the last knot has no forward difference: carry the turn on rather than stop it in one step
  if (N >= 3) {
    yaw[N] = 2 * yaw[N - 1] - yaw[N - 2];
    climb[N] = climb[N - 1];
  }
  // trim pitch (angle of attack of the base) and thrust for straight flight at the initial speed
  double alpha_trim = 0.0, thrust = 0.3 * limits.thrust;
  {
    auto residual = [&](double a, double u) {
      double* x0 = x.data();
      Eigen::Vector4d q = quat_from_rpy(0.0, -a, 0.0);  // FLU: nose up is negative pitch
      for (int i = 0; i < 3; ++i) {
        x0[xv.p() + i] = 0.0;
        x0[xv.v() + i] = i == 0 ? speed : 0.0;
        x0[xv.v_dot() + i] = x0[xv.omega() + i] = x0[xv.omega_dot() + i] = 0.0;
      }
      for (int i = 0; i < 4; ++i) x0[xv.q() + i] = q[i];
      x0[xv.u()] = u;
      make_lifted_consistent(t, x, nj, 0, 0);
      const Eigen::VectorXd y = t.knot_outputs(x.data(), 0);
      return Eigen::Vector2d(y[0], y[2]);  // body x and z force balance
    };
    for (int it = 0; it < 15; ++it) {
      Eigen::Vector2d r = residual(alpha_trim, thrust);
      if (r.norm() < 1e-8) break;
      const double h = 1e-6;
      Eigen::Matrix2d J;
      J.col(0) = (residual(alpha_trim + h, thrust) - r) / h;
      J.col(1) = (residual(alpha_trim, thrust + h) - r) / h;
      Eigen::Vector2d step = J.colPivHouseholderQr().solve(-r);
      if (!step.allFinite()) break;
      alpha_trim = std::min(std::max(alpha_trim + step[0], -0.2), 0.2);
      thrust = std::min(std::max(thrust + step[1], 0.0), limits.thrust);
    }
    std::fill(x.begin(), x.begin() + t.nx(), 0.0);
  }
  // bank of a coordinated turn, rate-limited both ways so the attitude stays within the
  // angular-rate bound
  std::vector<double> bank(N + 1, 0.0);
  for (int k = 1; k <= N; ++k)
    bank[k] = std::min(std::max(-std::atan(speed * (yaw[k] - yaw[k - 1]) / dt_of(k) / g), -0.8), 0.8);
  const double roll_rate = 0.4 * limits.angular_rate;
  for (int k = 1; k <= N; ++k)
    bank[k] = std::min(std::max(bank[k], bank[k - 1] - roll_rate * dt_of(k)), bank[k - 1] + roll_rate * dt_of(k));
  for (int k = N - 1; k >= 1; --k)
    bank[k] = std::min(std::max(bank[k], bank[k + 1] - roll_rate * dt_of(k + 1)), bank[k + 1] + roll_rate * dt_of(k + 1));
  // attitude targets, smoothed by a centred moving average (mirrored at the start so the rate
  // starts at zero, extrapolated at the end): the heading of the path and the rate-limited bank
  // change rate within a knot or two, which would break the angular-acceleration bound
  std::vector<Eigen::Vector3d> rpy(N + 1);
  {
    std::vector<Eigen::Vector3d> target(N + 1);
    for (int k = 0; k <= N; ++k) target[k] = {bank[k], -(alpha_trim + climb[k]), yaw[k]};
    auto at = [&](int i) -> Eigen::Vector3d {
      if (i < 0) return target[-i];
      if (i > N) return 2 * target[N] - target[2 * N - i];
      return target[i];
    };
    const int half = 3;
    for (int k = 0; k <= N; ++k) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int i = k - half; i <= k + half; ++i) sum += at(i);
      rpy[k] = sum / (2 * half + 1);
    }
  }
  // then a smooth blend from the scenario's initial attitude into them (say from pitch 0 to the
  // trim pitch), rather than a jump at knot 1
  {
    Eigen::Vector3d offset = rpy_from_quat(sc.initial.quaternion) - rpy[0];
    offset[2] = std::remainder(offset[2], 2 * M_PI);
    const double amax = 0.3 * limits.angular_acceleration, wmax = 0.3 * limits.angular_rate;
    const double delta = offset.cwiseAbs().maxCoeff();
    const double T = std::max({0.4, std::sqrt(6 * delta / amax), 1.5 * delta / wmax});
    double time = 0.0;
    for (int k = 0; k <= N; ++k) {
      if (k > 0) time += dt_of(k);
      const double r = std::min(time / T, 1.0);
      rpy[k] += offset * (1 - r * r * (3 - 2 * r));  // smoothstep: zero rate at both ends
    }
  }
  // states
  Eigen::Vector3d p = sc.initial.position;
  std::vector<Eigen::Vector4d> quats(N + 1);
  for (int k = 0; k <= N; ++k) {
    double* xk = x.data() + t.variable(k, 0);
    Eigen::Vector3d v;
    if (k == 0) {
      v = sc.initial.velocity;
    } else {
      v = (curve[k] - curve[k - 1]) / dt_of(k);
      p += dt_of(k) * v;
    }
    quats[k] = k == 0 ? sc.initial.quaternion : quat_from_rpy(rpy[k][0], rpy[k][1], rpy[k][2]);
    if (k > 0 && quats[k].dot(quats[k - 1]) < 0) quats[k] = -quats[k];
    for (int i = 0; i < 3; ++i) {
      xk[xv.p() + i] = k == 0 ? sc.initial.position[i] : p[i];
      xk[xv.v() + i] = v[i];
    }
    for (int i = 0; i < 4; ++i) xk[xv.q() + i] = quats[k][i];
    xk[xv.u()] = thrust;
    for (int j = 0; j < nj; ++j)
      xk[xv.s() + j] = sc.initial.joint_positions.size() ? sc.initial.joint_positions[j] : 0.0;
  }
  for (int k = 0; k <= N; ++k) {
    double* xk = x.data() + t.variable(k, 0);
    Eigen::Vector3d w = k == 0 ? sc.initial.angular_velocity
                               : Eigen::Vector3d(quat_log(quat_multiply(quats[k], quat_conjugate(quats[k - 1]))) / dt_of(k));
    for (int i = 0; i < 3; ++i) xk[xv.omega() + i] = w[i];
  }
  for (int k = 1; k <= N; ++k) {
    double* xk = x.data() + t.variable(k, 0);
    const double* xp = x.data() + t.variable(k - 1, 0);
    for (int i = 0; i < 3; ++i) {
      xk[xv.v_dot() + i] = (xk[xv.v() + i] - xp[xv.v() + i]) / dt_of(k);
      xk[xv.omega_dot() + i] = (xk[xv.omega() + i] - xp[xv.omega() + i]) / dt_of(k);
    }
  }
  make_lifted_consistent(t, x, nj, 0, N);
  // joint torques that hold the wings (the joint rows of the dynamics with tau = 0)
  for (int k = 0; k <= N; ++k) {
    const Eigen::VectorXd& y = t.outputs(x.data(), k);
    double* xk = x.data() + t.variable(k, 0);
    for (int j = 0; j < nj; ++j)
      xk[xv.tau() + j] = std::min(std::max(y[6 + j], -limits.joint_torque[j]), limits.joint_torque[j]);
  }
  for (int k = 1; k <= N; ++k) {
    double* xk = x.data() + t.variable(k, 0);
    const double* xp = x.data() + t.variable(k - 1, 0);
    for (int j = 0; j < nj; ++j) {
      double rate = (xk[xv.tau() + j] - xp[xv.tau() + j]) / dt_of(k);
      xk[xv.tau_dot() + j] = std::min(std::max(rate, -limits.joint_torque_rate[j]), limits.joint_torque_rate[j]);
    }
  }
  t.invalidate();
  return x;
}

void fill_result(Transcription& t, const Model& model, const Scenario& sc,
                 const std::vector<double>& x, Trajectory& r) {
  const int N = sc.knots, nj = model.n_joints(), nx = t.nx();
  layout::KnotVariables xv{nj};
  layout::KnotOutputs yo{nj};
  auto block = [&](int offset, int rows) {
    Eigen::MatrixXd m(rows, N + 1);
    for (int k = 0; k <= N; ++k)
      for (int i = 0; i < rows; ++i) m(i, k) = x[t.variable(k, offset + i)];
    return m;
  };
  r.variables = block(0, nx);
  r.joint_positions = block(xv.s(), nj);
  r.joint_velocities = block(xv.s_dot(), nj);
  r.joint_accelerations = block(xv.s_ddot(), nj);
  r.joint_torques = block(xv.tau(), nj);
  r.joint_torque_rates = block(xv.tau_dot(), nj);
  r.position = block(xv.p(), 3);
  r.velocity = block(xv.v(), 3);
  r.acceleration = block(xv.v_dot(), 3);
  r.quaternion = block(xv.q(), 4);
  r.angular_velocity = block(xv.omega(), 3);
  r.angular_acceleration = block(xv.omega_dot(), 3);
  r.thrust = block(xv.u(), 1).row(0).transpose();
  r.thrust_rate = block(xv.u_dot(), 1).row(0).transpose();
  r.air_velocity = block(xv.air_velocity(), 9);
  r.time_steps = Eigen::VectorXd::Zero(N + 1);
  r.time = Eigen::VectorXd::Zero(N + 1);
  for (int k = 1; k <= N; ++k) {
    r.time_steps[k] = x[t.time_step_variable(k)];
    r.time[k] = r.time[k - 1] + r.time_steps[k];
  }
  r.mission_time = r.time[N];
  // aerodynamic angles and the power split
  const Model& m = t.model();  // the scenario's environment, as the transcription wrote it
  Data data(m);
  r.aero_angles.resize(6, N + 1);
  r.aero_coefficients.resize(18, N + 1);
  r.power.resize(1 + nj, N + 1);
  t.invalidate();
  for (int k = 0; k <= N; ++k) {
    const Eigen::VectorXd& y = t.outputs(x.data(), k);
    r.aero_angles.col(k) = y.segment(yo.aero_angles(), 6);
    r.aero_coefficients.col(k) = y.segment(yo.aero_coefficients(), 18);
    Eigen::VectorXd qvel = Eigen::VectorXd::Zero(6 + nj);
    qvel.tail(nj) = r.joint_velocities.col(k);
    r.power.col(k) = power(m, data, qvel, r.joint_torques.col(k), r.thrust[k]);
  }
  r.joint_energy = Eigen::VectorXd::Zero(nj);
  r.propeller_energy = 0.0;
  for (int k = 1; k <= N; ++k) {
    r.propeller_energy += r.power(0, k) * r.time_steps[k];
    if (nj) r.joint_energy += r.power.col(k).tail(nj) * r.time_steps[k];
  }
  r.energy = r.propeller_energy + r.joint_energy.sum();
  // largest violation of constraints and bounds
  std::vector<double> g(t.n_constraints());
  t.constraints(x.data(), g.data());
  double viol = 0.0;
  for (int i = 0; i < t.n_constraints(); ++i)
    viol = std::max({viol, t.g_lower()[i] - g[i], g[i] - t.g_upper()[i]});
  for (int i = 0; i < t.n_variables(); ++i)
    viol = std::max({viol, t.x_lower()[i] - x[i], x[i] - t.x_upper()[i]});
  r.max_violation = viol;
}

// The largest constraint violations at x, for diagnosis (print_level >= 5).
void report_violations(Transcription& t, const std::vector<double>& x, const char* label) {
  std::vector<double> g(t.n_constraints());
  t.invalidate();
  t.constraints(x.data(), g.data());
  std::vector<std::pair<double, int>> worst;
  for (int i = 0; i < t.n_constraints(); ++i)
    worst.push_back({std::max(t.g_lower()[i] - g[i], g[i] - t.g_upper()[i]), i});
  std::sort(worst.rbegin(), worst.rend());
  int shown = 0, obstacles = 0;
  for (const auto& [v, i] : worst) {
    if (v <= 1e-6) break;
    const std::string what = t.describe_constraint(i);
    const bool is_obstacle = what.find("obstacle") != std::string::npos;
    if (is_obstacle) ++obstacles;
    if (shown < 8 || (is_obstacle && obstacles <= 4)) {
      std::fprintf(stderr, "%s violation %.3e: %s\n", label, v, what.c_str());
      ++shown;
    }
  }
  std::fprintf(stderr, "%s: %d obstacle constraints violated\n", label, obstacles);
  t.invalidate();
}

// Sets an Ipopt option given as text by its registered type, so that "3" is a number for a real
// option (perturb_inc_fact) and an integer for an integer one (max_soc). Returns what is wrong,
// empty when the option was set.
std::string set_ipopt_option(Ipopt::IpoptApplication& app, const std::string& name,
                             const std::string& value) {
  const Ipopt::SmartPtr<const Ipopt::RegisteredOption> option =
      app.RegOptions()->GetOption(name);
  if (!Ipopt::IsValid(option))
    return "unknown Ipopt option '" + name + "' (see Ipopt's options reference)";
  auto& o = *app.Options();
  char* end = nullptr;
  bool set = false;
  switch (option->Type()) {
    case Ipopt::OT_Integer: {
      const long v = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0')
        return "Ipopt option '" + name + "' takes an integer, not '" + value + "'";
      set = o.SetIntegerValue(name, static_cast<Ipopt::Index>(v));
      break;
    }
    case Ipopt::OT_Number: {
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0')
        return "Ipopt option '" + name + "' takes a number, not '" + value + "'";
      set = o.SetNumericValue(name, v);
      break;
    }
    default:
      set = o.SetStringValue(name, value);
  }
  if (!set)
    return "Ipopt refused " + name + " = '" + value +
           "' (out of its range or not one of its values)";
  return {};
}

// Why the initial state cannot be held at knot 0, or "" when it can. The initial conditions fix
// the state and the joint accelerations (zero) at knot 0, and knot 0's dynamics must still hold:
// they are affine in what is left free there (base accelerations, joint torques, thrust). So the
// base rows give the base accelerations and the joint rows the torques, each affine in the
// thrust, and the torques must fit their limits for some thrust in [0, u_max]. When no thrust
// does, no solver can meet the dynamics at knot 0: a servo cannot hold its wing (or surface)
// against the air at the start.
std::string initial_state_infeasibility(Transcription& t, const Model& model, const Scenario& sc,
                                        const Limits& limits) {
  const int nj = model.n_joints(), nd = 6 + nj;
  const layout::KnotVariables xv{nj};
  const layout::KnotOutputs yo{nj};
  std::vector<double> x(t.n_variables(), 0.0);
  double* x0 = x.data() + t.variable(0, 0);
  for (int i = 0; i < 3; ++i) {
    x0[xv.p() + i] = sc.initial.position[i];
    x0[xv.v() + i] = sc.initial.velocity[i];
    x0[xv.omega() + i] = sc.initial.angular_velocity[i];
  }
  for (int i = 0; i < 4; ++i) x0[xv.q() + i] = sc.initial.quaternion[i];
  for (int j = 0; j < nj; ++j)
    x0[xv.s() + j] = sc.initial.joint_positions.size() ? sc.initial.joint_positions[j] : 0.0;
  make_lifted_consistent(t, x, nj, 0, 0);
  auto dynamics = [&]() -> Eigen::VectorXd {  // knot 0 alone: the check stays cheap
    return t.knot_outputs(x.data(), 0).segment(yo.dynamics(), nd);
  };
  // the free quantities: base accelerations (6), joint torques (nj), then the thrust
  std::vector<int> free;
  for (int i = 0; i < 3; ++i) free.push_back(xv.v_dot() + i);
  for (int i = 0; i < 3; ++i) free.push_back(xv.omega_dot() + i);
  for (int j = 0; j < nj; ++j) free.push_back(xv.tau() + j);
  free.push_back(xv.u());
  const Eigen::VectorXd r0 = dynamics();
  Eigen::MatrixXd A(nd, nd + 1);
  bool affine = r0.allFinite();
  for (int c = 0; c <= nd && affine; ++c) {  // unit steps give the columns exactly (affine)
    x0[free[c]] = 1.0;
    A.col(c) = dynamics() - r0;
    x0[free[c]] = 2.0;
    affine = (dynamics() - r0 - 2.0 * A.col(c)).norm() <= 1e-8 * (1.0 + A.col(c).norm());
    x0[free[c]] = 0.0;
  }
  if (!affine) return "";  // not the structure this check relies on: make no claim
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(A.leftCols(nd));
  if (!lu.isInvertible()) return "";
  // z(u) = c + d u solves A [z; u] = -r0
  const Eigen::VectorXd c = lu.solve(-r0), d = lu.solve(-A.col(nd));
  double lo = 0.0, hi = limits.thrust;
  for (int j = 0; j < nj; ++j) {
    const double cj = c[6 + j], dj = d[6 + j], lim = limits.joint_torque[j];
    if (std::abs(dj) < 1e-12) {
      if (std::abs(cj) > lim) hi = -1.0;  // no thrust helps
      continue;
    }
    const double a = (-lim - cj) / dj, b = (lim - cj) / dj;
    lo = std::max(lo, std::min(a, b));
    hi = std::min(hi, std::max(a, b));
  }
  if (lo <= hi) return "";
  // say which joint falls short, at the thrust where the worst shortfall is smallest
  int worst = 0;
  double best_excess = std::numeric_limits<double>::infinity(), best_need = 0.0;
  for (int i = 0; i <= 200; ++i) {
    const double u = limits.thrust * i / 200.0;
    int jw = 0;
    double excess = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < nj; ++j) {
      const double e = std::abs(c[6 + j] + d[6 + j] * u) / limits.joint_torque[j];
      if (e > excess) excess = e, jw = j;
    }
    if (excess < best_excess) {
      best_excess = excess;
      worst = jw;
      best_need = std::abs(c[6 + jw] + d[6 + jw] * u);
    }
  }
  std::string joint;
  if (model.kind == ModelKind::fixed_wing) {
    joint = "control-surface joint " + std::to_string(worst + 1) + " of " + std::to_string(nj);
  } else {
    const int per_wing = model.joints_per_wing;
    joint = std::string(worst < per_wing ? "right" : "left") + " wing's joint " +
            std::to_string(worst % per_wing + 1) + " of " + std::to_string(per_wing);
  }
  char text[400];
  std::snprintf(text, sizeof text,
                "the initial state cannot be held: with the joint accelerations zero at the start "
                "(the initial conditions), the %s needs %.3g N m against the air at best, beyond "
                "its servo's %.3g N m; no trajectory can start from it",
                joint.c_str(), best_need, limits.joint_torque[worst]);
  return text;
}

}  // namespace

void check_ipopt_options(const std::map<std::string, std::string>& options) {
  // without a console journal: Ipopt would print its own message for every refused value
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  for (const auto& [name, value] : options)
    if (const std::string error = set_ipopt_option(*app, name, value); !error.empty())
      throw std::invalid_argument("SolveOptions.ipopt: " + error);
}

void validate(const Model& model, const Scenario& sc, const Limits& limits) {
  const int nj = model.n_joints();
  if (sc.knots < 2 || sc.knots > 100000)
    throw std::invalid_argument(field_error("knots", "must be between 2 and 100000, got " +
                                                         std::to_string(sc.knots)));
  if (sc.checkpoints.empty())
    throw std::invalid_argument(field_error("checkpoints", "a scenario needs at least one checkpoint"));
  int last = 0;
  for (size_t i = 0; i < sc.checkpoints.size(); ++i) {
    const auto& c = sc.checkpoints[i];
    std::string f = "checkpoints[" + std::to_string(i) + "]";
    if (c.knot <= last || c.knot > sc.knots)
      throw std::invalid_argument(field_error(
          f + ".knot", "must increase strictly within 1.." + std::to_string(sc.knots) + ", got " +
                           std::to_string(c.knot)));
    last = c.knot;
    for (const auto* t : {&c.position, &c.velocity, &c.orientation, &c.angular_velocity})
      if (*t) {
        check_finite((*t)->value, f);
        check_finite((*t)->tolerance, f);
        if ((*t)->hard && ((*t)->tolerance.array() < 0).any())
          throw std::invalid_argument(field_error(f, "tolerances must be >= 0"));
        if (!(*t)->hard && !((*t)->weight > 0) )
          throw std::invalid_argument(field_error(f, "a soft target needs a weight > 0"));
      }
  }
  if (last != sc.knots)
    throw std::invalid_argument(
        field_error("checkpoints", "the last checkpoint must be at knot N = " +
                                       std::to_string(sc.knots) + ", got " + std::to_string(last)));
  check_finite(sc.initial.position, "initial.position");
  check_finite(sc.initial.velocity, "initial.velocity");
  check_finite(sc.initial.angular_velocity, "initial.angular_velocity");
  check_finite(sc.initial.quaternion, "initial.quaternion");
  if (std::abs(sc.initial.quaternion.norm() - 1.0) > 1e-6)
    throw std::invalid_argument(field_error("initial.quaternion", "must have unit norm"));
  if (sc.initial.joint_positions.size() != 0 && sc.initial.joint_positions.size() != nj)
    throw std::invalid_argument(field_error("initial.joint_positions",
                                            "must have " + std::to_string(nj) + " entries"));
  const Environment& e = sc.environment;
  if (!(e.air_density > 0) || !(e.air_viscosity > 0) || !(e.gravity >= 0) || !e.wind.allFinite())
    throw std::invalid_argument(field_error(
        "environment", "air density and viscosity must be > 0, gravity >= 0, wind finite"));
  for (size_t i = 0; i < sc.obstacles.size(); ++i) {
    const auto& o = sc.obstacles[i];
    std::string f = "obstacles[" + std::to_string(i) + "]";
    check_finite(o.center, f + ".center");
    check_finite(o.normal, f + ".normal");
    if (!std::isfinite(o.radius) || o.radius < 0)
      throw std::invalid_argument(field_error(f + ".radius", "must be finite and >= 0"));
    const Eigen::Vector3d& p = sc.initial.position;
    bool inside = false;
    switch (o.kind) {
      case Obstacle::Kind::Sphere: inside = (p - o.center).norm() < o.radius; break;
      case Obstacle::Kind::Cylinder: inside = (p - o.center).head<2>().norm() < o.radius; break;
      case Obstacle::Kind::HalfSpace:
        if (o.normal.norm() < 1e-12)
          throw std::invalid_argument(field_error(f + ".normal", "must be non-zero"));
        inside = o.normal.normalized().dot(p) < o.offset;
        break;
    }
    if (inside)
      throw std::invalid_argument(field_error(f, "contains the initial position"));
  }
  auto check_vec = [&](const Eigen::VectorXd& v, const char* name) {
    if (v.size() != nj)
      throw std::invalid_argument(std::string("limits.") + name + " must have " +
                                  std::to_string(nj) + " entries");
    check_finite(v, std::string("limits.") + name);
  };
  check_vec(limits.joint_position_lower, "joint_position_lower");
  check_vec(limits.joint_position_upper, "joint_position_upper");
  check_vec(limits.joint_velocity, "joint_velocity");
  check_vec(limits.joint_acceleration, "joint_acceleration");
  check_vec(limits.joint_torque, "joint_torque");
  check_vec(limits.joint_torque_rate, "joint_torque_rate");
  if (!(limits.thrust > 0) || !(limits.thrust_rate > 0))
    throw std::invalid_argument("limits.thrust and limits.thrust_rate must be > 0");
  if (!(limits.time_step_min > 0) || !(limits.time_step_max > limits.time_step_min))
    throw std::invalid_argument("limits: need 0 < time_step_min < time_step_max");
}

namespace {
// The diagnostics and LDL^T tuning fields of SolveOptions (problem.hpp).
void check_diagnostics(const SolveOptions& o) {
  const std::string& d = o.derivative_test;
  if (d != "none" && d != "first-order" && d != "second-order" && d != "only-second-order")
    throw std::invalid_argument("SolveOptions.derivative_test = \"" + d + "\": allowed are none, "
                                "first-order, second-order, only-second-order");
  if (o.ldl_factorization != "supernodal" && o.ldl_factorization != "simplicial")
    throw std::invalid_argument("SolveOptions.ldl_factorization = \"" + o.ldl_factorization +
                                "\": allowed are supernodal, simplicial");
  const std::vector<double>& r = o.ldl_relaxation;
  if (r.empty()) return;
  bool ok = r.size() == 6;
  for (size_t i = 0; ok && i < r.size(); ++i) {
    const bool count = i == 0 || i == 1 || i == 3;  // column counts; the others are fractions
    ok = std::isfinite(r[i]) && r[i] >= 0 &&
         (count ? r[i] == std::floor(r[i]) && r[i] <= 1e6 : r[i] <= 1.0);
  }
  if (!ok)
    throw std::invalid_argument(
        "SolveOptions.ldl_relaxation: expected empty or six numbers (always-merge columns, small "
        "columns, small zero fraction, medium columns, medium zero fraction, large zero "
        "fraction): column counts whole numbers >= 0, fractions in [0, 1]");
}
}  // namespace

std::string initial_state_infeasibility(const Model& model, const Scenario& scenario,
                                        const Limits& limits) {
  validate(model, scenario, limits);
  Transcription t(model, scenario, limits, SolveOptions{});
  return initial_state_infeasibility(t, model, scenario, limits);
}

Trajectory solve(const Model& model, const Scenario& scenario, const Limits& limits,
                 const SolveOptions& options, const Trajectory* warm_start) {
  validate(model, scenario, limits);
  if (options.linear_solver == "ldl" && !ldl_solver_available())
    throw std::invalid_argument(
        "SolveOptions.linear_solver = \"ldl\": this build has no LDL^T solver (Ipopt's plug-in "
        "headers were missing when it was built); use \"auto\" or \"mumps\"");
  if (!(std::isfinite(options.joint_acceleration_weight) && options.joint_acceleration_weight >= 0))
    throw std::invalid_argument("SolveOptions.joint_acceleration_weight must be a finite number "
                                ">= 0, got " + std::to_string(options.joint_acceleration_weight));
  check_diagnostics(options);
  // "auto" is ours when built, else MUMPS; any other name is one of Ipopt's linear solvers
  const bool ldl = options.linear_solver == "ldl" ||
                   (options.linear_solver == "auto" && ldl_solver_available());
  const std::string ipopt_linear_solver =
      options.linear_solver == "auto" ? "mumps" : options.linear_solver;
  const auto t0 = std::chrono::steady_clock::now();
  Transcription t(model, scenario, limits, options);
  // A start that no solver can hold: say why rather than let Ipopt search (2-10 s, then
  // "infeasible" without a reason).
  if (std::string why = initial_state_infeasibility(t, model, scenario, limits); !why.empty()) {
    Trajectory result;
    result.status = static_cast<int>(Ipopt::Infeasible_Problem_Detected);
    result.status_text = "Initial_State_Infeasible";
    result.diagnosis = why;
    fill_result(t, model, scenario, initial_guess(t, model, scenario, limits), result);
    result.solve_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }
  std::vector<double> start;
  bool start_from_guess = true;
  if (warm_start && warm_start->variables.rows() == t.nx() &&
      warm_start->variables.cols() == scenario.knots + 1) {
    start_from_guess = false;
    start.assign(t.n_variables(), 0.0);
    for (int k = 0; k <= scenario.knots; ++k)
      for (int i = 0; i < t.nx(); ++i) start[t.variable(k, i)] = warm_start->variables(i, k);
    for (int k = 1; k <= scenario.knots; ++k)
      start[t.time_step_variable(k)] = warm_start->time_steps[k];
  } else {
    start = initial_guess(t, model, scenario, limits);
  }

  if (options.print_level >= 5) report_violations(t, start, "start");
  Trajectory result;
  // a derivative test checks the start once: no second attempt
  const int attempts = options.retry && options.derivative_test == "none" ? 2 : 1;
  std::vector<double> best;
  LdlStatistics linear_statistics;  // summed over the attempts
  for (int attempt = 0; attempt < attempts; ++attempt) {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    auto& o = *app->Options();
    o.SetNumericValue("tol", options.tolerance);
    o.SetNumericValue("acceptable_tol", options.acceptable_tolerance);
    o.SetIntegerValue("max_iter", options.max_iterations);
    o.SetNumericValue("max_cpu_time", options.max_cpu_time);
    if (!ldl) o.SetStringValue("linear_solver", ipopt_linear_solver);
    o.SetIntegerValue("print_level", options.print_level);
    o.SetStringValue("sb", "yes");  // no banner
    o.SetStringValue("mu_strategy", attempt == 0 ? "adaptive" : "monotone");
    // our physical scaling (Transcription::scaling) rather than Ipopt's gradient-based one: on
    // the 56 solves of `bench/bench_replay.py mixed` it cut the 90th percentile of iterations
    // from 367 to 170
    o.SetStringValue("nlp_scaling_method", "user-scaling");
    o.SetNumericValue("bound_push", 1e-6);
    o.SetNumericValue("bound_frac", 1e-6);
    // Lower the Hessian perturbation by 0.6 rather than 1/3 from one iteration to the next: the
    // first perturbation tried then gives the right inertia more often. On 180 missions of a
    // paper-preset run (bench/bench_replay.py RUN_DIR) 261 s against 278 s and two more solved;
    // 0.95 solved 28 of 100 against 81 (docs/optimiser.md).
    o.SetNumericValue("perturb_dec_fact", 0.6);
    for (const auto& [name, value] : options.ipopt)
      if (const std::string error = set_ipopt_option(*app, name, value); !error.empty())
        throw std::invalid_argument("SolveOptions.ipopt: " + error);
    if (options.derivative_test != "none") {  // Ipopt's checker at the start, then stop
      o.SetStringValue("derivative_test", options.derivative_test);
      o.SetNumericValue("derivative_test_tol", 1e-5);
      o.SetNumericValue("derivative_test_perturbation", 1e-7);
      o.SetIntegerValue("max_iter", 0);
      o.SetIntegerValue("print_level", std::max(options.print_level, 4));  // its findings
    }
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      result.status_text = "Ipopt initialisation failed (bad option?)";
      break;
    }
    if (attempt > 0) {  // retry from our guess: after a warm start the usual one, else the one
                        // bent under the spheres the path runs through
      start = initial_guess(t, model, scenario, limits, /*over_spheres=*/!start_from_guess);
      start_from_guess = true;
    }
    Ipopt::SmartPtr<Nlp> nlp = new Nlp(t, start);
    nlp->max_restoration_ = options.max_restoration_iterations;
    nlp->log_blocking_bounds_ = options.log_blocking_bounds;
    nlp->max_cpu_seconds_ = options.max_cpu_time;
    const bool warm = attempt == 0 && warm_start &&
                      warm_start->constraint_multipliers.size() == t.n_constraints() &&
                      warm_start->bound_multipliers_lower.size() == t.n_variables() &&
                      !start_from_guess;
    if (warm) {  // a primal-dual warm start near a solution: keep close to it
      nlp->z_lower_.assign(warm_start->bound_multipliers_lower.data(),
                           warm_start->bound_multipliers_lower.data() + t.n_variables());
      nlp->z_upper_.assign(warm_start->bound_multipliers_upper.data(),
                           warm_start->bound_multipliers_upper.data() + t.n_variables());
      nlp->lambda_.assign(warm_start->constraint_multipliers.data(),
                          warm_start->constraint_multipliers.data() + t.n_constraints());
      o.SetStringValue("warm_start_init_point", "yes");
      o.SetNumericValue("mu_init", 1e-4);
      o.SetNumericValue("warm_start_bound_push", 1e-6);
      o.SetNumericValue("warm_start_mult_bound_push", 1e-6);
      o.SetNumericValue("warm_start_slack_bound_push", 1e-6);
    }
    Ipopt::ApplicationReturnStatus status =
        ldl ? optimize_with_ldl(*app, nlp, t.n_equalities(), t.n_constraints() - t.n_equalities(),
                                options, &linear_statistics)
            : app->OptimizeTNLP(nlp);
    result.linear_solver_time = linear_statistics.seconds;
    result.factorizations = linear_statistics.factorizations;
    result.attempts = attempt + 1;
    result.function_time += nlp->eval_seconds_;
    result.status = static_cast<int>(status);
    if (Ipopt::IsValid(app->Statistics())) result.iterations += app->Statistics()->IterationCount();
    result.success = status == Ipopt::Solve_Succeeded ||
                     (options.acceptable_is_success && status == Ipopt::Solved_To_Acceptable_Level);
    if (!nlp->solution_.empty()) {
      best = nlp->solution_;
      result.objective = nlp->objective_;
      result.bound_multipliers_lower = Eigen::Map<Eigen::VectorXd>(nlp->z_lower_.data(), nlp->z_lower_.size());
      result.bound_multipliers_upper = Eigen::Map<Eigen::VectorXd>(nlp->z_upper_.data(), nlp->z_upper_.size());
      result.constraint_multipliers = Eigen::Map<Eigen::VectorXd>(nlp->lambda_.data(), nlp->lambda_.size());
    }
    switch (status) {
      case Ipopt::Solve_Succeeded: result.status_text = "Solve_Succeeded"; break;
      case Ipopt::Solved_To_Acceptable_Level: result.status_text = "Solved_To_Acceptable_Level"; break;
      case Ipopt::Infeasible_Problem_Detected: result.status_text = "Infeasible_Problem_Detected"; break;
      case Ipopt::Maximum_Iterations_Exceeded: result.status_text = "Maximum_Iterations_Exceeded"; break;
      case Ipopt::Maximum_CpuTime_Exceeded: result.status_text = "Maximum_CpuTime_Exceeded"; break;
      case Ipopt::Restoration_Failed: result.status_text = "Restoration_Failed"; break;
      case Ipopt::Error_In_Step_Computation: result.status_text = "Error_In_Step_Computation"; break;
      case Ipopt::Invalid_Number_Detected: result.status_text = "Invalid_Number_Detected"; break;
      default: result.status_text = "Ipopt status " + std::to_string(static_cast<int>(status));
    }
    if (!result.success && !nlp->solution_.empty()) {
      // A frequent cause of infeasible missions: the time steps at their upper bound, i.e. the
      // knots cannot span the mission at a speed the drone can fly down to. Say so.
      int at_bound = 0;
      for (int k = 1; k <= scenario.knots; ++k)
        at_bound += nlp->solution_[t.time_step_variable(k)] >= 0.99 * limits.time_step_max;
      if (at_bound * 3 >= scenario.knots) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "time steps at their upper bound (%.3g s) at %d of %d knots: the mission "
                      "may need more knots or a larger time_step_max",
                      limits.time_step_max, at_bound, scenario.knots);
        result.diagnosis = text;
      }
    }
    if (result.success) result.diagnosis.clear();
    if (nlp->cpu_exceeded_) result.status_text = "Maximum_CpuTime_Exceeded";
    if (nlp->restoration_stalled_)
      result.status_text = "Restoration_Stalled (more than " +
                           std::to_string(options.max_restoration_iterations) +
                           " iterations in a row restoring feasibility)";
    if (result.success) break;
  }
  if (best.empty()) best = start;
  if (options.print_level >= 5) report_violations(t, best, "final");
  fill_result(t, model, scenario, best, result);
  result.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace morphdrone
