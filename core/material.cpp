#include "core/material.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace fctlab {

double Material::wave_speed() const { return std::sqrt(modulus(0.0) / density()); }
double Material::impedance() const { return density() * wave_speed(); }

LinearElastic::LinearElastic(double density, double bulk_modulus, double shear_modulus)
    : rho0_(density), k_(bulk_modulus), g_(shear_modulus),
      m_(bulk_modulus + 4.0 * shear_modulus / 3.0) {}  // constrained (P-wave) modulus, Pa

const Registry<MaterialFactory>& material_models() {
  static const Registry<MaterialFactory> reg = [] {
    Registry<MaterialFactory> r("material model");
    r.add("linear_elastic",
          "ideal elastic in uniaxial strain, sigma = (K + 4G/3) e; keys density, bulk_modulus, "
          "shear_modulus",
          [](Params& p) -> std::shared_ptr<const Material> {
            const double inf = std::numeric_limits<double>::infinity();
            const double rho = p.require_positive("density", "reference density, kg/m^3");
            const double k = p.require_positive("bulk_modulus", "bulk modulus K, Pa");
            const double g = p.require_number("shear_modulus", 0.0, inf, "shear modulus G, Pa");
            auto m = std::make_shared<LinearElastic>(rho, k, g);
            // Values each finite whose wave speed or impedance is not (K + 4G/3 past 1.8e308,
            // a density of 1e-300 or 1e308): the run then stopped at step 0 with status 3, a
            // "step size collapse" of a stable step 0 or inf (a sweep of unseen scenes,
            // 2026-12-18). Bad input, named here.
            const double c = m->wave_speed(), z = m->impedance();  // m/s, Pa s/m
            const double mod = m->modulus(0.0);
            const auto usable = [](double q) {
              return std::isfinite(q) && q > 0 && std::isfinite(1.0 / q);
            };
            if (!usable(mod) || !usable(c) || !usable(z)) {
              p.fail("", fmt::format("K + 4G/3 = {:.6g} Pa, wave speed sqrt((K + 4G/3) / density) "
                                     "= {:.6g} m/s, impedance density x speed = {:.6g} Pa s/m: "
                                     "expected each finite and positive with a finite inverse "
                                     "(density, bulk_modulus, shear_modulus far out of range)",
                                     mod, c, z));
            }
            return m;
          });
    return r;
  }();
  return reg;
}

}  // namespace fctlab
