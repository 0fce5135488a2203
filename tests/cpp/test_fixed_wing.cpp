// The fixed-wing variant in the C++ core: its generated functions fit the knot layout, the
// Model kind selects them, and model files name the kind.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "generated.hpp"
#include "layout.hpp"
#include "morphdrone/model.hpp"
#include "morphdrone/model_file.hpp"

using namespace morphdrone;

TEST(FixedWing, KnotLayoutMatchesGeneratedFunctions) {
  Evaluator knot(*fixed_wing_functions().knot);
  layout::KnotVariables xv{kFixedWingJoints};
  layout::PreviousVariables pv{kFixedWingJoints};
  layout::KnotOutputs yo{kFixedWingJoints};
  EXPECT_EQ(knot.sparsity_in(0).nnz(), xv.size());
  EXPECT_EQ(knot.sparsity_in(1).nnz(), pv.size());
  EXPECT_EQ(knot.sparsity_out(0).nnz(), yo.size());
}

TEST(FixedWing, KindSelectsTheVariant) {
  const int n = Model::parameter_count(ModelKind::fixed_wing);
  EXPECT_NE(n, Model::parameter_count(1));
  Model m = Model::fixed_wing(Eigen::VectorXd::Zero(n));
  EXPECT_EQ(m.kind, ModelKind::fixed_wing);
  EXPECT_EQ(m.n_joints(), 3);
  EXPECT_EQ(m.nq(), 10);
  EXPECT_EQ(m.nv(), 9);
  EXPECT_EQ(&variant_functions(m), &fixed_wing_functions());
  Model morphing(2, Eigen::VectorXd::Zero(Model::parameter_count(2)));
  EXPECT_EQ(&variant_functions(morphing), &variant_functions(2));
  EXPECT_THROW(Model::fixed_wing(Eigen::VectorXd::Zero(n + 1)), std::invalid_argument);
  // All-zero parameters still evaluate (no division by a parameter at rest).
  Data data(m);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.nq());
  q(3) = 1.0;
  EXPECT_EQ(mass_matrix(m, data, q).rows(), 9);
}

namespace {
std::string write_model_file(const std::string& kind_line, int n_params) {
  const std::string path = ::testing::TempDir() + "fixed_wing.model";
  std::ofstream out(path);
  out << "morphdrone-model/1\nname test\n" << kind_line << "\ncontroller_weight 10\nparameters";
  for (int i = 0; i < n_params; ++i) out << " 0";
  out << "\n";
  for (const char* key : {"joint_position_lower", "joint_position_upper", "joint_velocity",
                          "joint_acceleration", "joint_torque", "joint_torque_rate"})
    out << key << " 1 1 1\n";
  out << "thrust 6\nthrust_rate 12\nalpha -0.2 0.2 -0.7 0.7 -0.7 0.7\n"
         "beta -0.5 0.5 -1.5 1.5 -1.5 1.5\nspeed 25\nangular_rate 1\nangular_acceleration 10\n";
  return path;
}
}  // namespace

TEST(FixedWing, ModelFileNamesTheKind) {
  const int n = Model::parameter_count(ModelKind::fixed_wing);
  ModelFile f = load_model_file(write_model_file("kind fixed_wing", n));
  EXPECT_EQ(f.model.kind, ModelKind::fixed_wing);
  EXPECT_EQ(f.limits.joint_torque.size(), 3);
  try {
    load_model_file(write_model_file("kind glider", n));
    FAIL() << "an unknown kind must be rejected";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("morphing and fixed_wing"), std::string::npos);
  }
}
