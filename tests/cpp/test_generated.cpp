#include <gtest/gtest.h>

#include "morphdrone/layout.hpp"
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

TEST(Generated, UnknownVariantIsAnError) {
  EXPECT_THROW(variant_functions(4), std::invalid_argument);
  EXPECT_THROW(variant_functions(-1), std::invalid_argument);
}

TEST(Model, RejectsWrongParameterCount) {
  EXPECT_THROW(Model(1, Eigen::VectorXd::Zero(3)), std::invalid_argument);
}
