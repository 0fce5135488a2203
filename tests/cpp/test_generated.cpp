#include <gtest/gtest.h>

#include "md_parameter_layout.h"
#include "generated.hpp"
#include "layout.hpp"
#include "morphdrone/model.hpp"

using namespace morphdrone;

TEST(Generated, KnotLayoutMatchesGeneratedFunctions) {
  for (int n = 0; n <= 3; ++n) {
    const auto& f = variant_functions(n);
    Evaluator knot(*f.knot);
    layout::KnotVariables xv{2 * n};
    layout::PreviousVariables pv{2 * n};
    layout::KnotOutputs yo{2 * n};
    EXPECT_EQ(knot.sparsity_in(0).nnz(), xv.size()) << "joints per wing " << n;
    EXPECT_EQ(knot.sparsity_in(1).nnz(), pv.size()) << "joints per wing " << n;
    EXPECT_EQ(knot.sparsity_out(0).nnz(), yo.size()) << "joints per wing " << n;
  }
}

TEST(Generated, ParameterLayoutMatchesGeneratedFunctions) {
  // the generator's table of named offsets and the generated functions agree on every variant
  namespace pl = parameter_layout;
  EXPECT_EQ(pl::n0::size, Model::parameter_count(0));
  EXPECT_EQ(pl::n1::size, Model::parameter_count(1));
  EXPECT_EQ(pl::n2::size, Model::parameter_count(2));
  EXPECT_EQ(pl::n3::size, Model::parameter_count(3));
  EXPECT_EQ(pl::fw::size, Model::parameter_count(ModelKind::fixed_wing));
  // the last block of each variant ends the vector
  EXPECT_EQ(pl::n3::collision_points.offset + pl::n3::collision_points.size, pl::n3::size);
  EXPECT_EQ(pl::fw::collision_points.offset + pl::fw::collision_points.size, pl::fw::size);
  EXPECT_EQ(pl::environment::wind.size, 3);
}

TEST(Generated, UnknownVariantIsAnError) {
  EXPECT_THROW(variant_functions(4), std::invalid_argument);
  EXPECT_THROW(variant_functions(-1), std::invalid_argument);
}

TEST(Model, RejectsWrongParameterCount) {
  EXPECT_THROW(Model(1, Eigen::VectorXd::Zero(3)), std::invalid_argument);
}
