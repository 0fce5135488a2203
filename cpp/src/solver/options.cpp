// Ipopt options from SolveOptions (options.hpp).
#include "solver/options.hpp"

#include <IpRegOptions.hpp>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace morphdrone {
namespace detail {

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

}  // namespace detail

void check_ipopt_options(const std::map<std::string, std::string>& options) {
  // without a console journal: Ipopt would print its own message for every refused value
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  for (const auto& [name, value] : options)
    if (const std::string error = detail::set_ipopt_option(*app, name, value); !error.empty())
      throw std::invalid_argument("SolveOptions.ipopt: " + error);
}

}  // namespace morphdrone
