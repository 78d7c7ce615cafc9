// SUNDIALS/PETSc adapters beyond the parameterised test of tests/test_integrator.cpp: CVODE's
// variable order, PETSc option strings, the IMEX/MRI split, adaptive steps, the post-step
// (FCT) contract per family, and the error paths.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>

#include <iostream>
#include <utility>

#include "core/errors.hpp"
#include "core/integrator.hpp"
#include "test_integrator_problems.hpp"

using namespace fctlab;
using fctlab::testing::build;
using fctlab::testing::WaveGrid;

namespace {

struct Outcome {
  double error = INFINITY;
  IntegratorStats stats;
};

Outcome run_pulse(Integrator& integ, WaveGrid& grid, double T) {
  Outcome r;
  r.error = fctlab::testing::run_error(integ, grid, T, grid.exact(T));
  r.stats = integ.stats();
  return r;
}

}  // namespace

TEST(CvodeVariableOrder, ErrorFollowsTheToleranceAndHigherOrderNeedsFewerSteps) {
  // CVODE has no fixed step, so "observed order" is measured against the work: error vs
  // number of steps between rtol 1e-6 and 1e-9, with the largest order limited to q.
  for (const std::string name : {"cvode_bdf", "cvode_adams"}) {
    long steps_q2 = 0, steps_top = 0;
    for (int q : {2, 5}) {
      Outcome r6, r9;
      for (double rtol : {1e-6, 1e-9}) {
        WaveGrid grid(64, 1.0, 0.0, false);
        auto integ = build(name, 0.5, fmt::format("{{rtol: {}, atol: {}, max_order: {}}}", rtol,
                                                  rtol * 1e-2, q));
        (rtol > 1e-7 ? r6 : r9) = run_pulse(*integ, grid, 0.5);
      }
      const double p = std::log(r6.error / r9.error) /
                       std::log(double(r9.stats.steps) / double(r6.stats.steps));
      std::cout << name << " max_order " << q << ": rtol 1e-6 error " << r6.error << " in "
                << r6.stats.steps << " steps; rtol 1e-9 error " << r9.error << " in "
                << r9.stats.steps << " steps; observed order " << p << "\n";
      EXPECT_LT(r9.error, r6.error / 50) << name << " q " << q;  // error follows rtol
      EXPECT_LT(r6.error, 1e-3) << name;
      // Measured: BDF 2.00 (q 2) and 5.30 (q 5); Adams 1.99 (q 2) and, at q 5, an erratic
      // value (the step count barely changes while the error falls 3700x): bounded below only.
      if (name == "cvode_bdf" || q == 2) {
        EXPECT_NEAR(p, q, 0.4) << name << " q " << q;
      } else {
        EXPECT_GT(p, q - 1.0) << name << " q " << q;
      }
      (q == 2 ? steps_q2 : steps_top) = r9.stats.steps;
      EXPECT_GT(r9.stats.nonlinear_iterations, 0);
      EXPECT_GT(r9.stats.linear_iterations, 0);
    }
    EXPECT_LT(steps_top, steps_q2) << name << ": order 5 should need fewer steps than order 2";
  }
}

namespace {

/// Observed order of a fixed-step integrator on `grid`-like problems between cfl and cfl/2.
double order_between(const std::string& name, const std::string& yaml, double cfl, int cells,
                     double nu, bool split, double T, double* e_out = nullptr) {
  double e[2];
  for (int k = 0; k < 2; ++k) {
    WaveGrid grid(cells, 1.0, nu, split);
    auto integ = build(name, cfl / (1 << k), yaml);
    e[k] = run_pulse(*integ, grid, T).error;
  }
  if (e_out) *e_out = e[1];
  return std::log2(e[0] / e[1]);
}

}  // namespace

// A step whose post-step leaves the state alone is not written back: the write had raised
// PETSc's solution state, restarting the method every step, and the FSAL table rk 3bs then
// took 4 right-hand sides per step instead of 3 (and BDF restarted: the order test below).
// The results are the same bits either way.
TEST(PetscOptions, AnUnchangedStepIsNotWrittenBackSoFsalTablesReuseTheirLastStage) {
  WaveGrid grid(64, 1.0, 0.0, false);
  auto integ = build("petsc", 0.5, "{options: '-ts_type rk -ts_rk_type 3bs'}");
  const Outcome r = run_pulse(*integ, grid, 0.5);
  ASSERT_GT(r.stats.steps, 20);
  // 4 for the first step, 3 for each after it.
  EXPECT_EQ(r.stats.rhs_evals, 3 * r.stats.steps + 1) << r.stats.steps << " steps";
}

TEST(PetscOptions, EveryKindOfTsTypeKeepsItsOrder) {
  struct Case {
    std::string options;
    int order;
    bool split;
  };
  const std::vector<Case> cases = {
      {"-ts_type rk -ts_rk_type 4", 4, false},       {"-ts_type rk -ts_rk_type 5dp", 5, false},
      {"-ts_type ssp -ts_ssp_type rks3", 3, false},  {"-ts_type euler", 1, false},
      {"-ts_type theta -ts_theta_theta 0.5", 2, false}, {"-ts_type cn", 2, false},
      {"-ts_type arkimex -ts_arkimex_type 3", 3, true},
      // BDF2: the adapter had written the solution back after every step, which PETSc takes
      // for a changed state and restarts the method (its BDF1 half step and BDF2 start every
      // step): first order, and orders 2 to 6 bitwise the same (outside sweep 8).
      {"-ts_type bdf -ts_bdf_order 2", 2, false},
  };
  for (const auto& c : cases) {
    const std::string yaml = fmt::format("{{options: '{}', rtol: 1.0e-10, atol: 1.0e-12}}", c.options);
    auto probe = build("petsc", 0.5, yaml);
    EXPECT_EQ(probe->properties().order, c.order) << c.options;
    // arkimex: elastic terms explicit, a moderate viscosity implicit (IFunction).
    const double nu = c.split ? 0.002 : 0.0;
    const double cfl = c.order == 1 ? 1.0 / 64 : 0.25;
    double e = 0;
    const double p = order_between("petsc", yaml, cfl, 64, nu, c.split, 0.5, &e);
    std::cout << c.options << ": observed order " << p << " (error " << e << ")\n";
    EXPECT_NEAR(p, c.order, 0.3) << c.options;
  }
}

TEST(SplitIntegrators, ImexAndMultirateKeepTheirOrderWithARealSplit) {
  // Moderate viscosity (its explicit limit 2 nu / dx^2 = 16 against the elastic c / dx = 64):
  // both terms matter, neither is stiff, so the order of the coupling shows.
  struct Case {
    std::string name, yaml;
    int order;
  };
  const std::vector<Case> cases = {
      {"ark_imex", "{rtol: 1.0e-9, atol: 1.0e-11}", 3},
      {"ark_imex",
       "{explicit: ARKODE_ARK436L2SA_ERK_6_3_4, implicit: ARKODE_ARK436L2SA_DIRK_6_3_4, rtol: 1.0e-9, "
       "atol: 1.0e-11}",
       4},
      {"mri", "{}", 3},
      {"mri", "{slow: ARKODE_MRI_GARK_ERK45a, fast: ARKODE_ZONNEVELD_5_3_4}", 4},
      {"mri", "{fast: ARKODE_ESDIRK324L2SA_4_2_3, rtol: 1.0e-9, atol: 1.0e-11}", 3},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(build(c.name, 0.5, c.yaml)->properties().order, c.order) << c.name << " " << c.yaml;
    double e = 0;
    const double p = order_between(c.name, c.yaml, 0.25, 64, 0.002, true, 0.5, &e);
    std::cout << c.name << " " << c.yaml << ": observed order " << p << " (error " << e << ")\n";
    EXPECT_NEAR(p, c.order, 0.3) << c.name << " " << c.yaml;
  }
}

TEST(SplitIntegrators, MriTakesFastSubstepsForTheStiffTerm) {
  WaveGrid grid(64, 1.0, 0.02, true);  // 2 nu / dx^2 = 164 > c / dx = 64
  auto integ = build("mri", 0.5);
  const Outcome r = run_pulse(*integ, grid, 0.25);
  // slow step 0.5 dx / c: 0.25 / (0.5 / 64) = 32 slow steps; fast steps cfl / (c/dx + 2nu/dx^2)
  EXPECT_EQ(r.stats.steps, 32);
  EXPECT_GT(r.stats.rhs_evals_implicit, 3 * r.stats.rhs_evals_explicit);
  EXPECT_LT(r.error, 1e-2);
}

TEST(AdaptiveSteps, LandOnOutputTimesAndFollowTheTolerance) {
  // (Bogacki-Shampine: with a higher order the CFL stability cap, not the tolerance, sets dt.)
  for (const std::string name : {"ARKODE_BOGACKI_SHAMPINE_4_2_3", "ARKODE_KVAERNO_4_2_3", "ark_imex",
                                 "petsc", "cvode_bdf"}) {
    double e[2];
    long steps[2];
    for (int k = 0; k < 2; ++k) {
      const double rtol = k == 0 ? 1e-5 : 1e-8;
      WaveGrid grid(64, 1.0, 0.0, false);
      std::vector<double> y0(grid.size());
      grid.initial_state(y0);
      auto integ = build(name, 0.5, fmt::format("{{adaptive: true, rtol: {}, atol: {}}}", rtol, rtol * 1e-2));
      EXPECT_TRUE(integ->properties().adaptive);
      integ->init(grid, 0.0, y0);
      for (double T : {0.1, 0.25, 0.5}) {
        integ->advance_to(T, nullptr);
        EXPECT_EQ(integ->time(), T) << name;
        if (integ->properties().post_step_hook) {
          EXPECT_EQ(grid.last_post_t, T) << name;
        }
      }
      e[k] = fctlab::testing::rel_error(integ->state(), grid.exact(0.5));
      steps[k] = integ->stats().steps;
    }
    std::cout << name << " adaptive: rtol 1e-5 error " << e[0] << " (" << steps[0]
              << " steps), rtol 1e-8 error " << e[1] << " (" << steps[1] << " steps)\n";
    EXPECT_LT(e[1], e[0] / 30) << name;
    EXPECT_GT(steps[1], steps[0]) << name;
  }
}

TEST(PostStepContract, EveryFamilyPassesTheLastCorrectedStateAndTheStep) {
  // A post-step that changes the state (a uniform damping, standing in for FCT): each call
  // must get V^n = the state the previous call returned, dt = t_new - t_old, and the next
  // step must start from the corrected state (FSAL/multistep solvers restarted).
  for (const std::string name : {"ssprk3", "ARKODE_BOGACKI_SHAMPINE_4_2_3", "ARKODE_VERNER_8_5_6",
                                 "ssprk3_sundials", "ARKODE_SDIRK_5_3_4", "ark_imex", "mri", "petsc"}) {
    WaveGrid grid(32, 1.0, 0.001, true);
    std::vector<double> y0(grid.size()), last(grid.size());
    grid.initial_state(y0);
    last = y0;
    double t_last = 0;
    long bad_old = 0, bad_dt = 0;
    grid.hook = [&](double t_new, double dt, std::span<const double> y_old, std::span<double> y_new) {
      if (!std::equal(y_old.begin(), y_old.end(), last.begin())) ++bad_old;
      if (std::abs(dt - (t_new - t_last)) > 1e-15) ++bad_dt;
      for (double& v : y_new) v *= 0.99;
      std::copy(y_new.begin(), y_new.end(), last.begin());
      t_last = t_new;
    };
    struct Obs final : StepObserver {
      std::vector<double>* last;
      long mismatches = 0, calls = 0;
      void on_step(double, double, long, std::span<const double> y) override {
        ++calls;
        if (!std::equal(y.begin(), y.end(), last->begin())) ++mismatches;
      }
    } obs;
    obs.last = &last;
    auto integ = build(name, 0.5);
    integ->init(grid, 0.0, y0);
    integ->advance_to(0.2, &obs);
    integ->advance_to(0.3, &obs);
    EXPECT_EQ(bad_old, 0) << name;
    EXPECT_EQ(bad_dt, 0) << name;
    EXPECT_EQ(obs.mismatches, 0) << name << ": the observer must see the corrected state";
    EXPECT_EQ(obs.calls, integ->stats().steps) << name;
    EXPECT_EQ(grid.post_steps, integ->stats().post_steps) << name;
    EXPECT_EQ(t_last, 0.3) << name;
    // The damping is applied once per step: the energy-like norm falls by 0.99^steps
    // (checked loosely: a solver that restarted from the uncorrected state would not).
    double n2 = 0, n0 = 0;
    for (std::size_t i = 0; i < y0.size(); ++i) {
      n2 += integ->state()[i] * integ->state()[i];
      n0 += y0[i] * y0[i];
    }
    const double expected = std::pow(0.99, double(integ->stats().steps));
    EXPECT_NEAR(std::sqrt(n2 / n0), expected, 0.05 * expected) << name;
  }
}

TEST(IntegratorErrors, BadNamesAndOptionsAreInputErrorsListingTheChoices) {
  try {
    build("ark_imex", 0.5, "{explicit: ARKODE_NOPE}");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ARKODE_ARK324L2SA_ERK_4_2_3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("method.integrator.explicit"), std::string::npos) << e.what();
  }
  try {
    build("ark_imex", 0.5, "{explicit: ARKODE_ARK324L2SA_ERK_4_2_3, implicit: ARKODE_ARK436L2SA_DIRK_6_3_4}");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not one additive pair"), std::string::npos) << e.what();
  }
  EXPECT_THROW(build("mri", 0.5, "{slow: ARKODE_MRI_GARK_IRK21a}"), InputError);
  EXPECT_THROW(build("mri", 0.5, "{fast: nope}"), InputError);
  EXPECT_THROW(build("mri", 0.5, "{adaptive: true}"), InputError);
  EXPECT_THROW(build("ssprk3_sundials", 0.5, "{adaptive: true}"), InputError);  // no embedding
  EXPECT_THROW(build("cvode_bdf", 0.5, "{adaptive: false}"), InputError);
  EXPECT_THROW(build("cvode_bdf", 0.5, "{max_order: 6}"), InputError);
  EXPECT_THROW(build("ARKODE_SDIRK_2_1_2", 0.5, "{krylov_dim: 0}"), InputError);
  EXPECT_THROW(build("ARKODE_HEUN_EULER_2_1_2", 0.5, "{krylov_dim: 5}"), InputError);  // unknown key
  EXPECT_THROW(build("petsc", 0.5, "{rtol: -1}"), InputError);
  // Below double precision: SUNDIALS' "too much accuracy" (status 3) before; now bad input.
  EXPECT_THROW(build("ARKODE_HEUN_EULER_2_1_2", 0.5, "{adaptive: true, rtol: 1e-30}"), InputError);
  EXPECT_THROW(build("cvode_bdf", 0.5, "{rtol: 2}"), InputError);
  EXPECT_NO_THROW(build("cvode_bdf", 0.5, "{rtol: 1e-15}"));
  // PETSc options are checked when PETSc is up, i.e. at init.
  WaveGrid grid(8, 1.0, 0.0, false);
  std::vector<double> y0(grid.size());
  grid.initial_state(y0);
  try {
    auto integ = build("petsc", 0.5, "{options: '-ts_type nonsense'}");
    integ->init(grid, 0.0, y0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("arkimex"), std::string::npos) << e.what();  // lists types
  }
  try {
    auto integ = build("petsc", 0.5, "{options: '-ts_type rk -ts_rk_type 9zz'}");
    integ->init(grid, 0.0, y0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("9zz"), std::string::npos) << e.what();
  }
  // PETSc ignores options nobody reads: a misspelt one, or one of another -ts_type, is refused
  // by name; the solvers' options of an implicit type are read, and pass. Options of the time
  // loop that fctlab sets itself are refused by name too: PETSc reads them, so they passed,
  // and were then overridden silently or (-ts_max_steps) ended the run with status 3 (a
  // sweep of unseen scenes, 2026-12-18).
  struct Refused {
    const char *options, *named, *why;
  };
  const Refused refused[] = {
      {"-ts_type rk -ts_rk_typ 4", "option -ts_rk_typ of", "did not read"},
      {"-ts_type ssp -ts_rk_type 4", "option -ts_rk_type of", "did not read"},
      {"-ts_type rk -ts_dt 1e-3", "option -ts_dt of", "is set by fctlab"},
      {"-ts_type rk -ts_max_time 1e-7", "option -ts_max_time of", "is set by fctlab"},
      {"-ts_type rk -ts_max_steps 3", "option -ts_max_steps of", "is set by fctlab"},
      {"-ts_type rk -ts_exact_final_time stepover", "option -ts_exact_final_time of",
       "is set by fctlab"},
      {"-ts_type rk -ts_adapt_type basic", "option -ts_adapt_type of", "is set by fctlab"},
      // Words that are no option and no option's value, and two dashes, which PETSc skips
      // silently: its default method ran (a sweep of unseen scenes, 2026-12-18).
      {"-ts_type rk 4", "the word '4' of", "-ts_type already has the value 'rk'"},
      {"-ts_type rk ts_rk_type 5dp", "the word 'ts_rk_type' of", "is no option"},
      {"hello world", "the word 'hello' of", "before any option"},
      {"-ts_type rk --ts_rk_type 5dp", "option '--ts_rk_type' of", "two dashes"},
      // An SSP stage count PETSc takes but that makes no method: 0 stages had given NaN, -5
      // an "instability" (status 3), 1e9 a step that never ended (an outside sweep).
      {"-ts_type ssp -ts_ssp_nstages 0", "-ts_ssp_nstages 0 in", "from 1 to 1000"},
      {"-ts_type ssp -ts_ssp_nstages -5", "-ts_ssp_nstages -5 in", "from 1 to 1000"},
      {"-ts_type ssp -ts_ssp_nstages 1000000000", "-ts_ssp_nstages 1000000000 in",
       "from 1 to 1000"},
      // The tolerances are the integrator's rtol and atol keys: the options had replaced them
      // silently, resolved.yaml still naming the keys' values (outside sweep 8).
      {"-ts_type rk -ts_rtol 1e-2", "option -ts_rtol of", "is set by fctlab"},
      {"-ts_type rk -ts_atol 1e-2", "option -ts_atol of", "is set by fctlab"},
      // Types this adapter cannot drive, refused at set-up (fctlab check too): alpha2, mimex
      // and discgrad had crashed in TSStep (SIGSEGV, exit 139), basicsymplectic, mprk, irk
      // and eimex failed in their first step (status 3 for a set-up error), pseudo ran
      // time-inaccurate steps of its own and glle ignored the fixed step (outside sweep 8).
      {"-ts_type alpha2", "-ts_type alpha2 cannot run here", "second-order systems"},
      {"-ts_type mimex", "-ts_type mimex cannot run here", "arkimex"},
      {"-ts_type eimex", "-ts_type eimex cannot run here", "arkimex"},
      {"-ts_type discgrad", "-ts_type discgrad cannot run here", "gradient"},
      {"-ts_type basicsymplectic", "-ts_type basicsymplectic cannot run here", "momenta"},
      {"-ts_type mprk", "-ts_type mprk cannot run here", "splits"},
      {"-ts_type irk", "-ts_type irk cannot run here", "Jacobian"},
      {"-ts_type pseudo", "-ts_type pseudo cannot run here", "steady state"},
      {"-ts_type glle", "-ts_type glle cannot run here", "fixed step"}};
  for (const auto& [bad, named, why] : refused) {
    SCOPED_TRACE(bad);
    try {
      auto integ = build("petsc", 0.5, fmt::format("{{options: '{}'}}", bad));
      integ->init(grid, 0.0, y0);
      FAIL();
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(named), std::string::npos) << m;
      EXPECT_NE(m.find(why), std::string::npos) << m;
    }
  }
  auto implicit = build("petsc", 0.5, "{options: '-ts_type beuler -snes_rtol 1e-8 -ksp_rtol 1e-6'}");
  EXPECT_NO_THROW(implicit->init(grid, 0.0, y0));
  auto flags = build("petsc", 0.5, "{options: '-ts_type beuler -snes_ksp_ew -ksp_rtol 1e-6'}");
  EXPECT_NO_THROW(flags->init(grid, 0.0, y0));  // an option without a value, then the next
  // With PETSc's error control the adaptor type is the user's to choose.
  auto adaptive = build("petsc", 0.5, "{adaptive: true, options: '-ts_type rk -ts_adapt_type basic'}");
  EXPECT_NO_THROW(adaptive->init(grid, 0.0, y0));
}

TEST(IntegratorErrors, SolverFailuresAreNumericalErrorsWithTimeAndFlag) {
  // A fixed step far beyond what an unpreconditioned 1-vector Krylov space can solve: Newton
  // fails and a fixed step cannot be retried smaller.
  {
    WaveGrid grid(256, 1.0, 1.0, true);
    std::vector<double> y0(grid.size());
    grid.initial_state(y0);
    auto integ = build("ARKODE_SDIRK_2_1_2", 50.0, "{krylov_dim: 1, rtol: 1.0e-10}");
    integ->init(grid, 0.0, y0);
    try {
      integ->advance_to(1.0, nullptr);
      FAIL() << "expected a convergence failure";
    } catch (const NumericalError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("ARK_"), std::string::npos) << m;
      EXPECT_NE(m.find("t = "), std::string::npos) << m;
    }
  }
  // An exception in the right-hand side crosses no C frame: it comes out of advance_to as is.
  class Throwing final : public WaveGrid {
   public:
    Throwing() : WaveGrid(8, 1.0, 0.0, false) {}
    void rhs(double t, std::span<const double> y, std::span<double> f) override {
      if (t > 0.1) throw NumericalError("contact failed at t = 0.1");
      WaveGrid::rhs(t, y, f);
    }
    void rhs_term(double t, std::span<const double> y, std::span<double> f, Term term) override {
      if (t > 0.1) throw NumericalError("contact failed at t = 0.1");
      WaveGrid::rhs_term(t, y, f, term);
    }
  };
  for (const std::string name : {"ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_SDIRK_2_1_2", "ark_imex", "mri",
                                 "cvode_bdf", "petsc"}) {
    Throwing grid;
    std::vector<double> y0(grid.size());
    grid.initial_state(y0);
    auto integ = build(name, 0.5);
    integ->init(grid, 0.0, y0);
    try {
      integ->advance_to(1.0, nullptr);
      FAIL() << name;
    } catch (const NumericalError& e) {
      EXPECT_EQ(std::string(e.what()), "contact failed at t = 0.1") << name;
    }
  }
}
