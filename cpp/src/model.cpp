#include "morphdrone/model.hpp"

#include "generated.hpp"

#include <stdexcept>
#include <string>

namespace morphdrone {
namespace {

void check_size(const Eigen::VectorXd& v, int n, const char* what) {
  if (v.size() != n)
    throw std::invalid_argument(std::string(what) + " must have " + std::to_string(n) +
                                " entries, got " + std::to_string(v.size()));
  if (!v.allFinite()) throw std::invalid_argument(std::string(what) + " has NaN or infinite entries");
}

}  // namespace

int Model::parameter_count(int joints_per_wing) {
  return parameter_count(ModelKind::morphing, joints_per_wing);
}

int Model::parameter_count(ModelKind kind, int joints_per_wing) {
  const VariantFunctions& v =
      kind == ModelKind::fixed_wing ? fixed_wing_functions() : variant_functions(joints_per_wing);
  Evaluator e(*v.bias);
  return e.sparsity_in(2).nnz();
}

Model::Model(int joints_per_wing_, Eigen::VectorXd parameters_)
    : Model(ModelKind::morphing, std::move(parameters_), joints_per_wing_) {}

Model::Model(ModelKind kind_, Eigen::VectorXd parameters_, int joints_per_wing_)
    : joints_per_wing(kind_ == ModelKind::fixed_wing ? 0 : joints_per_wing_),
      parameters(std::move(parameters_)),
      kind(kind_) {
  check_size(parameters, parameter_count(kind, joints_per_wing), "model parameters");
}

const VariantFunctions& variant_functions(const Model& model) {
  return model.kind == ModelKind::fixed_wing ? fixed_wing_functions()
                                             : variant_functions(model.joints_per_wing);
}

struct Data::Impl {
  explicit Impl(const VariantFunctions& v)
      : rnea(*v.rnea),
        mass_matrix(*v.mass_matrix),
        bias(*v.bias),
        kinematics(*v.kinematics),
        frame_jacobians(*v.frame_jacobians),
        aero(*v.aero),
        propulsion(*v.propulsion),
        power(*v.power) {}
  Evaluator rnea, mass_matrix, bias, kinematics, frame_jacobians, aero, propulsion, power;
};

Data::Data(const Model& m) : impl_(std::make_unique<Impl>(variant_functions(m))) {}
Data::~Data() = default;
Data::Data(const Data& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
Data& Data::operator=(const Data& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
Data::Data(Data&&) noexcept = default;
Data& Data::operator=(Data&&) noexcept = default;

Eigen::VectorXd rnea(const Model& model, Data& data, const Eigen::VectorXd& qpos,
                     const Eigen::VectorXd& qvel, const Eigen::VectorXd& qacc) {
  check_size(qpos, model.nq(), "qpos");
  check_size(qvel, model.nv(), "qvel");
  check_size(qacc, model.nv(), "qacc");
  Eigen::VectorXd tau(model.nv());
  data.impl().rnea({qpos.data(), qvel.data(), qacc.data(), model.parameters.data()}, {tau.data()});
  return tau;
}

Eigen::MatrixXd mass_matrix(const Model& model, Data& data, const Eigen::VectorXd& qpos) {
  check_size(qpos, model.nq(), "qpos");
  const Sparsity& sp = data.impl().mass_matrix.sparsity_out(0);
  std::vector<double> nz(sp.nnz());
  data.impl().mass_matrix({qpos.data(), model.parameters.data()}, {nz.data()});
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(sp.rows, sp.cols);
  for (int c = 0; c < sp.cols; ++c)
    for (int k = sp.colind[c]; k < sp.colind[c + 1]; ++k) M(sp.row[k], c) = nz[k];
  return M;
}

Eigen::VectorXd bias(const Model& model, Data& data, const Eigen::VectorXd& qpos,
                     const Eigen::VectorXd& qvel) {
  check_size(qpos, model.nq(), "qpos");
  check_size(qvel, model.nv(), "qvel");
  Eigen::VectorXd h(model.nv());
  data.impl().bias({qpos.data(), qvel.data(), model.parameters.data()}, {h.data()});
  return h;
}

Kinematics kinematics(const Model& model, Data& data, const Eigen::VectorXd& qpos) {
  check_size(qpos, model.nq(), "qpos");
  Eigen::Matrix<double, 3, 4> pos;
  Eigen::Matrix<double, 9, 4> rot;
  Kinematics k;
  data.impl().kinematics({qpos.data(), model.parameters.data()},
                  {pos.data(), rot.data(), k.collision_points.data()});
  for (int i = 0; i < 4; ++i) {
    k.frame_positions[i] = pos.col(i);
    k.frame_rotations[i] = Eigen::Map<const Eigen::Matrix3d>(rot.col(i).data());
  }
  return k;
}

Eigen::MatrixXd frame_jacobians(const Model& model, Data& data, const Eigen::VectorXd& qpos) {
  check_size(qpos, model.nq(), "qpos");
  const Sparsity& sp = data.impl().frame_jacobians.sparsity_out(0);
  std::vector<double> nz(sp.nnz());
  Eigen::VectorXd qvel = Eigen::VectorXd::Zero(model.nv());  // unused: J depends on qpos only
  data.impl().frame_jacobians({qpos.data(), qvel.data(), model.parameters.data()}, {nz.data()});
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(sp.rows, sp.cols);
  for (int c = 0; c < sp.cols; ++c)
    for (int k = sp.colind[c]; k < sp.colind[c + 1]; ++k) J(sp.row[k], c) = nz[k];
  return J;
}

AeroState aero(const Model& model, Data& data, const Eigen::VectorXd& qpos,
               const Eigen::VectorXd& qvel) {
  check_size(qpos, model.nq(), "qpos");
  check_size(qvel, model.nv(), "qvel");
  AeroState a;
  a.generalized_force.resize(model.nv());
  data.impl().aero({qpos.data(), qvel.data(), model.parameters.data()},
            {a.generalized_force.data(), a.angles.data()});
  return a;
}

Vector6 propulsion_wrench(const Model& model, Data& data, double thrust) {
  Vector6 w;
  data.impl().propulsion({&thrust, model.parameters.data()}, {w.data()});
  return w;
}

Eigen::VectorXd power(const Model& model, Data& data, const Eigen::VectorXd& qvel,
                      const Eigen::VectorXd& tau, double thrust) {
  check_size(qvel, model.nv(), "qvel");
  check_size(tau, model.n_joints(), "tau");
  Eigen::VectorXd p(1 + model.n_joints());
  data.impl().power({qvel.data(), tau.data(), &thrust, model.parameters.data()}, {p.data()});
  return p;
}

}  // namespace morphdrone
