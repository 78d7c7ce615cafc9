#include "sph/register.hpp"

#include "core/discretisation.hpp"
#include "core/scene.hpp"
#include "sph/sph.hpp"

namespace fctlab::sph {

void register_sph() {
  discretisations().add(
      "sph",
      "1-D SPH (paper eqs. 1, 3): cubic_spline | wendland_c2 kernels, ghost-particle ends, "
      "separable contact, Monaghan viscosity, FCT on velocity and stress",
      [](const Scene& scene, Params& method) -> std::unique_ptr<Discretisation> {
        return std::make_unique<SphDiscretisation>(scene, SphOptions::read(scene, method));
      });
  // The check of an sph block that a scene of another method carries (core/scene.hpp): the
  // same reader, on a copy of the scene without stabilisation (so that it reads method.sph
  // only; the viscosity and fct blocks have checks of their own).
  method_block_checks().add("sph", "SPH options", [](const Scene& scene, Params& method) {
    Scene plain = scene;
    plain.method.stabilisation = {};
    SphOptions::read(plain, method);
  });
}

}  // namespace fctlab::sph
