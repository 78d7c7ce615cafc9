#pragma once
// Shared by the IMEX-split tests of the FD and SPH solvers (test_fd_split.cpp,
// test_sph_split.cpp): the stiff bar of issue 4 (strong artificial viscosity at fine spacing),
// the check that the stiff and nonstiff terms add up to the full right-hand side, and one run
// of the bar with a named integrator.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/run.hpp"
#include "studies/catalogue.hpp"

namespace fctlab::testing {

/// A steel flyer (10 mm, 50 m/s) on a 20 mm steel target at 0.1 mm spacing, output at 2 us,
/// with viscosity alpha = 4, beta = 2 (von Neumann-Richtmyer on FD, Monaghan on SPH).
inline Simulation build_stiff_bar(const std::string& discretisation,
                                  const std::vector<std::string>& sets) {
  const std::string text = "scene: stiff_" + discretisation + R"(
materials: {steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}}
bodies:
  - {name: flyer,  material: steel, from: -0.01, to: 0.0, velocity: 50}
  - {name: target, material: steel, from: 0.0,   to: 0.02}
output: {times: [2e-6]}
method:
  discretisation: )" + discretisation + R"(
  spacing: 1e-4
  stabilisation: viscosity
  viscosity: {alpha: 4.0, beta: 2.0}   # linear and quadratic terms
)";
  register_everything();
  return build_simulation(
      read_scene(load_scene_string(text, "stiff_" + discretisation + ".yaml", sets)));
}

/// On a state compressed everywhere (a velocity ramp, so that the viscosity acts): the
/// nonstiff and stiff terms add up to the full right-hand side, the stiff one is an
/// acceleration only and not zero, and the nonstiff step limit is more than twice the full one.
inline void expect_split_adds_up(Discretisation& d, const std::string& label) {
  ASSERT_TRUE(d.has_split()) << label;
  std::vector<double> y(d.size()), f(d.size()), a(d.size()), b(d.size());
  d.initial_state(y);
  const FieldRange v = d.kick_range();
  for (std::size_t i = 0; i < v.size; ++i) y[v.offset + i] = 50.0 * (1.0 - double(i) / double(v.size));
  d.rhs(0, y, f);
  d.rhs_term(0, y, a, Discretisation::Term::nonstiff);
  d.rhs_term(0, y, b, Discretisation::Term::stiff);
  double bmax = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_NEAR(a[i] + b[i], f[i], 1e-12 * (std::abs(f[i]) + 1)) << label << " " << i;
    if (i < v.offset || i >= v.offset + v.size) {
      EXPECT_EQ(b[i], 0.0) << label << " " << i;  // only accelerations
    }
    bmax = std::max(bmax, std::abs(b[i]));
  }
  EXPECT_GT(bmax, 0.0) << label;  // the viscous term is not trivially zero
  EXPECT_GT(d.max_stable_dt_nonstiff(y), 2.0 * d.max_stable_dt(y)) << label;  // viscous limit tighter
}

struct StepsAndError {
  long steps = 0;
  double l1 = NAN;  ///< L1 of the first error entry, %
};

/// The stiff bar run to its output time with `integrator`; it must complete.
inline StepsAndError run_stiff_bar(const std::string& discretisation,
                                   const std::string& integrator) {
  Simulation sim = build_stiff_bar(discretisation, {"method.integrator.name=" + integrator});
  RunResult r = run_simulation(sim, RunOptions{"", true});
  EXPECT_EQ(r.status, "completed") << integrator << ": " << r.message;
  return {r.stats.steps, r.errors.empty() ? NAN : r.errors[0].L1};
}

}  // namespace fctlab::testing
