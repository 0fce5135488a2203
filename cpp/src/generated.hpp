// Private to the core (not installed): the CasADi-generated model functions behind one small C++ interface (acados style): a table of
// function pointers per variant, and an evaluator that owns its work buffers. Generated code keeps
// no state, so evaluators on different threads never share anything.
#pragma once

#include <string>
#include <vector>

namespace morphdrone {

using casadi_int_t = long long;

struct GeneratedFunction {
  const char* name;
  int (*eval)(const double** arg, double** res, casadi_int_t* iw, double* w, int mem);
  int (*work)(casadi_int_t* sz_arg, casadi_int_t* sz_res, casadi_int_t* sz_iw, casadi_int_t* sz_w);
  const casadi_int_t* (*sparsity_in)(casadi_int_t i);
  const casadi_int_t* (*sparsity_out)(casadi_int_t i);
  casadi_int_t (*n_in)();
  casadi_int_t (*n_out)();
};

// Compressed column sparsity of one generated input or output.
struct Sparsity {
  int rows = 0, cols = 0;
  std::vector<int> colind, row;
  int nnz() const { return static_cast<int>(row.size()); }
  static Sparsity from_casadi(const casadi_int_t* sp);
};

// The functions of one model variant (morphing: joints per wing 0..3; or the fixed wing).
struct VariantFunctions {
  const GeneratedFunction* rnea;
  const GeneratedFunction* mass_matrix;
  const GeneratedFunction* bias;
  const GeneratedFunction* kinematics;
  const GeneratedFunction* frame_jacobians;
  const GeneratedFunction* aero;
  const GeneratedFunction* propulsion;
  const GeneratedFunction* power;
  const GeneratedFunction* knot;
  const GeneratedFunction* knot_jac;
  const GeneratedFunction* knot_hess;
};

// Throws std::invalid_argument for a joint count without generated code.
const VariantFunctions& variant_functions(int joints_per_wing);
// The fixed-wing variant: one airframe with aileron, elevator and rudder joints.
const VariantFunctions& fixed_wing_functions();
struct Model;
// The generated functions of a model's variant (model.cpp).
const VariantFunctions& variant_functions(const Model& model);

// Evaluates one generated function with its own buffers; outputs are dense-or-sparse nonzeros as
// CasADi lays them out (column-major nonzeros).
class Evaluator {
 public:
  explicit Evaluator(const GeneratedFunction& f);
  int n_in() const { return static_cast<int>(in_sparsity_.size()); }
  int n_out() const { return static_cast<int>(out_sparsity_.size()); }
  const Sparsity& sparsity_in(int i) const { return in_sparsity_.at(i); }
  const Sparsity& sparsity_out(int i) const { return out_sparsity_.at(i); }
  // inputs: pointers to nnz(sparsity_in(i)) doubles each; outputs: nnz(sparsity_out(i)) each.
  void operator()(const std::vector<const double*>& inputs, const std::vector<double*>& outputs);
  const char* name() const { return f_->name; }

 private:
  const GeneratedFunction* f_;
  std::vector<Sparsity> in_sparsity_, out_sparsity_;
  std::vector<const double*> arg_;
  std::vector<double*> res_;
  std::vector<casadi_int_t> iw_;
  std::vector<double> w_;
};

}  // namespace morphdrone
