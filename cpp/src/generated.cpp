// Table of the generated functions; the C files come from morphdrone.model.generate.
#include "generated.hpp"

#include <stdexcept>
#include <string>

#include "md_model_n0_rnea.h"
#include "md_model_n0_mass_matrix.h"
#include "md_model_n0_bias.h"
#include "md_model_n0_kinematics.h"
#include "md_model_n0_frame_jacobians.h"
#include "md_model_n0_aero.h"
#include "md_model_n0_propulsion.h"
#include "md_model_n0_power.h"
#include "md_knot_n0.h"
#include "md_knot_n0_jac.h"
#include "md_knot_n0_hess.h"
#include "md_model_n1_rnea.h"
#include "md_model_n1_mass_matrix.h"
#include "md_model_n1_bias.h"
#include "md_model_n1_kinematics.h"
#include "md_model_n1_frame_jacobians.h"
#include "md_model_n1_aero.h"
#include "md_model_n1_propulsion.h"
#include "md_model_n1_power.h"
#include "md_knot_n1.h"
#include "md_knot_n1_jac.h"
#include "md_knot_n1_hess.h"
#include "md_model_n2_rnea.h"
#include "md_model_n2_mass_matrix.h"
#include "md_model_n2_bias.h"
#include "md_model_n2_kinematics.h"
#include "md_model_n2_frame_jacobians.h"
#include "md_model_n2_aero.h"
#include "md_model_n2_propulsion.h"
#include "md_model_n2_power.h"
#include "md_knot_n2.h"
#include "md_knot_n2_jac.h"
#include "md_knot_n2_hess.h"
#include "md_model_n3_rnea.h"
#include "md_model_n3_mass_matrix.h"
#include "md_model_n3_bias.h"
#include "md_model_n3_kinematics.h"
#include "md_model_n3_frame_jacobians.h"
#include "md_model_n3_aero.h"
#include "md_model_n3_propulsion.h"
#include "md_model_n3_power.h"
#include "md_knot_n3.h"
#include "md_knot_n3_jac.h"
#include "md_knot_n3_hess.h"
#include "md_model_fw_rnea.h"
#include "md_model_fw_mass_matrix.h"
#include "md_model_fw_bias.h"
#include "md_model_fw_kinematics.h"
#include "md_model_fw_frame_jacobians.h"
#include "md_model_fw_aero.h"
#include "md_model_fw_propulsion.h"
#include "md_model_fw_power.h"
#include "md_knot_fw.h"
#include "md_knot_fw_jac.h"
#include "md_knot_fw_hess.h"

namespace morphdrone {
namespace {

#define MD_FUNCTION(f) \
  GeneratedFunction { #f, f, f##_work, f##_sparsity_in, f##_sparsity_out, f##_n_in, f##_n_out }

const GeneratedFunction k_md_model_n0_rnea = MD_FUNCTION(md_model_n0_rnea);
const GeneratedFunction k_md_model_n0_mass_matrix = MD_FUNCTION(md_model_n0_mass_matrix);
const GeneratedFunction k_md_model_n0_bias = MD_FUNCTION(md_model_n0_bias);
const GeneratedFunction k_md_model_n0_kinematics = MD_FUNCTION(md_model_n0_kinematics);
const GeneratedFunction k_md_model_n0_frame_jacobians = MD_FUNCTION(md_model_n0_frame_jacobians);
const GeneratedFunction k_md_model_n0_aero = MD_FUNCTION(md_model_n0_aero);
const GeneratedFunction k_md_model_n0_propulsion = MD_FUNCTION(md_model_n0_propulsion);
const GeneratedFunction k_md_model_n0_power = MD_FUNCTION(md_model_n0_power);
const GeneratedFunction k_md_knot_n0 = MD_FUNCTION(md_knot_n0);
const GeneratedFunction k_md_knot_n0_jac = MD_FUNCTION(md_knot_n0_jac);
const GeneratedFunction k_md_knot_n0_hess = MD_FUNCTION(md_knot_n0_hess);
const GeneratedFunction k_md_model_n1_rnea = MD_FUNCTION(md_model_n1_rnea);
const GeneratedFunction k_md_model_n1_mass_matrix = MD_FUNCTION(md_model_n1_mass_matrix);
const GeneratedFunction k_md_model_n1_bias = MD_FUNCTION(md_model_n1_bias);
const GeneratedFunction k_md_model_n1_kinematics = MD_FUNCTION(md_model_n1_kinematics);
const GeneratedFunction k_md_model_n1_frame_jacobians = MD_FUNCTION(md_model_n1_frame_jacobians);
const GeneratedFunction k_md_model_n1_aero = MD_FUNCTION(md_model_n1_aero);
const GeneratedFunction k_md_model_n1_propulsion = MD_FUNCTION(md_model_n1_propulsion);
const GeneratedFunction k_md_model_n1_power = MD_FUNCTION(md_model_n1_power);
const GeneratedFunction k_md_knot_n1 = MD_FUNCTION(md_knot_n1);
const GeneratedFunction k_md_knot_n1_jac = MD_FUNCTION(md_knot_n1_jac);
const GeneratedFunction k_md_knot_n1_hess = MD_FUNCTION(md_knot_n1_hess);
const GeneratedFunction k_md_model_n2_rnea = MD_FUNCTION(md_model_n2_rnea);
const GeneratedFunction k_md_model_n2_mass_matrix = MD_FUNCTION(md_model_n2_mass_matrix);
const GeneratedFunction k_md_model_n2_bias = MD_FUNCTION(md_model_n2_bias);
const GeneratedFunction k_md_model_n2_kinematics = MD_FUNCTION(md_model_n2_kinematics);
const GeneratedFunction k_md_model_n2_frame_jacobians = MD_FUNCTION(md_model_n2_frame_jacobians);
const GeneratedFunction k_md_model_n2_aero = MD_FUNCTION(md_model_n2_aero);
const GeneratedFunction k_md_model_n2_propulsion = MD_FUNCTION(md_model_n2_propulsion);
const GeneratedFunction k_md_model_n2_power = MD_FUNCTION(md_model_n2_power);
const GeneratedFunction k_md_knot_n2 = MD_FUNCTION(md_knot_n2);
const GeneratedFunction k_md_knot_n2_jac = MD_FUNCTION(md_knot_n2_jac);
const GeneratedFunction k_md_knot_n2_hess = MD_FUNCTION(md_knot_n2_hess);
const GeneratedFunction k_md_model_n3_rnea = MD_FUNCTION(md_model_n3_rnea);
const GeneratedFunction k_md_model_n3_mass_matrix = MD_FUNCTION(md_model_n3_mass_matrix);
const GeneratedFunction k_md_model_n3_bias = MD_FUNCTION(md_model_n3_bias);
const GeneratedFunction k_md_model_n3_kinematics = MD_FUNCTION(md_model_n3_kinematics);
const GeneratedFunction k_md_model_n3_frame_jacobians = MD_FUNCTION(md_model_n3_frame_jacobians);
const GeneratedFunction k_md_model_n3_aero = MD_FUNCTION(md_model_n3_aero);
const GeneratedFunction k_md_model_n3_propulsion = MD_FUNCTION(md_model_n3_propulsion);
const GeneratedFunction k_md_model_n3_power = MD_FUNCTION(md_model_n3_power);
const GeneratedFunction k_md_knot_n3 = MD_FUNCTION(md_knot_n3);
const GeneratedFunction k_md_knot_n3_jac = MD_FUNCTION(md_knot_n3_jac);
const GeneratedFunction k_md_knot_n3_hess = MD_FUNCTION(md_knot_n3_hess);
const GeneratedFunction k_md_model_fw_rnea = MD_FUNCTION(md_model_fw_rnea);
const GeneratedFunction k_md_model_fw_mass_matrix = MD_FUNCTION(md_model_fw_mass_matrix);
const GeneratedFunction k_md_model_fw_bias = MD_FUNCTION(md_model_fw_bias);
const GeneratedFunction k_md_model_fw_kinematics = MD_FUNCTION(md_model_fw_kinematics);
const GeneratedFunction k_md_model_fw_frame_jacobians = MD_FUNCTION(md_model_fw_frame_jacobians);
const GeneratedFunction k_md_model_fw_aero = MD_FUNCTION(md_model_fw_aero);
const GeneratedFunction k_md_model_fw_propulsion = MD_FUNCTION(md_model_fw_propulsion);
const GeneratedFunction k_md_model_fw_power = MD_FUNCTION(md_model_fw_power);
const GeneratedFunction k_md_knot_fw = MD_FUNCTION(md_knot_fw);
const GeneratedFunction k_md_knot_fw_jac = MD_FUNCTION(md_knot_fw_jac);
const GeneratedFunction k_md_knot_fw_hess = MD_FUNCTION(md_knot_fw_hess);

const VariantFunctions k_variants[4] = {
    {&k_md_model_n0_rnea, &k_md_model_n0_mass_matrix, &k_md_model_n0_bias, &k_md_model_n0_kinematics, &k_md_model_n0_frame_jacobians, &k_md_model_n0_aero, &k_md_model_n0_propulsion, &k_md_model_n0_power, &k_md_knot_n0, &k_md_knot_n0_jac, &k_md_knot_n0_hess},
    {&k_md_model_n1_rnea, &k_md_model_n1_mass_matrix, &k_md_model_n1_bias, &k_md_model_n1_kinematics, &k_md_model_n1_frame_jacobians, &k_md_model_n1_aero, &k_md_model_n1_propulsion, &k_md_model_n1_power, &k_md_knot_n1, &k_md_knot_n1_jac, &k_md_knot_n1_hess},
    {&k_md_model_n2_rnea, &k_md_model_n2_mass_matrix, &k_md_model_n2_bias, &k_md_model_n2_kinematics, &k_md_model_n2_frame_jacobians, &k_md_model_n2_aero, &k_md_model_n2_propulsion, &k_md_model_n2_power, &k_md_knot_n2, &k_md_knot_n2_jac, &k_md_knot_n2_hess},
    {&k_md_model_n3_rnea, &k_md_model_n3_mass_matrix, &k_md_model_n3_bias, &k_md_model_n3_kinematics, &k_md_model_n3_frame_jacobians, &k_md_model_n3_aero, &k_md_model_n3_propulsion, &k_md_model_n3_power, &k_md_knot_n3, &k_md_knot_n3_jac, &k_md_knot_n3_hess},
};

// The fixed-wing variant (python/morphdrone/model/fixed_wing.py).
const VariantFunctions k_fixed_wing = {&k_md_model_fw_rnea, &k_md_model_fw_mass_matrix, &k_md_model_fw_bias, &k_md_model_fw_kinematics, &k_md_model_fw_frame_jacobians, &k_md_model_fw_aero, &k_md_model_fw_propulsion, &k_md_model_fw_power, &k_md_knot_fw, &k_md_knot_fw_jac, &k_md_knot_fw_hess};

}  // namespace

Sparsity Sparsity::from_casadi(const casadi_int_t* sp) {
  Sparsity s;
  s.rows = static_cast<int>(sp[0]);
  s.cols = static_cast<int>(sp[1]);
  if (sp[2] == 1) {  // dense flag
    s.colind.resize(s.cols + 1);
    for (int c = 0; c <= s.cols; ++c) s.colind[c] = c * s.rows;
    s.row.resize(static_cast<size_t>(s.rows) * s.cols);
    for (int c = 0; c < s.cols; ++c)
      for (int r = 0; r < s.rows; ++r) s.row[static_cast<size_t>(c) * s.rows + r] = r;
    return s;
  }
  s.colind.assign(sp + 2, sp + 2 + s.cols + 1);
  s.row.assign(sp + 2 + s.cols + 1, sp + 2 + s.cols + 1 + s.colind.back());
  return s;
}

const VariantFunctions& variant_functions(int joints_per_wing) {
  if (joints_per_wing < 0 || joints_per_wing > 3)
    throw std::invalid_argument("joints per wing must be 0, 1, 2 or 3, got " +
                                std::to_string(joints_per_wing));
  return k_variants[joints_per_wing];
}

const VariantFunctions& fixed_wing_functions() { return k_fixed_wing; }

Evaluator::Evaluator(const GeneratedFunction& f) : f_(&f) {
  for (casadi_int_t i = 0; i < f.n_in(); ++i) in_sparsity_.push_back(Sparsity::from_casadi(f.sparsity_in(i)));
  for (casadi_int_t i = 0; i < f.n_out(); ++i) out_sparsity_.push_back(Sparsity::from_casadi(f.sparsity_out(i)));
  casadi_int_t sz_arg = 0, sz_res = 0, sz_iw = 0, sz_w = 0;
  f.work(&sz_arg, &sz_res, &sz_iw, &sz_w);
  arg_.resize(sz_arg);
  res_.resize(sz_res);
  iw_.resize(sz_iw);
  w_.resize(sz_w);
}

void Evaluator::operator()(const std::vector<const double*>& inputs, const std::vector<double*>& outputs) {
  if (static_cast<int>(inputs.size()) != n_in() || static_cast<int>(outputs.size()) != n_out())
    throw std::invalid_argument(std::string(f_->name) + ": wrong number of inputs or outputs");
  for (size_t i = 0; i < inputs.size(); ++i) arg_[i] = inputs[i];
  for (size_t i = 0; i < outputs.size(); ++i) res_[i] = outputs[i];
  if (f_->eval(arg_.data(), res_.data(), iw_.data(), w_.data(), 0) != 0)
    throw std::runtime_error(std::string(f_->name) + ": evaluation failed");
}

}  // namespace morphdrone
