#include "fd/register.hpp"

#include <memory>

#include "core/discretisation.hpp"
#include "core/scene.hpp"
#include "fd/fv_godunov.hpp"
#include "fd/staggered_fd.hpp"
#include "fd/viscosity.hpp"
#include "limiters/fct_params.hpp"

namespace fctlab {

void register_fd() {
  discretisations().add(
      "fd",
      "staggered-grid Lagrangian finite differences (v at nodes, sigma at cells), leapfrog-exact "
      "at Courant 1; von Neumann-Richtmyer viscosity and FCT on velocity and stress",
      [](const Scene& scene, Params& method) -> std::unique_ptr<Discretisation> {
        return std::make_unique<fd::StaggeredFd>(scene, method);
      });
  discretisations().add(
      "fv",
      "cell-centred Lagrangian finite volumes, exact acoustic Riemann solver at every face; "
      "Godunov / wave-propagation (LeVeque) with TVD limiters (method.fv.limiter), one-step "
      "(forward_euler) or semi-discrete (Runge-Kutta); FCT: Zalesak or the post-step filter",
      [](const Scene& scene, Params& method) -> std::unique_ptr<Discretisation> {
        return std::make_unique<fd::GodunovFv>(scene, method);
      });
  // The wave-propagation scheme is a one-step method (method.fv.time: one_step).
  preferred_integrators()["fv"] = "forward_euler";

  // Checks of these blocks when the scene's method does not use them (core/scene.hpp).
  method_block_checks().add("fd", "staggered FD options (none yet)",
                            [](const Scene&, Params& method) { fd::StaggeredFd::read_block(method); });
  method_block_checks().add("fv", "FV options", [](const Scene& scene, Params& method) {
    fd::GodunovFv::read_block(method, scene.method.stabilisation.fct);
  });
  // SPH's Monaghan reader takes the same keys (alpha, beta >= 0), with other defaults.
  method_block_checks().add("viscosity", "artificial viscosity coefficients",
                            [](const Scene&, Params& method) { fd::VnrViscosity::read(method); });
  method_block_checks().add("fct", "FCT options", [](const Scene&, Params& method) {
    limiters::read_fct_options(method);
  });
}

}  // namespace fctlab
