// The initial guess of a solve (initial_guess.hpp).
#include "solver/initial_guess.hpp"

#include <algorithm>
#include <cmath>

namespace morphdrone {
namespace detail {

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


namespace {

// Quaternions are w x y z, base to world.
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

}  // namespace

std::vector<double> initial_guess(Transcription& t, const Model& model, const Scenario& sc,
                                  const Limits& limits, bool over_spheres) {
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
    quats[k] = k == 0 ? Eigen::Vector4d(sc.initial.quaternion)
                      : quat_from_rpy(rpy[k][0], rpy[k][1], rpy[k][2]);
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

}  // namespace detail
}  // namespace morphdrone
