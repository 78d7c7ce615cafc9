// The FD solver's IMEX split (fd/staggered_fd.hpp: stiff = von Neumann-Richtmyer viscosity)
// and the stiff case of issue 4 end to end: with strong viscosity at fine spacing an explicit
// method is held to the viscous step limit, while ark_imex (viscosity implicit) and a DIRK
// step at the elastic Courant limit, with an error of the same level. (Not every DIRK table
// converges here: SDIRK_2_1_2 and ESDIRK324L2SA fail Newton-Krylov, without a preconditioner,
// on this stiff scene; every table converges on the flyer scene; see README.)
#include <gtest/gtest.h>

#include "tests/stiff_split.hpp"

using namespace fctlab;
using namespace fctlab::testing;

TEST(FdSplit, TermsAddUpToTheFullRightHandSide) {
  Simulation sim = build_stiff_bar("fd", {});
  expect_split_adds_up(*sim.discretisation, "fd");
}

TEST(FdSplit, ImexAndDirkStepAtTheElasticLimitWhereExplicitMustNot) {
  const auto run = [](const char* integrator) { return run_stiff_bar("fd", integrator); };
  const StepsAndError expl = run("ssprk3");
  const StepsAndError imex = run("ark_imex");
  const StepsAndError dirk = run("ARKODE_SDIRK_5_3_4");
  // Elastic limit: T c / (cfl dx) = 2e-6 * 6565.6 / (0.5 * 1e-4) = 263 steps; the viscous one is
  // eight times tighter at alpha = 4 (measured: 2142 ssprk3 steps).
  EXPECT_LE(imex.steps, 270);
  EXPECT_LE(dirk.steps, 270);
  EXPECT_GT(expl.steps, 3 * imex.steps);
  // Same error level (the viscosity's smearing dominates the time-discretisation error).
  EXPECT_LT(std::abs(imex.l1 - expl.l1), 0.2 * expl.l1) << imex.l1 << " vs " << expl.l1;
  EXPECT_LT(std::abs(dirk.l1 - expl.l1), 0.2 * expl.l1) << dirk.l1 << " vs " << expl.l1;
}
