// Integrators (core/integrator, core/integrators_*): one parameterised test over every
// registered integrator on two smooth linear problems (observed order vs nominal: an
// oscillator, and a smooth elastic pulse on a staggered grid with its exact semi-discrete
// solution), landing on output times, and the post-step hook contract; then the ERKStep
// stale-RHS defect (with and without the adapter's workaround), CVODE's variable order, PETSc
// option strings, the IMEX/MRI split, adaptive steps and the error paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <tuple>

#include "core/errors.hpp"
#include "core/integrator.hpp"
#include "core/integrators_arkode.hpp"
#include "test_integrator_problems.hpp"

using namespace fctlab;
using fctlab::testing::build;
using fctlab::testing::WaveGrid;

namespace {

/// The harmonic oscillator x' = v, v' = -w^2 x as a two-field "discretisation"; the exact
/// solution is x = cos(w t), v = -w sin(w t). The stable step at Courant 1 is 1/w. With
/// `tail`, a third field e' = v after the velocity (e = x + 1/2), so that the kicked field
/// lies between others, as in the FD and SPH layouts.
class Oscillator final : public Discretisation {
 public:
  explicit Oscillator(double w, bool tail = false) : w_(w), tail_(tail) {
    if (tail_) previous.push_back(1.5);
  }
  std::string name() const override { return "oscillator"; }
  std::size_t size() const override { return tail_ ? 3 : 2; }
  std::vector<FieldRange> fields() const override {
    if (tail_) return {{"x", 0, 1}, {"v", 1, 1}, {"e", 2, 1}};
    return {{"x", 0, 1}, {"v", 1, 1}};
  }
  FieldRange kick_range() const override { return {"v", 1, 1}; }
  void initial_state(std::span<double> y) const override {
    y[0] = 1;
    y[1] = 0;
    if (tail_) y[2] = 1.5;
  }
  void rhs(double, std::span<const double> y, std::span<double> dydt) override {
    dydt[0] = y[1];
    dydt[1] = -w_ * w_ * y[0];
    if (tail_) dydt[2] = y[1];
  }
  double max_stable_dt(std::span<const double>) const override { return 1.0 / w_; }
  std::vector<FieldRange> post_step_reads_old() const override {
    if (!reads_v_only) return fields();
    return {{"v", 1, 1}};
  }
  void post_step(double t_new, double, std::span<const double> y_old,
                 std::span<double> y_new) override {
    ++post_steps;
    last_post_t = t_new;
    // y_old must be the state the step started from: the previous post-step's output
    // (bitwise), or the initial state; with reads_v_only, on v (the other entries are
    // unspecified; counted where they are not y^n).
    if (reads_v_only) {
      if (y_old[1] != previous[1]) ++wrong_y_old;
      if (y_old[0] != previous[0]) ++stale_unread;
    } else if (!std::equal(y_old.begin(), y_old.end(), previous.begin())) {
      ++wrong_y_old;
    }
    if (damp) y_new[1] *= 1.0 - 1e-3;  // a correction the next step must start from
    previous.assign(y_new.begin(), y_new.end());
  }
  std::vector<ProfilePoint> profile(std::span<const double>) const override { return {}; }
  Totals totals(std::span<const double>) const override { return {}; }
  std::vector<std::string> components() const override { return {"oscillator"}; }

  long post_steps = 0;
  double last_post_t = 0;
  bool damp = false;
  long wrong_y_old = 0;
  bool reads_v_only = false;  // post_step_reads_old: v only
  long stale_unread = 0;      // post-steps whose unread y_old[0] was not y^n
  std::vector<double> previous = {1.0, 0.0};  // the initial state

 private:
  double w_;
  bool tail_;
};

/// Options for the order tests: tight Newton tolerances so that implicit methods show their
/// truncation error, not the nonlinear-solve tolerance (much tighter than 1e-9 defeats the
/// difference-quotient Jv, whose increment ARKODE scales with the tolerances).
std::string order_options(const std::string& name) {
  const auto p = make_integrator(name, 0.5)->properties();
  if (p.is_explicit || name == "petsc") return "{}";
  return "{rtol: 1.0e-9, atol: 1.0e-11}";
}

/// Errors below this are round-off (explicit: about 5e-15 here) or Newton tolerance (implicit).
double error_floor(const std::string& name) {
  const auto p = make_integrator(name, 0.5)->properties();
  return p.is_explicit ? 1e-13 : 1e-10;
}

struct Order {
  double p = NAN;
  double e1 = NAN, e2 = NAN, cfl = NAN;
};

/// Observed order from error(cfl) on a halving sequence: of the pairs (c, c/2) with
/// e(c) < 0.05 (asymptotic, stable) and e(c/2) > floor (above round-off and solver
/// tolerances), the one with the smallest steps among the first four found.
Order observed_order(const std::function<double(double)>& error, const std::vector<double>& cfls,
                     double floor) {
  Order o;
  int found = 0;
  double prev = error(cfls[0]);
  for (std::size_t k = 0; k + 1 < cfls.size() && found < 4 && prev > floor; ++k) {
    const double next = error(cfls[k + 1]);
    if (prev < 0.05 && next > floor) {
      o.p = std::log(prev / next) / std::log(cfls[k] / cfls[k + 1]);
      o.e1 = prev;
      o.e2 = next;
      o.cfl = cfls[k];
      ++found;
    }
    prev = next;
  }
  return o;
}

std::vector<double> halvings(double c0, int n) {
  std::vector<double> c;
  for (int k = 0; k < n; ++k) c.push_back(c0 / std::pow(2.0, k));
  return c;
}

/// integ started at t = 0 from d's initial state.
void start_at_initial_state(Integrator& integ, Discretisation& d) {
  std::vector<double> y0(d.size());
  d.initial_state(y0);
  integ.init(d, 0.0, y0);
}

double oscillator_error(const std::string& name, double cfl, double T, const std::string& yaml) {
  Oscillator osc(2.0);
  auto integ = build(name, cfl, yaml);
  start_at_initial_state(*integ, osc);
  try {
    integ->advance_to(T, nullptr);
  } catch (const NumericalError&) {
    return INFINITY;  // too large a step (unstable, or Newton failed): skipped by observed_order
  }
  const auto y = integ->state();
  return std::hypot(y[0] - std::cos(2.0 * T), y[1] + 2.0 * std::sin(2.0 * T));
}

/// The smooth elastic pulse: 64 cells, c = 1, no viscosity, half a transit; the step at
/// cfl = 1 is dx / c, so T = 0.5 is a whole number of steps for every cfl = 2^-k.
constexpr int kCells = 64;
constexpr double kPulseT = 0.5;

double pulse_error(Integrator& integ, int cells = kCells, double nu = 0.0, bool split = false,
                   double T = kPulseT) {
  WaveGrid grid(cells, 1.0, nu, split);
  static std::map<std::tuple<int, double, bool, double>, std::vector<double>> cache;
  auto& ex = cache[{cells, nu, split, T}];
  if (ex.empty()) ex = grid.exact(T);
  return fctlab::testing::run_error(integ, grid, T, ex);
}

class EveryIntegrator : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST(Integrators, ConstructionIsCheap) {
  // `fctlab list` builds every registered integrator: no PETSc initialisation, no solver memory.
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& n : integrators().names()) {
    const auto p = make_integrator(n, 0.5)->properties();
    EXPECT_GE(p.order, 1) << n;
    EXPECT_GE(p.stages, 1) << n;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 0.1) << "constructing every integrator took " << s << " s";
  EXPECT_EQ(integrators().names().size(), 4u + 15u + 1u + 23u + 2u + 2u + 1u);
}

TEST_P(EveryIntegrator, ObservedOrderMatchesNominalOnTheOscillator) {
  const auto props = make_integrator(GetParam(), 0.5)->properties();
  if (props.adaptive) GTEST_SKIP() << "adaptive only: see CvodeVariableOrder";
  const std::string yaml = order_options(GetParam());
  // T = 3, dt = cfl / 2: cfl = 6 / 2^k gives whole numbers of steps.
  const Order o = observed_order(
      [&](double c) { return oscillator_error(GetParam(), c, 3.0, yaml); }, halvings(1.5, 15),
      error_floor(GetParam()));
  EXPECT_NEAR(o.p, props.order, 0.3) << GetParam() << ": errors " << o.e1 << ", " << o.e2
                                     << " at cfl " << o.cfl << ", " << o.cfl / 2;
}

TEST_P(EveryIntegrator, ObservedOrderMatchesNominalOnASmoothPulse) {
  // The smooth elastic problem of issue 4 (no limiter); catches the ERKStep stale-RHS defect
  // (ERKStepStaleRhs below shows the adapter's workaround is what makes it pass).
  const auto props = make_integrator(GetParam(), 0.5)->properties();
  if (props.adaptive) GTEST_SKIP() << "adaptive only: see CvodeVariableOrder";
  const std::string yaml = order_options(GetParam());
  const Order o = observed_order(
      [&](double c) {
        auto integ = build(GetParam(), c, yaml);
        return pulse_error(*integ);
      },
      halvings(1.0, 13), error_floor(GetParam()));
  EXPECT_NEAR(o.p, props.order, 0.3) << GetParam() << ": errors " << o.e1 << ", " << o.e2
                                     << " at cfl " << o.cfl << ", " << o.cfl / 2;
}

// The post-step reads y^n as the state the step started from, corrections included: the
// built-in Runge-Kutta methods hand over their stage buffer instead of copying y^n, the
// fixed-step ARKODE adapters the other of their two output vectors (a stale buffer here
// would give FCT the wrong low-order bounds).
TEST_P(EveryIntegrator, PostStepSeesTheCorrectedStateTheStepStartedFrom) {
  for (const bool tail : {false, true}) {  // the kicked field last, then between two others
    SCOPED_TRACE(tail ? "x, v, e" : "x, v");
    Oscillator osc(1.0, tail);
    osc.damp = true;
    auto integ = make_integrator(GetParam(), 0.37);
    if (!integ->properties().post_step_hook) GTEST_SKIP() << "no post-step hook";
    start_at_initial_state(*integ, osc);
    integ->advance_to(1.0, nullptr);
    integ->advance_to(2.5, nullptr);
    EXPECT_GE(osc.post_steps, 7);
    EXPECT_EQ(osc.wrong_y_old, 0) << "of " << osc.post_steps << " post-steps";
    EXPECT_EQ(osc.previous.size(), integ->state().size());
    EXPECT_TRUE(std::equal(osc.previous.begin(), osc.previous.end(), integ->state().begin()));
  }
}

// A post-step that reads y^n of v only: every integrator still gives it v^n, and the same
// states as when it reads everything; the leapfrog no longer copies x (its y_old[0] stays
// what it was: not x^n).
TEST_P(EveryIntegrator, PostStepReadingOneFieldGetsItAndTheSameStates) {
  for (const bool tail : {false, true}) {
    SCOPED_TRACE(tail ? "x, v, e" : "x, v");
    std::vector<double> states[2];
    long stale = 0;
    for (const bool v_only : {false, true}) {
      Oscillator osc(1.0, tail);
      osc.damp = true;
      osc.reads_v_only = v_only;
      auto integ = make_integrator(GetParam(), 0.37);
      if (!integ->properties().post_step_hook) GTEST_SKIP() << "no post-step hook";
      start_at_initial_state(*integ, osc);
      integ->advance_to(2.5, nullptr);
      EXPECT_GE(osc.post_steps, 6);
      EXPECT_EQ(osc.wrong_y_old, 0) << "of " << osc.post_steps << " post-steps";
      states[v_only].assign(integ->state().begin(), integ->state().end());
      stale = osc.stale_unread;
    }
    EXPECT_EQ(states[0], states[1]);
    if (GetParam() == "leapfrog") {
      EXPECT_GT(stale, 0);
    }
  }
}

TEST_P(EveryIntegrator, LandsExactlyOnTheTargetAndCallsThePostStepHook) {
  Oscillator osc(1.0);
  auto integ = make_integrator(GetParam(), 0.37);
  const auto props = integ->properties();
  start_at_initial_state(*integ, osc);
  integ->advance_to(1.0, nullptr);
  EXPECT_EQ(integ->time(), 1.0);
  integ->advance_to(2.5, nullptr);
  EXPECT_EQ(integ->time(), 2.5);
  integ->advance_to(2.5, nullptr);  // already there: no step
  EXPECT_EQ(integ->time(), 2.5);
  const auto s = integ->stats();
  EXPECT_GT(s.rhs_evals, 0);
  if (!props.post_step_hook) {
    EXPECT_EQ(osc.post_steps, 0);  // CVODE: no hook, FCT refused by the run loop
    return;
  }
  EXPECT_EQ(osc.last_post_t, 2.5);  // the last post-step ran at the output time itself
  EXPECT_EQ(osc.post_steps, s.steps);
  if (props.adaptive) return;
  EXPECT_LE(s.last_dt, 0.37 * (1 + 1e-12));
  // ceil(2.5 / 0.37) = 7 steps at most one more for the split before each output time
  EXPECT_GE(s.steps, 7);
  EXPECT_LE(s.steps, 9);
}

INSTANTIATE_TEST_SUITE_P(Registered, EveryIntegrator, ::testing::ValuesIn(integrators().names()),
                         [](const auto& param_info) { return param_info.param; });

// --- Fixed steps: landing on output times, and the leapfrog's variable-step kick ------------

TEST(FixedStep, ReachesTheTargetInTheFewestEqualSteps) {
  // 2.5 Courant steps to go: three equal steps of 2.5 / 3, not two whole ones and a half.
  EXPECT_DOUBLE_EQ(next_fixed_step(1.0, 1.0, 0.0, 2.5, 0), 2.5 / 3);
  EXPECT_DOUBLE_EQ(next_fixed_step(0.5, 2.0, 10.0, 12.5, 0), 2.5 / 3);  // cfl * stable step
  EXPECT_DOUBLE_EQ(next_fixed_step(1.0, 1.0, 0.0, 1.5, 0), 0.75);
  EXPECT_EQ(next_fixed_step(1.0, 1.0, 0.0, 0.9, 0), 0.9);  // the remainder, exactly
  // Whole steps to within rounding keep the Courant step itself (Courant 1 stays exact).
  EXPECT_EQ(next_fixed_step(1.0, 1.0, 0.0, 3.0 * (1 + 1e-14), 0), 1.0);
  EXPECT_EQ(next_fixed_step(1.0, 1.0, 0.0, 3.0 * (1 - 1e-14), 0), 1.0);
  EXPECT_EQ(next_fixed_step(1.0, 1.0, 0.0, 1e6, 0), 1.0);
}

TEST(FixedStep, LeapfrogKicksOverTheMeanOfTheStepsBesideIt) {
  // x' = v, v' = -4 x from (1, 0); cfl 0.8: steps of 0.4. To t = 0.4: one step (kick 0.4, drift
  // 0.4); to t = 0.7: one step of 0.3, whose kick spans (0.4 + 0.3) / 2 = 0.35 (the velocities
  // live at the half steps), its drift 0.3. (A kick of 0.3 there gives v = -2.032, not -2.104.)
  Oscillator osc(2.0);
  auto integ = make_integrator("leapfrog", 0.8);
  start_at_initial_state(*integ, osc);
  integ->advance_to(0.4, nullptr);
  integ->advance_to(0.7, nullptr);
  double x = 1.0, v = 0.0;
  v += 0.4 * (-4.0 * x);
  x += 0.4 * v;
  v += 0.35 * (-4.0 * x);
  x += 0.3 * v;
  const auto y = integ->state();
  EXPECT_EQ(integ->stats().steps, 2);
  EXPECT_DOUBLE_EQ(y[0], x);
  EXPECT_DOUBLE_EQ(y[1], v);
}

// --- The ERKStep stale-RHS defect of packaged SUNDIALS 6.4.1 (DESIGN.md, Facts) -----------

TEST(ERKStepStaleRhs, WithoutTheWorkaroundNineTablesGoWrong) {
  // Without a postprocess function, packaged ERKStep reuses a stale right-hand side at the
  // start of each step for 9 of the 15 tables (DESIGN.md, Facts). Measured here on the pulse:
  // five of them drop to a lower order (ARK324 3 -> 2, ARK436 4 -> 3, SAYFY_ABURUB 4 -> 2,
  // ARK548 5 -> 3, VERNER 6 -> 3); the other four keep their order but change their error
  // (Heun-Euler 2.5x, ARK437 7.5x, ARK548b 1.3x larger; Fehlberg 13 unstable at cfl 1).
  // The six unaffected tables give bit-identical results either way.
  const std::vector<std::string> affected = {
      "ARKODE_HEUN_EULER_2_1_2",      "ARKODE_ARK324L2SA_ERK_4_2_3", "ARKODE_ARK436L2SA_ERK_6_3_4",
      "ARKODE_SAYFY_ABURUB_6_3_4",    "ARKODE_ARK548L2SA_ERK_8_4_5", "ARKODE_VERNER_8_5_6",
      "ARKODE_FEHLBERG_13_7_8",       "ARKODE_ARK437L2SA_ERK_7_3_4", "ARKODE_ARK548L2SAb_ERK_8_4_5"};
  const std::vector<std::string> lose_order = {
      "ARKODE_ARK324L2SA_ERK_4_2_3", "ARKODE_ARK436L2SA_ERK_6_3_4", "ARKODE_SAYFY_ABURUB_6_3_4",
      "ARKODE_ARK548L2SA_ERK_8_4_5", "ARKODE_VERNER_8_5_6"};
  auto in = [](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  for (const auto& table : arkode_erk_table_names()) {
    const int q = make_integrator(table, 0.5)->properties().order;
    std::map<double, double> err[2];
    auto error = [&](bool workaround, double c) {
      auto integ = make_arkode_erk(table, c, SolverOptions{}, workaround);
      return err[workaround][c] = pulse_error(*integ);
    };
    const Order with = observed_order([&](double c) { return error(true, c); }, halvings(1.0, 13), 1e-13);
    const Order without =
        observed_order([&](double c) { return error(false, c); }, halvings(1.0, 13), 1e-13);
    EXPECT_NEAR(with.p, q, 0.3) << table << " with the workaround";
    double worst = 0;  // largest relative change of the error between the two runs
    for (const auto& [c, e] : err[true]) {
      if (err[false].count(c) && e > 1e-13) worst = std::max(worst, std::abs(err[false][c] / e - 1));
    }
    if (in(lose_order, table)) {
      EXPECT_LT(without.p, q - 0.7) << table << ": without the workaround order " << without.p;
    }
    if (in(affected, table)) {
      EXPECT_GT(worst, 0.25) << table << ": the defect should change the error";
    } else {
      EXPECT_EQ(worst, 0.0) << table << " is not affected by the defect";
      EXPECT_NEAR(without.p, q, 0.3) << table;
    }
  }
}

TEST(ERKStepStaleRhs, WithoutTheWorkaroundTheAdapterRefusesAPostStep) {
  WaveGrid grid(16, 1.0, 0.0, false);
  grid.hook = [](double, double, std::span<const double>, std::span<double>) {};
  auto integ = make_arkode_erk("ARKODE_VERNER_8_5_6", 0.5, SolverOptions{}, false);
  EXPECT_FALSE(integ->properties().post_step_hook);
  std::vector<double> y0(grid.size());
  grid.initial_state(y0);
  EXPECT_THROW(integ->init(grid, 0.0, y0), std::logic_error);
}
