// The SPH solver's IMEX split (sph/sph.hpp: stiff = Monaghan's viscous acceleration,
// nonstiff = the elastic kick and the drift) and the stiff case of issue 4 on the meshfree
// side: with strong viscosity at fine spacing, an explicit method is held to the viscous step
// limit while ark_imex (viscosity implicit), a DIRK and the multirate method (viscosity as
// the fast term) step at the elastic Courant limit, with the same error.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/stiff_split.hpp"

using namespace fctlab;
using namespace fctlab::testing;

TEST(SphSplit, TermsAddUpToTheFullRightHandSide) {
  for (const char* form : {"difference", "symmetric"}) {
    Simulation sim = build_stiff_bar(
        "sph", {std::string("method.sph.form=") + form, "method.sph.gradient_correction=true"});
    expect_split_adds_up(*sim.discretisation, form);
  }
  // Without viscosity there is no split: the stiff term is zero.
  Simulation plain = build_stiff_bar("sph", {"method.stabilisation=none"});
  EXPECT_FALSE(plain.discretisation->has_split());
}

TEST(SphSplit, ToleranceScalesArePhysical) {
  Simulation sim = build_stiff_bar("sph", {});
  Discretisation& d = *sim.discretisation;
  std::vector<double> y(d.size()), s(d.size());
  d.initial_state(y);
  d.tolerance_scales(y, s);
  const std::size_t n = d.size() / 4;
  const double c = std::sqrt((222.5e9 + 4.0 / 3.0 * 85.3e9) / 7800.0);
  EXPECT_DOUBLE_EQ(s[0], 1e-4);                            // position: the spacing, m
  EXPECT_DOUBLE_EQ(s[n], 50.0);                            // velocity: the impact speed, m/s
  EXPECT_NEAR(s[2 * n], 7800.0 * c * 50.0, 1e-6 * s[2 * n]);  // stress: rho c v, Pa
  EXPECT_NEAR(s[3 * n], 7800.0 * 50.0 / c, 1e-9);          // density: rho v / c, kg/m^3
}

TEST(SphSplit, ImexDirkAndMultirateStepAtTheElasticLimitWhereExplicitMustNot) {
  const auto run = [](const std::string& integrator) { return run_stiff_bar("sph", integrator); };
  const StepsAndError expl = run("ssprk3");
  // Elastic limit: T c / (cfl dx) = 2e-6 * 6565.6 / (0.5 * 1e-4) = 263 steps; the viscous one
  // is about four times tighter at alpha = 4 (measured: 1128 ssprk3 steps).
  for (const char* name : {"ark_imex", "ARKODE_SDIRK_5_3_4", "mri"}) {
    const StepsAndError o = run(name);
    EXPECT_LE(o.steps, 270) << name;
    EXPECT_GT(expl.steps, 3 * o.steps) << name;
    // Same error level (the viscosity's smearing dominates the time-discretisation error).
    EXPECT_LT(std::abs(o.l1 - expl.l1), 0.05 * expl.l1) << name << ": " << o.l1 << " vs " << expl.l1;
  }
}
