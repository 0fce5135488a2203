// The drone's multibody model: a Model (joint count and runtime parameter vector, see
// python/morphdrone/model/parameters.py) and a Data (work buffers), with the algorithms as free
// functions over them, as in Pinocchio. Conventions follow Pinocchio's free flyer:
// qpos = [p, quaternion (w x y z), s], qvel = [v, omega (base coordinates), s_dot].
#pragma once

#include <Eigen/Dense>
#include <array>
#include <memory>

namespace morphdrone {

// Which generated variant a model uses: a morphing drone (joints_per_wing 0..3 per wing) or the
// fixed wing (one airframe with aileron, elevator and rudder joints, in that order).
enum class ModelKind { morphing, fixed_wing };
constexpr int kFixedWingJoints = 3;

// Fixed-size members of the public structs are unaligned (Eigen::DontAlign): their layout, and so
// the ABI, is then the same whatever instruction set (-march) the core and its users compile with.
using Vector4 = Eigen::Matrix<double, 4, 1, Eigen::DontAlign>;
using Vector6 = Eigen::Matrix<double, 6, 1, Eigen::DontAlign>;
template <int Rows, int Cols>
using Matrix = Eigen::Matrix<double, Rows, Cols, Eigen::DontAlign>;

struct Model {
  int joints_per_wing = 0;  // morphing only; 0 for the fixed wing
  Eigen::VectorXd parameters;
  ModelKind kind = ModelKind::morphing;

  Model() = default;
  // A morphing drone. Throws std::invalid_argument when the parameter vector does not fit.
  Model(int joints_per_wing, Eigen::VectorXd parameters);
  // Any kind (joints_per_wing is ignored for the fixed wing).
  Model(ModelKind kind, Eigen::VectorXd parameters, int joints_per_wing = 0);
  static Model fixed_wing(Eigen::VectorXd parameters) {
    return Model(ModelKind::fixed_wing, std::move(parameters));
  }
  int n_joints() const {
    return kind == ModelKind::fixed_wing ? kFixedWingJoints : 2 * joints_per_wing;
  }
  int nq() const { return 7 + n_joints(); }
  int nv() const { return 6 + n_joints(); }
  static int parameter_count(int joints_per_wing);
  static int parameter_count(ModelKind kind, int joints_per_wing = 0);
};

// Work buffers of the model's algorithms, one per thread. What they hold (evaluators of the
// generated functions) is private to the core.
class Data {
 public:
  explicit Data(const Model& model);
  ~Data();
  Data(const Data& other);
  Data& operator=(const Data& other);
  Data(Data&&) noexcept;
  Data& operator=(Data&&) noexcept;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

struct Kinematics {
  // World positions and rotations of the frames: fuselage, right wing and left wing aerodynamic
  // frames, then the propeller frame.
  std::array<Eigen::Vector3d, 4> frame_positions;
  std::array<Eigen::Matrix3d, 4> frame_rotations;
  // World positions of the collision points: nose, tail, right tip LE/TE, left tip LE/TE.
  Matrix<3, 6> collision_points;
};

struct AeroState {
  Eigen::VectorXd generalized_force;   // sum_i J_i^T w_i, size nv
  Matrix<2, 3> angles;  // (alpha, beta) [rad] of fuselage, right, left wing
};

Eigen::VectorXd rnea(const Model& model, Data& data, const Eigen::VectorXd& qpos,
                     const Eigen::VectorXd& qvel, const Eigen::VectorXd& qacc);
Eigen::MatrixXd mass_matrix(const Model& model, Data& data, const Eigen::VectorXd& qpos);
// Coriolis, centrifugal, gravity and viscous joint friction.
Eigen::VectorXd bias(const Model& model, Data& data, const Eigen::VectorXd& qpos,
                     const Eigen::VectorXd& qvel);
Kinematics kinematics(const Model& model, Data& data, const Eigen::VectorXd& qpos);
// Rows 6k..6k+5: world linear velocity of frame k's origin and world angular velocity, per qvel.
Eigen::MatrixXd frame_jacobians(const Model& model, Data& data, const Eigen::VectorXd& qpos);
AeroState aero(const Model& model, Data& data, const Eigen::VectorXd& qpos,
               const Eigen::VectorXd& qvel);
// Propeller wrench on the base (force, moment about the base origin) in base coordinates.
Vector6 propulsion_wrench(const Model& model, Data& data, double thrust);
// Electrical power [W]: propeller, then each joint's servomotor.
Eigen::VectorXd power(const Model& model, Data& data, const Eigen::VectorXd& qvel,
                      const Eigen::VectorXd& tau, double thrust);

}  // namespace morphdrone
