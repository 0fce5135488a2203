// Built instead of ldl_solver.cpp when Ipopt's plug-in headers were not found at configure time.
#include <stdexcept>

#include "ipopt_ldl.hpp"

namespace morphdrone {

bool ldl_solver_available() { return false; }

Ipopt::ApplicationReturnStatus optimize_with_ldl(Ipopt::IpoptApplication&,
                                                 const Ipopt::SmartPtr<Ipopt::TNLP>&, int, int,
                                                 const SolveOptions&, LdlStatistics*) {
  throw std::runtime_error(
      "linear_solver = \"ldl\": this build of morphdrone has no LDL^T solver (Ipopt's plug-in "
      "headers were not found at build time, see cmake/IpoptPluginHeaders.cmake); use "
      "\"mumps\"");
}

}  // namespace morphdrone
