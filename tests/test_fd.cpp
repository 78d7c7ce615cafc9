// The staggered-grid Lagrangian FD solver (fd/): grid numbering and masses, the operator and its
// kick/drift parts, exactness of the leapfrog at Courant number 1, contact at separable
// interfaces, end conditions, bonded interfaces, the viscosity and FCT stabilisations, the
// required accuracy on the paper's flyer scene (issue 3), conservation, parameter errors, and
// the collapsed/inverted-cell failure of the run loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <new>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "core/diagnostics.hpp"
#include "core/discretisation.hpp"
#include "core/errors.hpp"
#include "core/exact.hpp"
#include "core/integrator.hpp"
#include "core/run.hpp"
#include "core/scene.hpp"
#include "core/simd.hpp"
#include "fd/register.hpp"
#include "fd/staggered_fd.hpp"

using namespace fctlab;

namespace {

// The paper's problem (studies/scenes/flyer_impact.yaml) on the FD solver.
const char* kFlyer = R"(scene: flyer_impact
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: flyer,  material: steel, from: -0.02, to: 0.0,  velocity: 50}
  - {name: target, material: steel, from: 0.0,   to: 0.10}
boundaries: {left: free, right: free}
interfaces: separable
end_time: 40e-6
output:
  times: [10e-6, 28e-6]
method:
  discretisation: fd
  spacing: 1.25e-4
  integrator: {name: leapfrog, cfl: 0.5}
  stabilisation: none
)";

constexpr double kImpact = 50.0;  // m/s
constexpr double kRho = 7800.0;   // kg/m^3
const double kM = 222.5e9 + 4.0 * 85.3e9 / 3.0;  // Pa
const double kC = std::sqrt(kM / kRho);          // 6565.6 m/s
const double kZ = kRho * kC;                     // Pa s/m
const double kSpacing = 1.25e-4;                 // m

/// A scene built on the FD solver, with its integrator and exact solution.
struct FdRun {
  SceneFile file;
  std::unique_ptr<Discretisation> d;
  fd::StaggeredFd* fd = nullptr;
  std::unique_ptr<Integrator> integ;
  std::vector<double> y0;

  explicit FdRun(const std::vector<std::string>& sets, const std::string& text = kFlyer)
      : file(read_scene(load_scene_string(text, "test_fd.yaml", sets))) {
    register_fd();
    d = discretisations().at(file.scene.method.discretisation, "test").make(file.scene,
                                                                          file.method);
    file.finish();
    fd = dynamic_cast<fd::StaggeredFd*>(d.get());
    y0.resize(d->size());
    d->initial_state(y0);
    integ = make_integrator(file.scene.method.integrator.name, file.scene.method.integrator.cfl);
    integ->init(*d, 0.0, y0);
  }
  void advance(double t) { integ->advance_to(t, nullptr); }
  std::span<const double> y() const { return integ->state(); }
  std::vector<ProfilePoint> profile() const { return d->profile(y()); }
  FieldError error(Field f, double t) const {
    const ExactSolution exact(file.scene);
    return measure_error(profile(), exact, f, t, file.scene.method.spacing);
  }
  /// Momentum of the nodes of body b, Pa s.
  double body_momentum(int b) const {
    const fd::BodyGrid& g = fd->grid().bodies[b];
    const std::size_t nn = fd->grid().nodes();
    double p = 0;
    for (std::size_t i = g.node_begin; i < g.node_end; ++i) {
      p += fd->grid().node_mass[i] * y()[nn + i];
    }
    return p;
  }
  double max_abs_velocity() const {
    const std::size_t nn = fd->grid().nodes();
    double m = 0;
    for (std::size_t i = 0; i < nn; ++i) m = std::max(m, std::abs(y()[nn + i]));
    return std::isfinite(m) ? m : std::numeric_limits<double>::infinity();
  }
};

std::string fmt_err(const char* what, double t, const FieldError& e, double scale) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-28s t = %4.0f us: L1 = %.4f %%, overshoot = %.4f %%, "
                "undershoot = %.4f %%, 10-90 width = %.1f spacings",
                what, t * 1e6, 100 * e.L1 / scale, 100 * e.overshoot, 100 * e.undershoot,
                e.front_width);
  return buf;
}

}  // namespace

// --------------------------------------------------------------------------------------------
// Grid and state layout

TEST(FdGrid, SeparableBodiesHaveTheirOwnEndNodes) {
  FdRun r({});
  const fd::StaggeredGrid& g = r.fd->grid();
  // n_b = round(length / spacing): 160 + 800 cells; 161 + 801 nodes (two at the interface).
  ASSERT_EQ(g.cells(), 960u);
  ASSERT_EQ(g.nodes(), 962u);
  EXPECT_EQ(r.d->size(), 2 * 962u + 960u);
  const auto f = r.d->fields();
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].name, "position");
  EXPECT_EQ(f[1].name, "velocity");
  EXPECT_EQ(f[2].name, "stress");
  EXPECT_EQ(f[1].offset, 962u);
  EXPECT_EQ(f[2].offset, 2 * 962u);
  EXPECT_EQ(f[2].size, 960u);
  const FieldRange k = r.d->kick_range();
  EXPECT_EQ(k.offset, f[1].offset);
  EXPECT_EQ(k.size, f[1].size);
  // Lumped masses: interior rho dX, every body end half of it, total = rho * length.
  const double m = kRho * kSpacing;
  EXPECT_NEAR(g.node_mass[0], 0.5 * m, 1e-12 * m);
  EXPECT_NEAR(g.node_mass[1], m, 1e-12 * m);
  EXPECT_NEAR(g.node_mass[160], 0.5 * m, 1e-12 * m);  // flyer's right end
  EXPECT_NEAR(g.node_mass[161], 0.5 * m, 1e-12 * m);  // target's left end
  EXPECT_NEAR(g.node_mass[961], 0.5 * m, 1e-12 * m);
  EXPECT_NEAR(r.d->totals(r.y0).mass, kRho * 0.12, 1e-12 * kRho * 0.12);
  ASSERT_EQ(g.contacts.size(), 1u);
  EXPECT_EQ(g.contacts[0].left_node, 160u);
  EXPECT_EQ(g.contacts[0].right_node, 161u);
  EXPECT_EQ(g.chains.size(), 2u);  // separable bodies are separate FCT chains
  EXPECT_EQ(g.node_X[160], 0.0);   // touching bodies touch exactly
  EXPECT_EQ(g.node_X[161], 0.0);
}

TEST(FdGrid, BondedBodiesShareANodeAndOneChain) {
  FdRun r({"interfaces=bonded"});
  const fd::StaggeredGrid& g = r.fd->grid();
  EXPECT_EQ(g.cells(), 960u);
  EXPECT_EQ(g.nodes(), 961u);
  EXPECT_TRUE(g.contacts.empty());
  ASSERT_EQ(g.chains.size(), 1u);
  EXPECT_EQ(g.chains[0].node_end - g.chains[0].node_begin, 961u);
  EXPECT_NEAR(g.node_mass[160], kRho * kSpacing, 1e-12);  // mass from both sides
  // The shared node starts with the momentum of its two half cells: (50 + 0) / 2.
  EXPECT_DOUBLE_EQ(r.y0[961 + 160], 25.0);
  EXPECT_DOUBLE_EQ(r.y0[961 + 159], 50.0);
  EXPECT_DOUBLE_EQ(r.y0[961 + 161], 0.0);
}

TEST(FdGrid, CellCountIsRoundedLengthOverSpacing) {
  // 0.0201 / 1.25e-4 = 160.8 -> 161 cells of 0.0201 / 161 m.
  FdRun r({"bodies.0.from=-0.0201"});
  EXPECT_EQ(r.fd->grid().bodies[0].cells(), 161u);
  EXPECT_DOUBLE_EQ(r.fd->grid().bodies[0].dX, 0.0201 / 161);
  EXPECT_DOUBLE_EQ(r.fd->grid().node_X[0], -0.0201);
}

TEST(FdGrid, HeldEndsAreLeftOutOfTheFctVelocityChain) {
  FdRun r({"boundaries.left=fixed", "boundaries.right={velocity: 3}", "interfaces=bonded",
         "method.stabilisation=fct"});
  const fd::StaggeredGrid& g = r.fd->grid();
  ASSERT_EQ(g.held.size(), 2u);
  EXPECT_EQ(g.held[0].node, 0u);
  EXPECT_EQ(g.held[1].node, g.nodes() - 1);
  EXPECT_DOUBLE_EQ(g.held[1].velocity, 3.0);
  ASSERT_EQ(g.chains.size(), 1u);
  EXPECT_EQ(g.chains[0].node_begin, 1u);
  EXPECT_EQ(g.chains[0].node_end, g.nodes() - 1);
  EXPECT_EQ(g.chains[0].cell_end - g.chains[0].cell_begin, g.cells());
  EXPECT_DOUBLE_EQ(r.y0[g.nodes() + 0], 0.0);
  EXPECT_DOUBLE_EQ(r.y0[g.nodes() + g.nodes() - 1], 3.0);
}

// --------------------------------------------------------------------------------------------
// Operator

TEST(FdOperator, KickAndDriftPartsAreTheFullRightHandSide) {
  for (const char* stab : {"none", "viscosity"}) {
    FdRun r({std::string("method.stabilisation=") + stab});
    r.advance(3e-6);  // a state with waves, compression and expansion
    std::vector<double> y(r.y().begin(), r.y().end());
    const std::size_t n = y.size(), nn = r.fd->grid().nodes();
    std::vector<double> full(n, 0.0), kick(n, -1.0), drift(n, -1.0);
    r.d->rhs(0.0, y, full);
    r.d->rhs_part(0.0, y, kick, Discretisation::Part::kick);
    r.d->rhs_part(0.0, y, drift, Discretisation::Part::drift);
    for (std::size_t i = 0; i < n; ++i) {
      const bool is_v = i >= nn && i < 2 * nn;
      EXPECT_EQ(is_v ? kick[i] : drift[i], full[i]) << stab << " entry " << i;
    }
    // The kick leaves the x and sigma blocks alone and the drift the v block (no extra work).
    EXPECT_EQ(kick[0], -1.0);
    EXPECT_EQ(kick[n - 1], -1.0);
    EXPECT_EQ(drift[nn], -1.0);
  }
}

TEST(FdOperator, LeapfrogStepCostsOneRightHandSide) {
  FdRun r({});
  r.advance(1e-6);
  const long steps = r.integ->stats().steps;
  EXPECT_GT(steps, 10);
  EXPECT_EQ(r.d->stats().rhs_evals, steps);  // kick + drift = one evaluation
}

TEST(FdOperator, StableStepIsCourantOneWithoutViscosity) {
  FdRun r({});
  EXPECT_DOUBLE_EQ(r.d->max_stable_dt(r.y0), kSpacing / kC);
  EXPECT_TRUE(r.d->needs_post_step());  // contact enforcement at the separable interface
  FdRun bonded({"interfaces=bonded"});
  EXPECT_FALSE(bonded.d->needs_post_step());  // nothing to correct
}

TEST(FdOperator, ViscousStepLimit) {
  // At t = 0 the cell next to the impact compresses with dv = -25 m/s, so
  // dt = dX / (b + sqrt(b^2 + c^2)), b = c_L c + 2 c_Q^2 |dv| (fd/viscosity.hpp).
  FdRun r({"method.stabilisation=viscosity"});
  const double b = 0.3 * kC + 2 * 1.5 * 1.5 * 25.0;
  EXPECT_NEAR(r.d->max_stable_dt(r.y0), kSpacing / (b + std::sqrt(b * b + kC * kC)),
              1e-12 * kSpacing / kC);
  // Stable at the full limit (cfl 1): no ringing, bounded.
  FdRun full({"method.stabilisation=viscosity", "method.integrator.cfl=1"});
  full.advance(28e-6);
  const FieldError e = full.error(Field::velocity, 28e-6);
  EXPECT_LT(e.overshoot, 1e-3);
  EXPECT_LT(e.undershoot, 1e-3);
}

TEST(FdOperator, VectorisedViscousStepLimitIsTheScalarMinimumBitwise) {
  // max_stable_dt (partial minima over the cell runs, the branch-free stable_dt) against the
  // sequential loop of the branching formula: dt = dX / c for dv >= 0 or NaN, else
  // dX / (b + sqrt(b^2 + c^2)). Random states, compressing and expanding cells mixed, on grids
  // of several topologies (bonded, separable, two materials) and cell counts that are not
  // multiples of the lane count; also NaN velocities (skipped by both) and an expanding state.
  struct Case {
    std::vector<std::string> sets;
    fd::VnrViscosity visc;  // the coefficients the case sets (c_L, c_Q)
  };
  const std::vector<Case> cases = {
      {{"method.stabilisation=[viscosity]"}, {}},
      {{"method.stabilisation=[viscosity]", "interfaces=bonded"}, {}},
      {{"method.stabilisation=[viscosity]",
        "materials.al={model: linear_elastic, density: 2700, bulk_modulus: 76e9, "
        "shear_modulus: 26e9}",
        "bodies.1.material=al", "method.spacing=3.7e-5"},
       {}},
      {{"method.stabilisation=[viscosity]", "method.viscosity.alpha=0",
        "method.viscosity.beta=4"},
       {0.0, 4.0}},
  };
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> jump(-60.0, 40.0), stretch(0.9, 1.1);
  for (const auto& [sets, visc] : cases) {
    FdRun r(sets);
    const fd::StaggeredGrid& g = r.fd->grid();
    const std::size_t nn = g.nodes(), nc = g.cells();
    for (int trial = 0; trial < 4; ++trial) {
      std::vector<double> y = r.y0;
      for (std::size_t i = 1; i < nn; ++i) {
        y[i] = y[i - 1] + (r.y0[i] - r.y0[i - 1]) * stretch(gen);  // keeps each body's order
        y[nn + i] = y[nn + i - 1] + jump(gen);
      }
      if (trial == 1) y[nn + nn / 3] = std::numeric_limits<double>::quiet_NaN();
      if (trial == 2) {
        for (std::size_t i = 0; i < nn; ++i) y[nn + i] = static_cast<double>(i);  // expanding
      }
      double expected = g.courant_one_dt();
      for (std::size_t j = 0; j < nc; ++j) {
        const std::size_t i = g.left_node[j];
        const double dX = g.cell_dX[j], c = g.cell_c[j], dv = y[nn + i + 1] - y[nn + i];
        double dt = dX / c;
        if (dv < 0) {
          const double b = dX / (y[i + 1] - y[i]) *
                           (visc.linear * c + 2.0 * visc.quadratic * visc.quadratic * (-dv));
          dt = dX / (b + std::sqrt(b * b + c * c));
        }
        expected = std::min(expected, dt);
      }
      simd::for_each_isa([&](simd::Isa isa) {  // every vector width (core/simd.hpp)
        const double got = r.d->max_stable_dt(y);
        EXPECT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(expected))
            << testing::PrintToString(sets) << " trial " << trial << " " << simd::isa_name(isa)
            << ": " << got << " vs " << expected;
        if (trial == 2) {
          EXPECT_EQ(got, g.courant_one_dt());
        }
      });
    }
  }
}

// --------------------------------------------------------------------------------------------
// Exactness at Courant number 1 (DESIGN.md, Facts)

namespace {

/// Runs `steps` leapfrog steps at Courant 1 and compares with the exact solution: the state of
/// the symplectic-Euler leapfrog at t_n holds sigma(t_n) and x(t_n) but v(t_n - dt/2) (the kick
/// v^{n+1} = v^n + dt a(sigma^n) is centred at t_n), so each node is compared with the exact mean
/// over its half cells at t_n - dt/2 and each cell with the exact mean over the cell at t_n.
/// Returns the largest velocity error (m/s), stress error (Pa), position error (m).
struct ExactnessErrors {
  double v = 0, s = 0, x = 0;
};
ExactnessErrors courant_one_errors(FdRun& r, int steps) {
  const double dt = r.d->max_stable_dt(r.y0);
  const double t = steps * dt;
  r.advance(t);
  EXPECT_EQ(r.integ->stats().steps, steps);
  const ExactSolution exact(r.file.scene);
  ExactnessErrors e;
  for (const ProfilePoint& p : r.profile()) {
    if (std::isfinite(p.velocity)) {
      e.v = std::max(e.v, std::abs(p.velocity -
                                   exact.average(Field::velocity, p.lo, p.hi, t - 0.5 * dt)));
      // A node at a body end shares X with the next body's end node: ask the exact solution
      // for the point 1e-10 m inside the node's own body and take the 1e-10 m back (the error
      // of that, 1e-10 m x strain, is < 4e-13 m).
      const double inward = 1e-10 * ((0.5 * (p.lo + p.hi) > p.X) ? 1.0 : -1.0);
      e.x = std::max(e.x, std::abs(p.x - (exact.position(p.X + inward, t) - inward)));
    }
    if (std::isfinite(p.stress)) {
      e.s = std::max(e.s, std::abs(p.stress - exact.average(Field::stress, p.lo, p.hi, t)));
    }
  }
  return e;
}

}  // namespace

TEST(FdExactness, LeapfrogAtCourantOneIsExactThroughImpactReflectionAndSeparation) {
  // 2000 steps = 38 us: the impact, the release from the flyer's free end (3 us) that stops the
  // flyer (6.1 us), the reflection at the target's free end (15.2 us) and the tension pulse that
  // opens the contact when it returns (30.5 us). Every node and every cell is exact, the
  // initial jump included. Tolerances: round-off accumulated over 2000 steps (c dt / dX = 1
  // only to a few ulps), 1e-8 of the impact velocity / of the stress Z * 25 m/s.
  FdRun r({"method.integrator.cfl=1"});
  const ExactnessErrors e = courant_one_errors(r, 2000);
  EXPECT_LT(e.v, 1e-8 * kImpact);
  EXPECT_LT(e.s, 1e-8 * kZ * 25.0);
  EXPECT_LT(e.x, 1e-12);  // m
  const double t = 2000 * kSpacing / kC;
  const ExactSolution exact(r.file.scene);
  EXPECT_GT(exact.gap(0, t), 3e-4);                       // the contact opened ...
  EXPECT_NEAR(r.fd->gap(0, r.y()), exact.gap(0, t), 1e-12);  // ... by exactly the right gap
}

TEST(FdLeapfrog, RegularOutputTimesLeaveTheResultAsItIs) {
  // A steel bar at 10 m/s against a fixed end, no stabilisation (from a sweep of unseen
  // scenes): its velocity error at 20 us with no output before, and with an output every
  // 0.7 us (15.3 Courant steps at Courant 0.6). Each output time used to cut a shorter
  // landing step into the run, kicked as if it were whole: at Courant 0.5 the energy rose
  // 11 % and the error 3.4x, at 0.6 the run grew unstable (status 3). Now both runs agree to
  // a few per cent (measured 0.4 % and 5 %).
  const char* bar = R"(materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: bar, material: steel, from: 0.0, to: 0.05, velocity: 10}
boundaries: {left: free, right: fixed}
end_time: 20e-6
method: {discretisation: fd, spacing: 5e-4, integrator: {name: leapfrog}}
)";
  const double t_end = 20e-6;  // s
  for (const char* cfl : {"0.5", "0.6"}) {
    FdRun once({std::string("method.integrator.cfl=") + cfl}, bar);
    once.advance(t_end);
    FdRun often({std::string("method.integrator.cfl=") + cfl}, bar);
    for (int k = 1; 0.7e-6 * k < t_end; ++k) often.advance(0.7e-6 * k);
    often.advance(t_end);
    const double e1 = once.error(Field::velocity, t_end).L1;
    const double e2 = often.error(Field::velocity, t_end).L1;
    EXPECT_GT(e1, 0.01) << cfl;  // m/s: the leapfrog's own error, for scale
    EXPECT_LT(std::abs(e2 / e1 - 1.0), 0.1) << "Courant " << cfl << ": " << e2 << " against "
                                             << e1 << " m/s";
  }
}

TEST(FdExactness, BondedBodiesAtCourantOneAreExact) {
  // Bonded: the interface carries the tension too, the flyer is pulled along (no separation).
  FdRun r({"method.integrator.cfl=1", "interfaces=bonded"});
  const ExactnessErrors e = courant_one_errors(r, 2000);
  EXPECT_LT(e.v, 1e-8 * kImpact);
  EXPECT_LT(e.s, 1e-8 * kZ * 25.0);
  EXPECT_LT(e.x, 1e-12);
}

TEST(FdExactness, HeldEndsAtCourantOneAreExact) {
  // A bar at rest driven at 10 m/s on the left, fixed on the right: the compression wave
  // -Z * 10 reflects from the fixed end with doubled stress and returns (1000 steps = 2.5
  // transits). The held velocity end and the fixed end are exact, and the boundary impulse
  // equals the exact momentum change.
  const char* bar = R"(materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: bar, material: steel, from: 0.0, to: 0.05}
boundaries: {left: {velocity: 10}, right: fixed}
end_time: 40e-6
method: {discretisation: fd, spacing: 1.25e-4, integrator: {name: leapfrog, cfl: 1}}
)";
  FdRun r({}, bar);
  const ExactnessErrors e = courant_one_errors(r, 1000);
  EXPECT_LT(e.v, 1e-8 * 10.0);
  EXPECT_LT(e.s, 1e-8 * kZ * 10.0);
  EXPECT_LT(e.x, 1e-12);
  const double dt = kSpacing / kC, t = 1000 * dt;
  const ExactSolution exact(r.file.scene);
  // The discrete momentum holds v(t - dt/2): it is the exact momentum at that time.
  const double p_exact = exact.momentum(t - 0.5 * dt);
  const double p = r.d->totals(r.y()).momentum, p0 = r.d->totals(r.y0).momentum;
  EXPECT_NEAR(p, p_exact, 1e-9 * std::abs(p_exact));
  // The ends delivered momentum, and boundary_impulse() accounts for all of it (p0 is the
  // driven end node's m V, held from the start).
  EXPECT_GT(std::abs(p - p0), 10 * std::abs(p0));
  EXPECT_NEAR(r.d->boundary_impulse(), p - p0, 1e-12 * std::abs(p - p0));
}

// --------------------------------------------------------------------------------------------
// Contact at separable interfaces

TEST(FdContact, TouchingBodiesImpactAtTimeZero) {
  FdRun r({});
  const std::size_t nn = r.fd->grid().nodes();
  // The two interface nodes start as one node with the momentum-averaged velocity.
  EXPECT_DOUBLE_EQ(r.y0[nn + 160], 25.0);
  EXPECT_DOUBLE_EQ(r.y0[nn + 161], 25.0);
  EXPECT_DOUBLE_EQ(r.y0[nn + 159], 50.0);
  EXPECT_DOUBLE_EQ(r.y0[nn + 162], 0.0);
  EXPECT_NEAR(r.d->totals(r.y0).momentum, kRho * 0.02 * kImpact, 1e-12 * kRho * 0.02 * kImpact);
}

TEST(FdContact, FlyerEndsAtRestAndSeparatesWhenThePulseReturns) {
  // Courant 0.5 (not exact): the release wave stops the flyer at 6.1 us; the interface then
  // carries no stress and stays closed (gap ~ 0) until the tension pulse reflected from the
  // target's free end returns at 30.5 us, which throws the target's face off at 50 m/s for
  // 6.1 us: gap 3.05e-4 m (exact). Tolerances: the flyer keeps < 0.5 % of the initial momentum
  // (what the ringing of the release front leaves in it); the gap within 2 % of exact.
  for (const char* stab : {"none", "fct"}) {
    FdRun r({std::string("method.stabilisation=") + stab});
    const ExactSolution exact(r.file.scene);
    const double p0 = r.d->totals(r.y0).momentum;
    r.advance(28e-6);
    EXPECT_LT(std::abs(r.body_momentum(0)), 5e-3 * p0) << stab;
    EXPECT_LT(r.fd->gap(0, r.y()), 0.02 * 3.046e-4) << stab;  // still (nearly) closed
    const double p28 = r.body_momentum(0), gap28 = r.fd->gap(0, r.y());
    r.advance(40e-6);
    std::printf("fd, %-4s flyer momentum / initial: %.2e (28 us), %.2e (40 us); gap %.3e m "
                "(28 us), %.4e m (40 us, exact %.4e m)\n",
                stab, p28 / p0, r.body_momentum(0) / p0, gap28, r.fd->gap(0, r.y()),
                exact.gap(0, 40e-6));
    EXPECT_LT(std::abs(r.body_momentum(0)), 5e-3 * p0) << stab;
    EXPECT_NEAR(r.fd->gap(0, r.y()), exact.gap(0, 40e-6), 0.02 * exact.gap(0, 40e-6)) << stab;
    EXPECT_NEAR(r.d->totals(r.y()).momentum, p0, 1e-12 * p0) << stab;
  }
}

// A second material (aluminium-like), for bars of two materials.
const char* const kSoftMaterial =
    "materials.soft={model: linear_elastic, density: 2700, bulk_modulus: 70e9, shear_modulus: 26e9}";

// The drift against the cell formula d sigma_j/dt = (M/dX)_j (v_{j+1} - v_j) and dx/dt = v,
// bitwise, where the runs' one M/dX per run (build_gather) must follow the cells' values:
// bonded bodies of two materials and two spacings, and separable ones.
TEST(FdOperator, DriftIsTheCellFormulaBitwiseOverMaterialsAndSpacings) {
  const std::vector<std::vector<std::string>> cases = {
      {kSoftMaterial, "bodies.1.material=soft", "interfaces=bonded", "bodies.0.from=-0.0187"},
      {kSoftMaterial, "bodies.0.material=soft", "bodies.0.from=-0.0187"},
      {"interfaces=bonded"},
  };
  for (const auto& sets : cases) {
    FdRun r(sets);
    const fd::StaggeredGrid& g = r.fd->grid();
    const std::size_t nn = g.nodes(), nc = g.cells();
    std::vector<double> y = r.y0;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> dv(-30.0, 30.0);
    for (std::size_t i = 0; i < nn; ++i) y[nn + i] += dv(rng);
    // The grid has cells of more than one M/dX (else the case tests nothing).
    const auto [lo, hi] = std::minmax_element(g.cell_M_over_dX.begin(), g.cell_M_over_dX.end());
    if (sets.size() > 1) {
      EXPECT_LT(*lo, *hi);
    }
    std::vector<double> dydt(y.size(), std::numeric_limits<double>::quiet_NaN());
    r.d->rhs_part(0.0, y, dydt, Discretisation::Part::drift);
    long differ = 0;
    for (std::size_t i = 0; i < nn; ++i) differ += std::memcmp(&dydt[i], &y[nn + i], 8) != 0;
    for (std::size_t j = 0; j < nc; ++j) {
      const std::size_t i = g.left_node[j];
      const double want = g.cell_M_over_dX[j] * (y[nn + i + 1] - y[nn + i]);
      differ += std::memcmp(&dydt[2 * nn + j], &want, 8) != 0;
    }
    EXPECT_EQ(differ, 0) << sets.back();
  }
}

namespace {
/// The grid topologies of the operator tests (--set lists on kFlyer): separable and bonded
/// interfaces, a gap, held ends, two materials and spacings, with and without the viscosity.
std::vector<std::vector<std::string>> topologies() {
  return {
      {},
      {"interfaces=bonded"},
      {"bodies.0.to=-0.001"},
      {"boundaries.left=fixed", "boundaries.right={velocity: 3}"},
      {"interfaces=bonded", "boundaries.left=fixed", "bodies.1.material=steel"},
      {"method.stabilisation=[viscosity]"},
      {"method.stabilisation=[viscosity]", "interfaces=bonded", "boundaries.left=fixed"},
      {kSoftMaterial, "bodies.1.material=soft", "interfaces=bonded", "bodies.0.from=-0.0187"},
  };
}
}  // namespace

// The kick gathers each node's force from its two cells in one pass; its accelerations must
// be bitwise those of the scatter over the cells (a_i += sigma_j - q_j at the left node, -=
// at the right node, in cell order, then / m_i), with held ends at 0 and separable pairs in
// contact moving as one node, on every grid topology: separable and bonded interfaces, a
// gap, held ends, signed zeros among the stresses, with and without the viscosity.
TEST(FdKick, GatherMatchesTheScatterOverCellsBitwise) {
  for (const auto& sets : topologies()) {
    FdRun r(sets);
    const fd::StaggeredGrid& g = r.fd->grid();
    const std::size_t nn = g.nodes(), nc = g.cells();
    std::vector<double> y = r.y0;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1e9, 1e9), dv(-30.0, 30.0);
    for (std::size_t j = 0; j < nc; ++j) {
      const double v = u(rng);
      y[2 * nn + j] = j % 7 == 0 ? 0.0 : j % 11 == 0 ? -0.0 : v;  // Pa
    }
    for (std::size_t i = 0; i < nn; ++i) y[nn + i] += dv(rng);  // m/s: cells in compression
    std::vector<double> dydt(y.size(), std::numeric_limits<double>::quiet_NaN());
    r.d->rhs(0.0, y, dydt);
    // The reference: scatter of each cell's sigma - q (effective_stress), the contact rule
    // on the assembled forces, then 1 / m.
    std::vector<double> f(nn, 0.0);
    for (std::size_t j = 0; j < nc; ++j) {
      f[g.left_node[j]] += r.fd->effective_stress(y, j);
      f[g.left_node[j] + 1] -= r.fd->effective_stress(y, j);
    }
    std::vector<double> a(nn);
    for (std::size_t i = 0; i < nn; ++i) a[i] = f[i] * g.inv_mass[i];
    for (std::size_t k = 0; k < r.fd->contact().size(); ++k) {
      if (r.fd->contact().status(k) != 1) continue;
      const fd::ContactPair& p = r.fd->contact().pair(k);
      a[p.left_node] = a[p.right_node] =
          (f[p.left_node] + f[p.right_node]) / (p.left_mass + p.right_mass);
    }
    for (const fd::HeldNode& h : g.held) a[h.node] = 0.0;
    long differ = 0;
    for (std::size_t i = 0; i < nn; ++i) {
      const double got = dydt[nn + i];
      if (std::memcmp(&got, &a[i], sizeof(double)) != 0) ++differ;
    }
    std::string all;
    for (const auto& x : sets) all += x + " ";
    EXPECT_EQ(differ, 0) << "of " << nn << " nodes, sets: " << all;
  }
}

// The leapfrog's fused halves (update_part) against rhs_part followed by the leapfrog's own
// update loop, bitwise, on every instruction set: the velocities of the kick range, then x
// and sigma from the kicked state, every other entry left alone; y_old as the loop's where
// post_step reads it (v with FCT or a held end, sigma with FCT) and untouched elsewhere; and
// the whole step in one sweep (update_step) the two fused halves' bits.
TEST(FdOperator, FusedLeapfrogHalvesGiveTheUnfusedBitsOnEveryIsa) {
  std::vector<std::vector<std::string>> cases = topologies();
  cases.push_back(
      {"method.stabilisation=[viscosity, fct]", "interfaces=bonded", "boundaries.left=fixed"});
  cases.push_back({"method.stabilisation=[fct]"});
  cases.push_back({"method.stabilisation=[fct]", "boundaries.right={velocity: 3}"});
  // update_step's blocks of 512 nodes (StaggeredFd::kStepBlock): a grid of several, a
  // separable interface at a block's end (the flyer's 512 cells), a bonded one just past it.
  cases.push_back({"method.spacing=2.5e-5", "method.stabilisation=[fct]"});
  cases.push_back({"bodies.0.from=-0.064", "method.stabilisation=[viscosity, fct]"});
  cases.push_back({"bodies.0.from=-0.064125", "interfaces=bonded", "boundaries.left=fixed"});
  using Part = Discretisation::Part;
  const double sentinel = -7.25;  // y_old entries outside the part must keep it
  for (const auto& sets : cases) {
    std::string all;
    for (const auto& x : sets) all += x + " ";
    FdRun r(sets);
    r.advance(2e-6);  // contact statuses decided, waves under way
    const std::size_t nn = r.fd->grid().nodes(), n = r.d->size();
    std::vector<double> y(r.y().begin(), r.y().end());
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1e8, 1e8), dv(-5.0, 5.0);
    for (std::size_t j = 2 * nn; j < n; ++j) y[j] += j % 13 == 0 ? 0.0 : u(rng);  // Pa
    for (std::size_t i = nn; i < 2 * nn; ++i) y[i] += i % 17 == 0 ? 0.0 : dv(rng);  // m/s
    const double t = 2e-6, dt = 0.4 * r.d->max_stable_dt(y);
    const bool fct = all.find("fct") != std::string::npos;
    const bool held =
        all.find("fixed") != std::string::npos || all.find("velocity:") != std::string::npos;
    const auto kept = [&](std::size_t i) {  // y_old entries that post_step reads
      return i < nn ? false : i < 2 * nn ? fct || held : fct;
    };
    simd::for_each_isa([&](simd::Isa isa) {
      std::vector<double> ref = y, ref_old(n, sentinel), f(n);
      std::vector<double> got = y, got_old(n, sentinel);
      std::vector<double> scratch(n, std::numeric_limits<double>::quiet_NaN());
      const auto update = [&](std::size_t i0, std::size_t i1) {  // the leapfrog's loop
        for (std::size_t i = i0; i < i1; ++i) {
          if (kept(i)) ref_old[i] = ref[i];  // (the rest stays the sentinel)
          ref[i] += dt * f[i];
        }
      };
      r.d->rhs_part(t, ref, f, Part::kick);
      update(nn, 2 * nn);
      ASSERT_TRUE(r.d->update_part(t, dt, got, got_old, scratch, Part::kick));
      const auto differing = [&]() {
        long d = 0;
        for (std::size_t i = 0; i < n; ++i) {
          d += std::memcmp(&got[i], &ref[i], sizeof(double)) != 0;
          d += std::memcmp(&got_old[i], &ref_old[i], sizeof(double)) != 0;
        }
        return d;
      };
      EXPECT_EQ(differing(), 0) << "kick, " << simd::isa_name(isa) << ", sets: " << all;
      std::fill(f.begin(), f.end(), std::numeric_limits<double>::quiet_NaN());
      r.d->rhs_part(t + dt, ref, f, Part::drift);
      update(0, nn);
      update(2 * nn, n);
      ASSERT_TRUE(r.d->update_part(t + dt, dt, got, got_old, scratch, Part::drift));
      EXPECT_EQ(differing(), 0) << "drift, " << simd::isa_name(isa) << ", sets: " << all;
      EXPECT_NE(std::memcmp(ref.data(), y.data(), n * sizeof(double)), 0);  // it moved
      // The whole step in one sweep (update_step): the bits of the two halves just made
      // (the kick over dt_kick, as the leapfrog's first kick after a step of another dt).
      const double dt_kick = 0.75 * dt;
      std::vector<double> two = y, two_old(n, sentinel), one = y, one_old(n, sentinel);
      ASSERT_TRUE(r.d->update_part(t, dt_kick, two, two_old, scratch, Part::kick));
      ASSERT_TRUE(r.d->update_part(t + dt, dt, two, two_old, scratch, Part::drift));
      std::fill(scratch.begin(), scratch.end(), std::numeric_limits<double>::quiet_NaN());
      ASSERT_TRUE(r.d->update_step(t, dt_kick, dt, one, one_old, scratch));
      long d = 0;
      for (std::size_t i = 0; i < n; ++i) {
        d += std::memcmp(&one[i], &two[i], sizeof(double)) != 0;
        d += std::memcmp(&one_old[i], &two_old[i], sizeof(double)) != 0;
      }
      EXPECT_EQ(d, 0) << "update_step, " << simd::isa_name(isa) << ", sets: " << all;
    });
  }
}

// The leapfrog keeps every cell's stress equal to M (dx/dX - 1) (x and sigma integrate the
// same velocities); the merge of a closing gap moves the two end nodes, and the two cells
// beside it take the strain of that move too. Before, their stress disagreed with their length
// by about Z v cfl at every spacing (287 MPa of a 2.1 GPa impact), and the flyer's end cell
// held a tension of 327 MPa after the bodies parted, where the exact stress is 0 (outside
// sweep 10). Checked while closed and after the release, at two Courant numbers.
TEST(FdContact, AClosedGapLeavesStressAndStrainInAgreement) {
  for (const char* cfl : {"method.integrator.cfl=0.4", "method.integrator.cfl=0.9"}) {
    FdRun r({"bodies.0.from=-0.0201", "bodies.0.to=-0.0001", cfl});
    const fd::StaggeredGrid& g = r.fd->grid();
    const std::size_t nn = g.nodes();
    const double scale = 7800.0 * 6565.0 * 50.0;  // Z v of the impact, Pa
    for (double t : {6e-6, 14e-6}) {  // closed at 2 us; released after about 8 us
      r.advance(t);
      const auto y = r.y();
      double worst = 0;
      for (std::size_t j = 0; j < g.cells(); ++j) {
        const std::size_t i = g.left_node[j];
        const double strain = (y[i + 1] - y[i]) / g.cell_dX[j] - 1.0;
        worst = std::max(worst, std::abs(y[2 * nn + j] - g.cell_M[j] * strain));
      }
      EXPECT_LT(worst, 1e-8 * scale) << cfl << " at t = " << t;  // round-off: 1.2 Pa
    }
  }
}

TEST(FdContact, BodiesApartCloseAndImpact) {
  // The flyer starts 0.1 mm away: the gap closes at t = 1e-4 / 50 = 2 us (an inelastic merge
  // of the two end nodes in post_step), then the same impact as before follows, 2 us late.
  FdRun r({"bodies.0.from=-0.0201", "bodies.0.to=-0.0001", "method.stabilisation=fct"});
  const ExactSolution exact(r.file.scene);
  const double p0 = r.d->totals(r.y0).momentum;
  r.advance(1e-6);
  EXPECT_NEAR(r.fd->gap(0, r.y()), exact.gap(0, 1e-6), 1e-12);  // free flight: exact
  EXPECT_NEAR(r.body_momentum(1), 0.0, 1e-12 * p0);             // target untouched
  r.advance(12e-6);
  // Exact: closed (the interface carries no stress after the release returns at 8.1 us). The
  // ringing of the numerical release front pulls the faces 0.03 um apart (measured 2.9e-8 m).
  EXPECT_GE(r.fd->gap(0, r.y()), 0.0);
  EXPECT_LT(r.fd->gap(0, r.y()), 1e-7);
  EXPECT_NEAR(r.d->totals(r.y()).momentum, p0, 1e-12 * p0);
  // The waves are right: the same accuracy as the touching flyer at 10 us (L1 <= 1 %).
  const FieldError e = r.error(Field::velocity, 12e-6);
  EXPECT_LT(e.L1 / kImpact, 0.01);
  EXPECT_LT(e.overshoot, 0.01);
}

TEST(FdContact, StatusIsDecidedAtStepBoundariesSoPerturbedStatesSeeOneRule) {
  // fd/contact.hpp: the status is decided on the initial state and after every step, and every
  // right-hand side of the step uses it. At t = 0 the pair sits on both switches (g = 0,
  // v_R = v_L, sigma_I = 0): a perturbation of the size of a Newton-Krylov difference
  // quotient that pulls the faces apart must not change the contact forces discontinuously.
  FdRun r({});
  ASSERT_EQ(r.fd->contact().size(), 1u);
  EXPECT_EQ(r.fd->contact().status(0), 1);  // in contact after the impact at t = 0
  const std::size_t nn = r.fd->grid().nodes();
  std::vector<double> f0(r.d->size()), f1(r.d->size());
  std::vector<double> y1 = r.y0;
  y1[nn + 161] += 1e-6;  // v_R - v_L = 1e-6 m/s > 0: "moving apart" by the state rule
  y1[161] += 1e-12;      // g = 1e-12 m > 0: "apart" by the state rule
  r.d->rhs(0.0, r.y0, f0);
  r.d->rhs(0.0, y1, f1);
  for (std::size_t i : {nn + 160, nn + 161}) {
    EXPECT_NEAR(f1[i], f0[i], 1e-6 * std::abs(f0[nn + 159]) + 1e-3) << i;
  }
  EXPECT_EQ(f1[nn + 160], f1[nn + 161]);  // still one node
  // After the pulse returns (30.5 us) the interface opens: decided at a step boundary.
  r.advance(40e-6);
  EXPECT_EQ(r.fd->contact().status(0), 0);
  EXPECT_GT(r.fd->gap(0, r.y()), 2e-4);
}

TEST(FdContact, TouchingBodiesMovingApartDoNotStick) {
  FdRun r({"bodies.0.velocity=-50"});
  const double p0 = r.d->totals(r.y0).momentum;
  r.advance(10e-6);
  EXPECT_NEAR(r.fd->gap(0, r.y()), 50 * 10e-6, 1e-12);
  EXPECT_NEAR(r.body_momentum(0), p0, 1e-12 * std::abs(p0));
  EXPECT_EQ(r.body_momentum(1), 0.0);
  EXPECT_EQ(r.max_abs_velocity(), 50.0);
}

// Forward Euler moves x with the step's old velocities: in the step where a closed pair
// separates, its nodes' new velocities differ but their positions are still equal (g = 0).
// enforce() merged every pair with g <= 0, so the pair was glued again at every step's end and
// the interface carried tension for good (outside sweep 6: a bar pulled at -10 m/s dragged a
// block at rest to -1308 Pa s, 248 MPa across the interface, status 0). Touching and moving
// apart is not in contact: the block stays at rest and the gap opens.
TEST(FdContact, APairSeparatingUnderForwardEulerOpens) {
  FdRun r({"bodies.0.velocity=0", "boundaries.left={velocity: -10}",
           "method.integrator={name: forward_euler, cfl: 0.3}", "method.stabilisation=fct"});
  r.advance(8e-6);  // the pull reaches the interface at 20 mm / 6566 m/s = 3.0 us
  // Pa s, 1e-9 of the flyer's (about -780): the merges while v_R - v_L is below 1e-10 of the
  // velocity scale (fd/contact.hpp (c)) hand the block 4e-10; the old rule -2537.
  EXPECT_NEAR(r.body_momentum(1), 0.0, 1e-6);
  EXPECT_LT(r.body_momentum(0), -500.0);
  EXPECT_EQ(r.fd->contact().status(0), 0);
  EXPECT_GT(r.fd->gap(0, r.y()), 1e-5);  // m: about 10 m/s x 5 us
}

// --------------------------------------------------------------------------------------------
// Required accuracy on the flyer scene (issue 3): spacing 1.25e-4 m, Courant 0.5, leapfrog.

TEST(FdAccuracy, NoStabilisationRings) {
  FdRun r({});
  for (double t : {10e-6, 28e-6}) {
    r.advance(t);
    const FieldError e = r.error(Field::velocity, t);
    std::printf("%s\n", fmt_err("fd, none", t, e, kImpact).c_str());
    // The dispersive leapfrog at Courant 0.5 overshoots by about a quarter of the jump.
    EXPECT_GT(e.overshoot, 0.15);
    EXPECT_GT(e.undershoot, 0.10);
  }
}

TEST(FdAccuracy, ViscosityDefaultsRemoveTheRinging) {
  // fd/viscosity.hpp: the defaults c_L = 0.3, c_Q = 1.5 keep over/undershoot below 0.1 %.
  FdRun r({"method.stabilisation=viscosity"});
  FdRun plain({});
  for (double t : {10e-6, 28e-6}) {
    r.advance(t);
    plain.advance(t);
    const FieldError e = r.error(Field::velocity, t);
    std::printf("%s\n", fmt_err("fd, viscosity", t, e, kImpact).c_str());
    EXPECT_LT(e.overshoot, 1e-3);
    EXPECT_LT(e.undershoot, 1e-3);
    EXPECT_LT(e.L1 / kImpact, t < 20e-6 ? 0.009 : 0.013);  // measured 0.79 %, 1.14 %
  }
  // The viscous step limit is in force: more steps than the plain scheme at the same cfl.
  EXPECT_GT(static_cast<double>(r.integ->stats().steps),
            1.2 * static_cast<double>(plain.integ->stats().steps));
}

class FdFctAccuracy : public ::testing::TestWithParam<const char*> {};

TEST_P(FdFctAccuracy, FlyerMeetsTheRequiredAccuracy) {
  // Issue 3: FCT (constant 1/8 coefficients) on the FD leapfrog: velocity overshoot at most 1 %
  // of the jump and L1 at most 1.6 % of the impact speed at 10 us and at 28 us. DESIGN.md
  // quotes "about 0.9 %" for the paper's filter on this scheme: checked at 10 us (<= 1 %).
  const std::string limiter = GetParam();
  FdRun r({"method.stabilisation=fct", "method.fct.limiter=" + limiter});
  const double p0 = r.d->totals(r.y0).momentum;
  for (double t : {10e-6, 28e-6}) {
    r.advance(t);
    const FieldError e = r.error(Field::velocity, t);
    const FieldError s = r.error(Field::stress, t);
    std::printf("%s\n", fmt_err(("fd, fct " + limiter).c_str(), t, e, kImpact).c_str());
    std::printf("%s\n", fmt_err(("fd, fct " + limiter + " (stress)").c_str(), t, s, kZ * 25.0).c_str());
    EXPECT_NEAR(r.d->totals(r.y()).momentum, p0, 1e-12 * p0) << limiter;
    EXPECT_LE(e.overshoot, 0.01) << limiter;
    EXPECT_LE(e.L1 / kImpact, 0.016) << limiter;
    if (t < 20e-6) {
      EXPECT_LE(e.L1 / kImpact, 0.010) << limiter;
    }
    // The widened limiter (eq. 11) also bounds the undershoot; Boris-Book's (eq. 9) leaves a
    // trail of ~1 % ripples behind the reflected pulse at 28 us (measured 1.02 %).
    if (limiter == "widened") {
      EXPECT_LE(e.undershoot, 0.01);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Limiters, FdFctAccuracy,
                         ::testing::Values("widened", "boris_book", "zalesak"));

TEST(FdFct, RungeKuttaCourantBoundOfTheDiffusionStep) {
  // fd/staggered_fd.cpp, StaggeredFd::integrator_warnings: |R(2i cfl) - 4 eta1| <= 1 with the
  // method's stability function R. Predicted about 0.65 for ssprk3 and its 4-stage ARKODE
  // relative Bogacki-Shampine, exactly 0.5 for ssprk2 (the stability study measured 0.656,
  // 0.656 and 0.5); a method with no R (the leapfrog: its own bound) gets no such warning.
  const auto warnings = [](const std::string& integ, double cfl) {
    FdRun r({"method.stabilisation=fct", "method.integrator.name=" + integ,
             "method.integrator.cfl=" + std::to_string(cfl)});
    return r.d->integrator_warnings(*r.integ, cfl);
  };
  EXPECT_TRUE(warnings("ssprk3", 0.64).empty());
  ASSERT_EQ(warnings("ssprk3", 0.67).size(), 1u);
  EXPECT_NE(warnings("ssprk3", 0.67)[0].find("needs cfl <= about 0.65"), std::string::npos)
      << warnings("ssprk3", 0.67)[0];
  EXPECT_TRUE(warnings("ARKODE_BOGACKI_SHAMPINE_4_2_3", 0.64).empty());
  EXPECT_EQ(warnings("ARKODE_BOGACKI_SHAMPINE_4_2_3", 0.67).size(), 1u);
  EXPECT_TRUE(warnings("ssprk2", 0.5).empty());
  EXPECT_EQ(warnings("ssprk2", 0.51).size(), 1u);
  EXPECT_TRUE(warnings("leapfrog", 0.7).empty());
  // The warned run does blow up; the one below the bound stays bounded.
  FdRun stable({"method.stabilisation=fct", "method.integrator.name=ssprk3",
                "method.integrator.cfl=0.62", "method.spacing=5e-4"});
  stable.advance(28e-6);
  EXPECT_LT(stable.max_abs_velocity(), 51.0);
  FdRun unstable({"method.stabilisation=fct", "method.integrator.name=ssprk3",
                  "method.integrator.cfl=0.70", "method.spacing=5e-4"});
  unstable.advance(28e-6);
  EXPECT_GT(unstable.max_abs_velocity(), 1e3);
}

TEST(FdFct, LeapfrogCourantBoundOfTheDiffusionStep) {
  // fd/staggered_fd.cpp, warn_fct_stability: eta1 = 1/8 on the leapfrog is stable only for
  // cfl <= sqrt((1 - 2 eta1) / 2) = 0.612. Measured: bounded at 0.60, blows up at 0.63.
  FdRun stable({"method.stabilisation=fct", "method.integrator.cfl=0.60"});
  EXPECT_TRUE(stable.file.warnings().empty());
  stable.advance(10e-6);
  EXPECT_LT(stable.max_abs_velocity(), 51.0);
  FdRun unstable({"method.stabilisation=fct", "method.integrator.cfl=0.63"});
  ASSERT_EQ(unstable.file.warnings().size(), 1u);
  EXPECT_NE(unstable.file.warnings()[0].find("stability bound"), std::string::npos);
  unstable.advance(10e-6);
  EXPECT_GT(unstable.max_abs_velocity(), 1e3);
}

TEST(FdFct, AClosedSeparableInterfaceIsFilteredAsABondedOne) {
  // fd/staggered_fd.cpp, fct_chains: while a separable interface is closed, the bodies on either
  // side are one FCT chain, the contact pair one entry of mass m_L + m_R (the bonded grid's
  // shared node), so the run is the bonded run to round-off. As separate chains the closed ends
  // were diffused every step and never antidiffused: on this PMMA flyer at Courant 0.1 the
  // stress L1 was 1.5 x the bonded run's and its front twice as wide. Two bodies with free ends,
  // and three (PMMA, steel, aluminium: both interfaces in compression) with a held left end.
  const std::string scene = R"(scene: pmma_on_steel
materials:
  pmma:  {model: linear_elastic, density: 1180, bulk_modulus: 5.1e9, shear_modulus: 1.7e9}
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  al:    {model: linear_elastic, density: 2700, bulk_modulus: 76e9, shear_modulus: 26e9}
bodies:
  - {name: flyer,  material: pmma,  from: -0.01, to: 0.0, velocity: 10}
  - {name: target, material: steel, from: 0.0,   to: 0.05}
interfaces: separable
output: {times: [5e-6]}
method:
  discretisation: fd
  spacing: 2.5e-4
  integrator: {name: leapfrog, cfl: 0.1}
  stabilisation: fct
)";
  std::string three = scene;
  const std::string target = "  - {name: target, material: steel, from: 0.0,   to: 0.05}\n";
  three.replace(three.find(target), target.size(),
                "  - {name: target, material: steel, from: 0.0, to: 0.02}\n"
                "  - {name: backing, material: al, from: 0.02, to: 0.06}\n"
                "boundaries: {left: {velocity: 10}, right: free}\n");
  struct Case {
    std::string what, text;
    std::vector<std::string> sets;
  };
  const std::vector<Case> cases = {
      {"two bodies", scene, {}},
      {"boris_book, ssprk3",
       scene,
       {"method.fct.limiter=boris_book", "method.integrator.name=ssprk3"}},
      {"three bodies, held left end", three, {}}};
  for (const auto& [what, text, sets] : cases) {
    FdRun separable(sets, text);
    std::vector<std::string> b = sets;
    b.push_back("interfaces=bonded");
    FdRun bonded(b, text);
    separable.advance(5e-6);  // the flyer's release returns to the interface at 7.6 us
    bonded.advance(5e-6);
    const fd::StaggeredGrid& gs = separable.fd->grid();
    const fd::StaggeredGrid& gb = bonded.fd->grid();
    for (std::size_t k = 0; k < gs.contacts.size(); ++k) {
      ASSERT_EQ(separable.fd->contact().status(k), 1) << what << ", contact " << k;
    }
    ASSERT_EQ(gs.cells(), gb.cells());
    ASSERT_EQ(gs.nodes(), gb.nodes() + gs.contacts.size());
    // Stresses cell by cell (Pa), velocities node by node (m/s; the pair's two nodes against
    // the shared node), relative to their scales.
    double worst = 0;
    for (std::size_t j = 0; j < gs.cells(); ++j) {
      worst = std::max(worst, std::abs(separable.y()[2 * gs.nodes() + j] -
                                       bonded.y()[2 * gb.nodes() + j]) / 1e7);
    }
    for (std::size_t i = 0; i < gs.nodes(); ++i) {
      std::size_t ib = i;  // the bonded node: one fewer per contact pair at or left of i
      for (const fd::ContactPair& p : gs.contacts) ib -= i >= p.right_node ? 1 : 0;
      worst = std::max(worst, std::abs(separable.y()[gs.nodes() + i] -
                                       bonded.y()[gb.nodes() + ib]) / 10.0);
    }
    EXPECT_LT(worst, 1e-9) << what;
    const FieldError es = separable.error(Field::stress, 5e-6);
    const FieldError eb = bonded.error(Field::stress, 5e-6);
    EXPECT_NEAR(es.L1, eb.L1, 1e-6 * eb.L1) << what;
  }
}

// --------------------------------------------------------------------------------------------
// Conservation

TEST(FdConservation, MomentumWithFreeEndsForEveryStabilisation) {
  // Internal forces cancel pairwise, contact merges average momentum, FCT's fluxes act on
  // m v and on the strain dX sigma / M: the total momentum is conserved to round-off (1e-12
  // relative) through impact, release and separation (40 us). (The FCT limiters alone are
  // also checked in FdFctAccuracy, at 10 and 28 us.)
  for (const std::vector<std::string>& sets : std::vector<std::vector<std::string>>{
           {"method.stabilisation=none"},
           {"method.stabilisation=viscosity"},
           {"method.stabilisation=[viscosity, fct]", "method.fct.limiter=boris_book"},
           {"method.stabilisation=fct", "interfaces=bonded"},
           {"method.stabilisation=fct", "method.fct.limiter=zalesak", "method.integrator.name=ssprk3"}}) {
    FdRun r(sets);
    const Totals t0 = r.d->totals(r.y0);
    r.advance(40e-6);
    const Totals t1 = r.d->totals(r.y());
    EXPECT_NEAR(t1.momentum, t0.momentum, 1e-12 * t0.momentum) << sets[0];
    EXPECT_NEAR(t1.mass, t0.mass, 1e-14 * t0.mass);
    EXPECT_EQ(r.d->boundary_impulse(), 0.0);
  }
}

TEST(FdConservation, FctConservesTheTotalStrain) {
  // Stress weights dX / M: sum dX sigma / M = the total elongation, which the plain scheme
  // changes only through the end nodes' motion; FCT must not change it. Compare the drift of
  // sum dX sigma / M with sum of the end-node displacements over one step.
  FdRun r({"method.stabilisation=fct", "interfaces=bonded"});
  r.advance(5e-6);
  const fd::StaggeredGrid& g = r.fd->grid();
  const std::size_t nn = g.nodes();
  double strain = 0;
  for (std::size_t j = 0; j < g.cells(); ++j) strain += g.cell_compliance[j] * r.y()[2 * nn + j];
  const double elongation = (r.y()[nn - 1] - r.y()[0]) - (g.node_X[nn - 1] - g.node_X[0]);
  // Exact identity of the scheme: d/dt sum dX sigma/M = v_last - v_first = d/dt elongation.
  EXPECT_NEAR(strain, elongation, 1e-9 * std::abs(elongation) + 1e-15);
  EXPECT_GT(std::abs(elongation), 1e-7);
}

// --------------------------------------------------------------------------------------------
// Bonded interfaces between different materials

TEST(FdBonded, ImpedanceMismatchAgainstTheExactSolution) {
  // A steel flyer bonded to an aluminium target (Z ratio ~ 2.9): reflection and transmission at
  // the bonded interface. Tolerances from the flyer numbers: L1 within 1.5 % of the impact
  // speed, over/undershoot within 1 % with FCT (widened).
  const char* text = R"(materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  aluminium: {model: linear_elastic, density: 2700, bulk_modulus: 76e9, shear_modulus: 26e9}
bodies:
  - {name: flyer,  material: steel, from: -0.02, to: 0.0, velocity: 50}
  - {name: target, material: aluminium, from: 0.0, to: 0.10}
interfaces: bonded
end_time: 10e-6
method: {discretisation: fd, spacing: 1.25e-4, stabilisation: fct}
)";
  FdRun r({}, text);
  const double p0 = r.d->totals(r.y0).momentum;
  r.advance(10e-6);
  const FieldError e = r.error(Field::velocity, 10e-6);
  std::printf("%s\n", fmt_err("fd, fct, steel|aluminium", 10e-6, e, kImpact).c_str());
  EXPECT_LT(e.L1 / kImpact, 0.015);
  EXPECT_LT(e.overshoot, 0.01);
  EXPECT_LT(e.undershoot, 0.01);
  EXPECT_NEAR(r.d->totals(r.y()).momentum, p0, 1e-12 * p0);
}

// --------------------------------------------------------------------------------------------
// Profile, totals, components

TEST(FdProfile, NodesAndCellsTileTheReferenceLength) {
  FdRun r({});
  const auto prof = r.profile();
  ASSERT_EQ(prof.size(), 962u + 960u);
  double wv = 0, ws = 0;
  for (const ProfilePoint& p : prof) {
    EXPECT_LE(p.lo, p.X);
    EXPECT_LE(p.X, p.hi);
    const bool node = std::isfinite(p.velocity);
    EXPECT_NE(node, std::isfinite(p.stress));  // a node or a cell, never both
    EXPECT_EQ(std::isfinite(p.density), !node);
    (node ? wv : ws) += p.hi - p.lo;
    if (!node) {
      EXPECT_NEAR(p.density, kRho, 1e-9);
    }
  }
  EXPECT_NEAR(wv, 0.12, 1e-14);
  EXPECT_NEAR(ws, 0.12, 1e-14);
  // Chain order within each body.
  for (std::size_t k = 1; k < prof.size(); ++k) {
    if (prof[k].body == prof[k - 1].body) {
      EXPECT_LT(prof[k - 1].X, prof[k].X);
    }
  }
  // A bonded shared node represents half a cell on each side.
  FdRun b({"interfaces=bonded"});
  const auto bp = b.profile();
  ASSERT_EQ(bp.size(), 961u + 960u);
  double w = 0;
  for (const ProfilePoint& p : bp) {
    if (std::isfinite(p.velocity)) w += p.hi - p.lo;
    if (std::isfinite(p.velocity) && p.X == 0.0) {
      EXPECT_NEAR(p.hi - p.lo, kSpacing, 1e-15);
    }
  }
  EXPECT_NEAR(w, 0.12, 1e-14);
}

TEST(FdProfile, TotalsOfTheInitialState) {
  FdRun r({});
  const Totals t = r.d->totals(r.y0);
  const double m = kRho * kSpacing;  // interior node mass
  // The flyer at 50 m/s except its end node, which joined the target's at 25 m/s.
  EXPECT_NEAR(t.momentum, kRho * 0.02 * kImpact, 1e-12 * t.momentum);
  const double ke = 0.5 * (kRho * 0.02 - 0.5 * m) * 2500.0 + 0.5 * m * 625.0;
  EXPECT_NEAR(t.kinetic_energy, ke, 1e-12 * ke);
  EXPECT_EQ(t.strain_energy, 0.0);
  // Energy of the plain scheme stays within 1 % (leapfrog: bounded, not exactly conserved).
  r.advance(28e-6);
  const Totals t1 = r.d->totals(r.y());
  EXPECT_NEAR(t1.energy(), t.energy(), 0.01 * t.energy());
  EXPECT_GT(t1.strain_energy, 0.1 * t.energy());
}

TEST(FdComponents, OnlyWhatTheSceneAsksFor) {
  FdRun plain({});
  auto c = plain.d->components();
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0], "fd: staggered Lagrangian grid, 962 nodes, 960 cells");
  EXPECT_NE(c[1].find("contact: separable"), std::string::npos);
  FdRun all({"method.stabilisation=[viscosity, fct]", "method.fct.limiter=boris_book"});
  c = all.d->components();
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[1], "viscosity: von Neumann-Richtmyer (c_L = 0.3, c_Q = 1.5)");
  EXPECT_NE(c[2].find("fct: boris_book limiter on velocity and stress (eta1 = 0.125, "
                      "eta2 = 0.125"),
            std::string::npos)
      << c[2];
  EXPECT_EQ(all.fd->name(), "fd");
}

// --------------------------------------------------------------------------------------------
// Parameters

namespace {
std::string input_error(const std::vector<std::string>& sets) {
  try {
    FdRun r(sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(FdParams, DefaultsAreResolvedAndBadValuesAreInputErrors) {
  FdRun r({"method.stabilisation=[viscosity, fct]"});
  const std::string yaml = r.file.resolved_yaml();
  for (const char* key : {"alpha: 0.3", "beta: 1.5", "limiter: widened", "diffusion: 0.125",
                          "antidiffusion: 0.125", "coefficients: constant", "form: phoenical"}) {
    EXPECT_NE(yaml.find(key), std::string::npos) << key << "\n" << yaml;
  }
  std::string e = input_error({"method.stabilisation=viscosity", "method.viscosity.alpha=-1"});
  EXPECT_NE(e.find("method.viscosity.alpha"), std::string::npos) << e;
  e = input_error({"method.stabilisation=fct", "method.fct.limiter=minmod"});
  EXPECT_NE(e.find("method.fct.limiter"), std::string::npos) << e;
  EXPECT_NE(e.find("widened"), std::string::npos) << e;
  e = input_error({"method.stabilisation=fct", "method.fct.diffusion=0.7"});
  EXPECT_NE(e.find("method.fct.diffusion"), std::string::npos) << e;
  e = input_error({"method.fd.order=4"});
  EXPECT_NE(e.find("method.fd"), std::string::npos) << e;
  // A block for a stabilisation the scene does not use is not read (the scene layer warns).
  FdRun v({"method.viscosity.alpha=0.5"});
  EXPECT_EQ(v.d->components().size(), 2u);
  ASSERT_FALSE(v.file.warnings().empty());
}

// --------------------------------------------------------------------------------------------
// Collapsed and inverted cells. A flyer at 20 km/s (three times steel's wave speed) compresses
// the impact cells past J = dx / dX = 0. Without viscosity the Lagrangian grid inverts (J < 0,
// negative densities in the output, as before this check); with viscosity, whose stable step
// scales with J, the run crawled towards J = 0 in ever smaller steps and never ended. Both must
// end as numerical failures (exit status 3) naming the cell.

RunResult run_scene(const std::vector<std::string>& sets) {
  register_fd();
  Simulation sim = build_simulation(read_scene(load_scene_string(kFlyer, "test_fd.yaml", sets)));
  RunOptions options;
  options.quiet = true;
  return run_simulation(sim, options);
}

TEST(FdCellCollapse, AnInvertedCellIsANumericalFailure) {
  for (const char* stab : {"none", "fct"}) {
    const RunResult r = run_scene({"bodies.0.velocity=20000", std::string("method.stabilisation=") + stab});
    EXPECT_EQ(r.status, "failed") << stab;
    EXPECT_EQ(r.exit_status, 3) << stab;
    EXPECT_NE(r.message.find("inverted"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("body 'flyer'"), std::string::npos) << r.message;
  }
}

TEST(FdCellCollapse, ViscosityRunEndsAtTheCollapseInsteadOfCrawling) {
  const RunResult r = run_scene({"bodies.0.velocity=20000", "method.stabilisation=viscosity"});
  EXPECT_EQ(r.exit_status, 3);
  EXPECT_NE(r.message.find("collapsed"), std::string::npos) << r.message;
  // It stops within the first microsecond (it reached J = 1e-3 at 0.07 us when measured).
  EXPECT_LT(r.stats.steps, 100000);
}

TEST(FdCellCollapse, CheckStateAcceptsModerateCompressionAndRejectsCollapse) {
  FdRun run({});
  const fd::StaggeredGrid& g = run.fd->grid();
  std::vector<double> y(run.y0);
  // Compress cell 3 of the flyer to 1 % of its length (strain -0.99): accepted.
  const std::size_t i = g.left_node[3];
  const double dX = g.cell_dX[3];
  y[i + 1] = y[i] + 0.01 * dX;
  EXPECT_NO_THROW(run.d->check_state(0.0, y));
  y[i + 1] = y[i] + 0.5 * fd::kMinLengthRatio * dX;  // below the limit: collapsed
  try {
    run.d->check_state(1e-6, y);
    ADD_FAILURE() << "no error for J = 5e-4";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cell 3 of body 'flyer'"), std::string::npos) << m;
    EXPECT_NE(m.find("collapsed"), std::string::npos) << m;
  }
  y[i + 1] = y[i] - 0.1 * dX;  // inverted
  EXPECT_THROW(run.d->check_state(1e-6, y), NumericalError);
  EXPECT_NO_THROW(run.d->check_state(0.0, run.y0));
  // Two collapsed cells: the message names the first (the check finds the smallest J over
  // the cells, then the first cell below the limit), here the less compressed one.
  y = run.y0;
  for (const std::size_t k : {std::size_t{5}, std::size_t{2}}) {
    const std::size_t n = g.left_node[k];
    y[n + 1] = y[n] + (k == 2 ? 0.5 : 0.1) * fd::kMinLengthRatio * g.cell_dX[k];
  }
  try {
    run.d->check_state(1e-6, y);
    ADD_FAILURE() << "no error for two collapsed cells";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("cell 2 of body 'flyer'"), std::string::npos) << e.what();
  }
}

TEST(FdCellCollapse, TheExtremeSpeedsOfTheStabilityStudyStillRun) {
  // 500 m/s, the top of the stability study's speed sweep (strain 0.04): no false alarm.
  for (const char* stab : {"none", "viscosity", "fct"}) {
    const RunResult r = run_scene({"bodies.0.velocity=500", std::string("method.stabilisation=") + stab,
                                   "end_time=10e-6", "output.times=[10e-6]"});
    EXPECT_EQ(r.status, "completed") << stab << ": " << r.message;
  }
}

// The run loop's step-size-collapse guard (core/run.cpp, RunObserver::check_crawl): a run whose
// steps have shrunk so far that the rest would need more than 1e9 of them is stopped. Here the
// FD solver's stable step is scaled by 1e-6 (dt = 1e-14 s against 40 us to go).
/// A discretisation that misbehaves on request: its stable step collapses (tiny_steps), its
/// right-hand side runs out of memory from its bad_alloc_at-th call on, or asks the run to
/// stop at its interrupt_at-th call (as a signal would, in the middle of a step).
class Misbehaving final : public Discretisation {
 public:
  Misbehaving(std::unique_ptr<Discretisation> d, bool tiny_steps, long bad_alloc_at = -1,
              long interrupt_at = -1)
      : d_(std::move(d)),
        tiny_steps_(tiny_steps),
        bad_alloc_at_(bad_alloc_at),
        interrupt_at_(interrupt_at) {}
  std::string name() const override { return d_->name(); }
  std::size_t size() const override { return d_->size(); }
  std::vector<FieldRange> fields() const override { return d_->fields(); }
  FieldRange kick_range() const override { return d_->kick_range(); }
  void initial_state(std::span<double> y) const override { d_->initial_state(y); }
  void rhs(double t, std::span<const double> y, std::span<double> dydt) override {
    ++rhs_calls_;
    if (bad_alloc_at_ >= 0 && rhs_calls_ >= bad_alloc_at_) throw std::bad_alloc();
    if (rhs_calls_ == interrupt_at_) request_interrupt();
    d_->rhs(t, y, dydt);
  }
  /// The first estimate (run_simulation's step-budget test before the run) is the solver's;
  /// with tiny_steps every later one a millionth of it: the step collapses once the run is
  /// under way.
  double max_stable_dt(std::span<const double> y) const override {
    return (estimates_++ == 0 || !tiny_steps_ ? 1.0 : 1e-6) * d_->max_stable_dt(y);
  }
  void post_step(double t, double dt, std::span<const double> y_old, std::span<double> y_new) override {
    d_->post_step(t, dt, y_old, y_new);
  }
  bool needs_post_step() const override { return d_->needs_post_step(); }
  void check_state(double t, std::span<const double> y) const override { d_->check_state(t, y); }
  std::vector<ProfilePoint> profile(std::span<const double> y) const override { return d_->profile(y); }
  Totals totals(std::span<const double> y) const override { return d_->totals(y); }
  std::vector<std::string> components() const override { return d_->components(); }

 private:
  std::unique_ptr<Discretisation> d_;
  bool tiny_steps_;
  long bad_alloc_at_, interrupt_at_, rhs_calls_ = 0;
  mutable int estimates_ = 0;
};

TEST(RunLoop, StepSizeCollapseEndsTheRun) {
  register_fd();
  Simulation sim = build_simulation(read_scene(load_scene_string(kFlyer, "test_fd.yaml", {})));
  sim.discretisation = std::make_unique<Misbehaving>(std::move(sim.discretisation), true);
  RunOptions options;
  options.quiet = true;
  const RunResult r = run_simulation(sim, options);
  EXPECT_EQ(r.exit_status, 3);
  EXPECT_NE(r.message.find("step size collapse"), std::string::npos) << r.message;
  EXPECT_LE(r.stats.steps, 3 * 4096);  // caught at the end of its second window
}

// Memory running out during the stepping ends the run as a failure with its summary and the
// output times it finished (status 1, the contract's "anything else"); it had been the bare
// message "std::bad_alloc" and no summary.json (an outside sweep, under ulimit -v).
// An interrupt in the middle of a step ends the run there under the SUNDIALS and PETSc
// adapters (they check for one before each right-hand side, core/integrator.hpp): a step of
// 1000 stages (PETSc's SSP) had run to its end first, and one of 1e9 stages kept SIGINT and
// SIGTERM waiting for ever (an outside sweep, 2026-12-18).
TEST(RunLoop, AnInterruptInTheMiddleOfAStepEndsTheRunThere) {
  register_fd();
  for (const std::string& integrator :
       {std::string("{name: petsc, options: '-ts_type ssp -ts_ssp_type rks2 -ts_ssp_nstages 1000'}"),
        std::string("{name: ssprk3_sundials}")}) {
    SCOPED_TRACE(integrator);
    Simulation sim = build_simulation(read_scene(load_scene_string(
        kFlyer, "test_fd.yaml", {"method.integrator=" + integrator})));
    const long interrupt_at = 2 + static_cast<long>(sim.integrator->properties().stages) / 2;
    sim.discretisation =
        std::make_unique<Misbehaving>(std::move(sim.discretisation), false, -1, interrupt_at);
    RunOptions options;
    options.quiet = true;
    const RunResult r = run_simulation(sim, options);
    EXPECT_EQ(r.status, "interrupted") << r.message;
    EXPECT_EQ(r.stats.steps, 0);  // within the first step
  }
}

TEST(RunLoop, OutOfMemoryDuringTheRunIsAFailureWithItsSummary) {
  register_fd();
  Simulation sim = build_simulation(read_scene(load_scene_string(kFlyer, "test_fd.yaml", {})));
  sim.discretisation = std::make_unique<Misbehaving>(std::move(sim.discretisation), false, 200);
  RunOptions options;
  options.quiet = true;
  options.out_dir = std::filesystem::temp_directory_path() /
                    ("fctlab_test_oom_" + std::to_string(::getpid()));
  const RunResult r = run_simulation(sim, options);
  EXPECT_EQ(r.status, "failed");
  EXPECT_EQ(r.exit_status, kExitOther);
  EXPECT_NE(r.message.find("out of memory at t = "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("method.spacing"), std::string::npos) << r.message;
  std::ifstream in(options.out_dir / "summary.json");
  const std::string summary(std::istreambuf_iterator<char>(in), {});
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("out of memory"), std::string::npos) << summary;
  std::filesystem::remove_all(options.out_dir);
}

TEST(RunLoop, ASignalBetweenRunsOfAStudyEndsTheNextRunAtItsFirstStep) {
  // core/run.hpp, InterruptScope: a study catches signals for its whole length, so one that
  // arrives between its runs is neither fatal (the default action had killed the study without
  // its tables) nor lost (each run had cleared the flag as it began): the next run ends
  // "interrupted" at its first step. A watchdog's request (request_interrupt) ends only the run
  // in progress, and when the outermost scope ends the signal is forgotten.
  {
    const InterruptScope study;
    EXPECT_FALSE(interrupt_signalled());
    std::raise(SIGTERM);  // synchronous: the handler has run when raise returns
    EXPECT_TRUE(interrupt_signalled());
    const RunResult r = run_scene({});
    EXPECT_EQ(r.status, "interrupted") << r.message;
    EXPECT_EQ(r.exit_status, kExitOther);
    EXPECT_EQ(r.stats.steps, 1);
    EXPECT_EQ(run_scene({}).status, "interrupted");  // and every later run of the study
    EXPECT_TRUE(interrupt_signalled());
  }
  EXPECT_FALSE(interrupt_signalled());
  request_interrupt();  // a watchdog's, left over from a run that has ended
  const RunResult r = run_scene({"end_time=2e-6", "output.times=[2e-6]"});
  EXPECT_EQ(r.status, "completed") << r.message;
}
