#include "fd/viscosity.hpp"

#include <cmath>
#include <limits>

namespace fctlab::fd {

VnrViscosity VnrViscosity::read(Params& method) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const VnrViscosity defaults;
  Params p = method.child(
      "viscosity", "von Neumann-Richtmyer artificial viscosity q = rho (c_Q^2 dv^2 - c_L c dv) "
                   "in compressing cells, added to the stress in the momentum equation");
  VnrViscosity v;
  v.linear = p.get_number("alpha", defaults.linear, 0.0, kInf,
                          "FD: linear coefficient c_L of the von Neumann-Richtmyer viscosity");
  v.quadratic = p.get_number("beta", defaults.quadratic, 0.0, kInf,
                             "FD: quadratic coefficient c_Q of the von Neumann-Richtmyer "
                             "viscosity");
  return v;
}

}  // namespace fctlab::fd
