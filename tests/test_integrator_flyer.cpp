// Issue 4 end to end: every registered integrator runs the flyer scene (coarse: spacing 1 mm)
// with FD and SPH, with and without FCT, lands exactly on the output times, and agrees with
// the other integrators of its order within the error level of the scheme. Explicit methods of order <= 2
// other than the leapfrog have no stability on the imaginary axis (|R(iy)| > 1, e.g.
// 1 + y^4/4 for two-stage RK2), so on these non-dissipative semi-discretisations they may
// blow up; the run must then stop with a numerical failure (exit status 3), never complete
// with garbage. CVODE has no post-step hook, which separable contact and FCT need: it is
// refused with a clear input error, and runs the bonded variant instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/errors.hpp"
#include "core/run.hpp"
#include "studies/catalogue.hpp"

using namespace fctlab;

namespace {

const std::string kScene = std::string(FCTLAB_SOURCE_DIR) + "/studies/scenes/flyer_impact.yaml";

struct Case {
  std::string discretisation;
  bool fct;
};

std::vector<std::string> sets_for(const Case& c, const std::string& integrator) {
  std::vector<std::string> s = {"method.spacing=1e-3", "output.times=[4e-6, 8e-6]", "end_time=8e-6",
                                "method.discretisation=" + c.discretisation,
                                "method.integrator.name=" + integrator};
  if (c.fct) s.push_back("method.stabilisation=fct");
  return s;
}

}  // namespace

TEST(EveryIntegratorOnTheFlyer, LandsOnTheOutputTimesAndAgreesWithItsOrder) {
  register_everything();
  const std::vector<Case> cases = {{"fd", false}, {"fd", true}, {"sph", false}, {"sph", true}};
  // velocity L1 at 8 us by (case, order), for the agreement check
  std::map<std::pair<int, int>, std::vector<std::pair<std::string, double>>> by_order;
  for (const std::string& name : integrators().names()) {
    const auto props = make_integrator(name, 0.5)->properties();
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const Case& c = cases[k];
      const std::string what = name + " on " + c.discretisation + (c.fct ? " + fct" : "");
      std::vector<std::string> sets = sets_for(c, name);
      if (!props.post_step_hook) {
        // Refused: separable contact (and FCT) need the post-step hook.
        EXPECT_THROW(build_simulation(read_scene_file(kScene, sets)), InputError) << what;
        if (c.fct) continue;
        sets.push_back("interfaces=bonded");  // no post-step needed: runs
      }
      Simulation sim = build_simulation(read_scene_file(kScene, sets));
      RunResult r = run_simulation(sim, RunOptions{"", true});
      const bool may_blow_up = props.is_explicit && props.order <= 2 && name != "leapfrog";
      // Every implicit table converges: the FD contact status is decided at step boundaries
      // (fd/contact.hpp), so Newton's perturbed states no longer flip it (before that, 7 DIRK
      // tables failed to converge on the first step here).
      if (may_blow_up && r.status == "failed") {
        EXPECT_EQ(r.exit_status, kExitNumerical) << what << ": " << r.status;
        continue;
      }
      EXPECT_EQ(r.status, "completed") << what << ": " << r.message;
      if (r.status != "completed") continue;
      EXPECT_EQ(r.summary["reached_time"].get<double>(), 8e-6) << what;
      EXPECT_EQ(r.errors.size(), 4u) << what;
      if (r.errors.size() != 4u) continue;
      EXPECT_EQ(r.errors[0].time, 4e-6);
      EXPECT_EQ(r.errors[2].time, 8e-6);
      if (props.post_step_hook && !may_blow_up && c.fct)
        by_order[{static_cast<int>(k), props.order}].push_back({name, r.errors[2].L1});
    }
  }
  // With FCT, integrators of the same order agree within the error level: each within 25 % of
  // the median of its order group (the error is the limiter's smearing, common to all). Without
  // stabilisation they need not: the ringing that survives depends on how much each method damps
  // the grid-scale modes (third-order RK like y^4/24, fourth-order ones hardly, L-stable SDIRKs
  // strongly), so those L1 spread by about 40 % (measured; see README).
  for (auto& [key, group] : by_order) {
    std::vector<double> l1;
    for (const auto& g : group) l1.push_back(g.second);
    std::nth_element(l1.begin(), l1.begin() + l1.size() / 2, l1.end());
    const double median = l1[l1.size() / 2];
    for (const auto& [name, value] : group) {
      EXPECT_NEAR(value, median, 0.25 * median)
          << name << " on case " << key.first << " (order " << key.second << ")";
    }
  }
}

namespace {
/// f(name) for every registered implicit integrator with a post-step hook (the ones that can
/// run FCT and separable contact); returns how many.
template <class F>
int for_each_implicit_integrator(F f) {
  register_everything();
  int implicit = 0;
  for (const std::string& name : integrators().names()) {
    const auto props = make_integrator(name, 0.5)->properties();
    if (props.is_explicit || !props.post_step_hook) continue;
    ++implicit;
    f(name);
  }
  return implicit;
}
}  // namespace

TEST(EveryIntegratorOnTheFlyer, ImplicitTablesRunFvSemiDiscreteWithFctThroughTheSeparation) {
  // The flyer separates at about 6.8 us; the FV contact status is decided at step boundaries
  // in the semi-discrete form too (fd/fv_godunov.hpp), so Newton's perturbed stage states no
  // longer flip it (before that, every DIRK table failed to converge there with FCT).
  const int implicit = for_each_implicit_integrator([](const std::string& name) {
    std::vector<std::string> sets = {"method.spacing=1e-3", "output.times=[4e-6, 9e-6]",
                                     "end_time=9e-6", "method.discretisation=fv",
                                     "method.fv.time=semi_discrete", "method.stabilisation=fct",
                                     "method.integrator.name=" + name};
    Simulation sim = build_simulation(read_scene_file(kScene, sets));
    RunResult r = run_simulation(sim, RunOptions{"", true});
    EXPECT_EQ(r.status, "completed") << name << ": " << r.message;
  });
  EXPECT_GE(implicit, 10);
}

TEST(EveryIntegratorOnTheFlyer, ImplicitTablesRunFvSemiDiscreteThroughAGapClosingInTheFirstStep) {
  // A flyer 1e-9 m from its target meets it within the first step. The FV semi-discrete
  // form decided its contacts on each stage state until the first step ended, so that Newton's
  // perturbed states switched the contact: every ARKODE DIRK table failed to converge
  // (ARK_CONV_FAILURE, status 3; outside sweep 7; with and without FCT, which the semi-discrete
  // form needs here for these tables: unfiltered, its limited reconstruction fails SDIRK_2_1_2's
  // Newton iteration on the touching scene too). The status is now decided on the initial
  // state too (fd/fv_godunov.cpp, initial_state); the errors are those of the touching scene.
  const int implicit = for_each_implicit_integrator([](const std::string& name) {
    const auto l1 = [&](const std::string& gap_sets) {
      std::vector<std::string> sets = {"method.spacing=1e-3", "output.times=[4e-6]",
                                       "end_time=4e-6", "method.discretisation=fv",
                                       "method.fv.time=semi_discrete", "method.stabilisation=fct",
                                       "method.integrator.name=" + name};
      if (!gap_sets.empty()) sets.push_back(gap_sets);
      Simulation sim = build_simulation(read_scene_file(kScene, sets));
      RunResult r = run_simulation(sim, RunOptions{"", true});
      EXPECT_EQ(r.status, "completed") << name << " " << gap_sets << ": " << r.message;
      return r.errors.empty() ? INFINITY : r.errors[0].L1;  // velocity, m/s
    };
    const double touching = l1("");  // (the gap moves the impact by 2e-11 s, 1e-3 of a step:
                                     // 10 % + 0.05 m/s, 0.2 % of the 25 m/s jump, is margin)
    EXPECT_LT(l1("bodies.0={name: flyer, material: steel, from: -0.020000001, to: -1e-9, "
                 "velocity: 50}"),
              1.1 * touching + 0.05)
        << name;
  });
  EXPECT_GE(implicit, 10);
}

TEST(EveryIntegratorOnTheFlyer, PetscImplicitTypesRunABarDrivenFromRest) {
  // A copper bar at rest whose left end is driven at V from t = 0. PETSc's Newton-Krylov
  // (-snes_mf) on the unscaled state, stresses of 1e9 Pa beside velocities and positions,
  // failed in the first step (DIVERGED_NONLINEAR_SOLVE) under -ts_type cn and beuler at V =
  // 10 and 100 m/s on FD, though not at 30 (outside sweep 7); the implicit types now solve for
  // the scaled state (core/integrators_petsc.cpp, set_scaling). Their errors against the exact
  // solution are those of ssprk3's within a factor (the implicit steps damp the front).
  register_everything();
  const std::string scene = R"(scene: driven
materials:
  copper: {model: linear_elastic, density: 8930, bulk_modulus: 137e9, shear_modulus: 46e9}
bodies:
  - {name: bar, material: copper, from: 0, to: 0.01}
boundaries: {left: {velocity: 10}, right: free}
end_time: 2e-6
method: {spacing: 1e-4, stabilisation: none, fv: {time: semi_discrete}}
)";
  const auto l1 = [&](const std::vector<std::string>& sets) {
    Simulation sim = build_simulation(read_scene(load_scene_string(scene, "driven.yaml", sets)));
    RunResult r = run_simulation(sim, RunOptions{"", true});
    EXPECT_EQ(r.status, "completed") << sets[0] << " " << sets[1] << " " << sets[2] << ": "
                                     << r.message;
    return r.errors.empty() ? INFINITY : r.errors[0].L1;  // velocity, m/s
  };
  for (const std::string d : {"fd", "fv", "sph"}) {
    for (const std::string v : {"10", "100"}) {
      const std::string disc = "method.discretisation=" + d, drive = "boundaries.left.velocity=" + v;
      const double reference = l1({disc, drive, "method.integrator={name: ssprk3, cfl: 0.4}"});
      for (const std::string type : {"cn", "beuler"}) {
        EXPECT_LT(l1({disc, drive,
                      "method.integrator={name: petsc, options: '-ts_type " + type + "', cfl: 0.4}"}),
                  4.0 * reference)
            << d << " V = " << v << " " << type;
      }
    }
  }
  // A solve that fails before any step is accepted says so; it read "step 1, last dt = 0"
  // (TSSolve ran the post-step on the failed step too, which counted it as taken).
  Simulation sim = build_simulation(read_scene(load_scene_string(
      scene, "driven.yaml",
      {"method.discretisation=fd",
       "method.integrator={name: petsc, options: '-ts_type cn -snes_max_it 1', cfl: 0.4}"})));
  RunResult r = run_simulation(sim, RunOptions{"", true});
  EXPECT_NE(r.status, "completed");
  EXPECT_NE(r.message.find("in its first step, dt = "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("DIVERGED_NONLINEAR_SOLVE"), std::string::npos) << r.message;
  EXPECT_EQ(r.stats.steps, 0) << r.message;
  EXPECT_EQ(r.exit_status, 3);
}

TEST(AdaptiveSteps, LandOnAnImpactAfterFreeFlightInsteadOfSteppingThroughIt) {
  // A flyer 1 mm in front of its target at 40 m/s meets it at 25 us. In free flight the
  // right-hand side is zero away from the faces, so the error estimate is zero and an adaptive
  // step grows without bound: adaptive PETSc RK and ARKODE's DIRK tables took the flyer
  // through the target in 4-5 steps (velocity L1 26 m/s at 28 us against 1.4 at fixed steps,
  // status 0; an outside sweep, 2026-12-18). core/integrator.hpp, AdaptiveStepCap: steps end at
  // the contact's closing (within one stable step) and the next is one stable step.
  register_everything();
  const std::string scene = R"(scene: gap
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: flyer,  material: steel, from: -0.011, to: -0.001, velocity: 40}
  - {name: target, material: steel, from: 0.0,    to: 0.02}
interfaces: separable
end_time: 28e-6
method: {spacing: 5e-4, integrator: {name: leapfrog, cfl: 0.5}}
)";
  const auto l1 = [&](const std::vector<std::string>& sets) {
    Simulation sim = build_simulation(read_scene(load_scene_string(scene, "gap.yaml", sets)));
    RunResult r = run_simulation(sim, RunOptions{"", true});
    EXPECT_EQ(r.status, "completed") << sets.back() << ": " << r.message;
    return r.errors.empty() ? INFINITY : r.errors[0].L1;  // velocity at 28 us, m/s
  };
  for (const std::string d : {"fd", "sph", "fv"}) {
    std::vector<std::string> base = {"method.discretisation=" + d};
    if (d == "fv") base.push_back("method.fv.time=semi_discrete");
    std::vector<std::string> fixed = base;
    fixed.push_back("method.integrator.name=" + std::string(d == "fv" ? "ssprk3" : "leapfrog"));
    const double reference = l1(fixed);
    EXPECT_LT(reference, 6.0) << d;  // m/s, of the 20 m/s pulse; the missed impact read 26
    for (const std::string integ :
         {"{name: petsc, options: '-ts_type rk -ts_rk_type 5dp', adaptive: true}",
          "{name: ARKODE_KVAERNO_4_2_3, adaptive: true}",
          "{name: ARKODE_DORMAND_PRINCE_7_4_5, adaptive: true}"}) {
      std::vector<std::string> sets = base;
      sets.push_back("method.integrator=" + integ);
      EXPECT_LT(l1(sets), 1.5 * reference) << d << " " << integ;
    }
  }
}
