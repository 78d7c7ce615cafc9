// The cell-centred finite-volume solver "fv" (fd/fv_godunov.hpp, issue 7): the acoustic Riemann
// solver, the layout, exactness at Courant number 1, the accuracy the issue asks for on the
// flyer scene for every limiter and for FCT (Zalesak and the paper's post-step filters), the
// semi-discrete form under the Runge-Kutta integrators, conservation, contact at separable
// interfaces, bonded material interfaces, parameters and the run loop (no allocation in the
// time loop: tests/test_no_alloc.cpp). Every accuracy test runs end to end: Discretisation + built-in integrator, errors
// measured like the contract (core/diagnostics.hpp, measure_error).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <regex>
#include <cmath>
#include <cstdio>
#include <memory>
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
#include "fd/fv_godunov.hpp"
#include "fd/fv_riemann.hpp"
#include "fd/register.hpp"


using namespace fctlab;

namespace {

// The paper's problem (studies/scenes/flyer_impact.yaml) on the FV solver, one-step form.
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
  discretisation: fv
  spacing: 1.25e-4
  integrator: {name: forward_euler, cfl: 0.5}
  stabilisation: none
)";

// A bar at rest driven at 10 m/s on the left, fixed on the right.
const char* kBar = R"(materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: bar, material: steel, from: 0.0, to: 0.05}
boundaries: {left: {velocity: 10}, right: fixed}
end_time: 40e-6
method: {discretisation: fv, spacing: 1.25e-4, integrator: {name: forward_euler, cfl: 1}}
)";

// A steel flyer bonded to an aluminium target (impedance ratio about 2.9).
const char* kSteelAluminium = R"(materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  aluminium: {model: linear_elastic, density: 2700, bulk_modulus: 76e9, shear_modulus: 26e9}
bodies:
  - {name: flyer,  material: steel, from: -0.02, to: 0.0, velocity: 50}
  - {name: target, material: aluminium, from: 0.0, to: 0.10}
interfaces: bonded
end_time: 10e-6
method: {discretisation: fv, spacing: 1.25e-4, integrator: {name: forward_euler, cfl: 0.5}}
)";

constexpr double kImpact = 50.0;                 // m/s
constexpr double kRho = 7800.0;                  // kg/m^3
const double kM = 222.5e9 + 4.0 * 85.3e9 / 3.0;  // Pa
const double kC = std::sqrt(kM / kRho);          // 6565.6 m/s
const double kZ = kRho * kC;                     // Pa s/m
constexpr double kSpacing = 1.25e-4;             // m

/// A scene built on the FV solver, with its integrator.
struct FvRun {
  SceneFile file;
  std::unique_ptr<Discretisation> d;
  fd::GodunovFv* fv = nullptr;
  std::unique_ptr<Integrator> integ;
  std::vector<double> y0;

  explicit FvRun(const std::vector<std::string>& sets, const std::string& text = kFlyer)
      : file(read_scene(load_scene_string(text, "test_fv.yaml", sets))) {
    register_fd();
    d = discretisations()
            .at(file.scene.method.discretisation, "test")
            .make(file.scene, file.method);
    file.finish();
    fv = dynamic_cast<fd::GodunovFv*>(d.get());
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
  double momentum() const { return d->totals(y()).momentum; }
  /// Momentum of the cells of body b, Pa s.
  double body_momentum(int b) const {
    const fd::BodyGrid& g = fv->grid().bodies[b];
    const std::size_t nn = fv->grid().nodes();
    double p = 0;
    for (std::size_t j = g.cell_begin; j < g.cell_end; ++j) {
      p += fv->grid().cell_rho0[j] * fv->grid().cell_dX[j] * y()[nn + j];
    }
    return p;
  }
};

std::string fmt_err(const std::string& what, double t, const FieldError& e, double scale) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%-34s t = %4.0f us: L1 = %.4f %%, overshoot = %.4f %%, "
                "undershoot = %.4f %%, 10-90 width = %.1f spacings",
                what.c_str(), t * 1e6, 100 * e.L1 / scale, 100 * e.overshoot, 100 * e.undershoot,
                e.front_width);
  return buf;
}

std::string input_error(const std::vector<std::string>& sets) {
  try {
    FvRun r(sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// --------------------------------------------------------------------------------------------
// The Riemann solver (fd/fv_riemann.hpp)

TEST(FvRiemann, ImpactTensionAndUniformStates) {
  // Same steel, flyer at 50 m/s on a target at rest: v* = 25 m/s, sigma* = -25 Z (compression,
  // stress positive in tension), one wave each way of strength -25 and -25... as velocity jumps
  // q* - q_l = a (1, Z) with a = -25, q_r - q* = b (1, -Z) with b = -25.
  const fd::AcousticRiemann w = fd::acoustic_riemann(50.0, 0.0, kZ, 0.0, 0.0, kZ);
  EXPECT_DOUBLE_EQ(w.v, 25.0);
  EXPECT_NEAR(w.sigma, -25.0 * kZ, 1e-6);
  EXPECT_DOUBLE_EQ(w.a, -25.0);
  EXPECT_DOUBLE_EQ(w.b, -25.0);
  // A uniform state (here a bar in tension moving at 3 m/s) is left alone.
  const fd::AcousticRiemann u = fd::acoustic_riemann(3.0, 2e8, kZ, 3.0, 2e8, kZ);
  EXPECT_DOUBLE_EQ(u.v, 3.0);
  EXPECT_DOUBLE_EQ(u.sigma, 2e8);
  EXPECT_EQ(u.a, 0.0);
  EXPECT_EQ(u.b, 0.0);
  // Bodies pulled apart (left moving left): the contact solution is tensile.
  EXPECT_GT(fd::acoustic_riemann(-1.0, 0.0, kZ, 0.0, 0.0, kZ).sigma, 0.0);
  // The mirror ghost of a free surface gives sigma* = 0 and v* = v - sigma / Z (right end).
  const fd::AcousticRiemann f = fd::acoustic_riemann(4.0, 1e8, kZ, 4.0, -1e8, kZ);
  EXPECT_EQ(f.sigma, 0.0);
  EXPECT_NEAR(f.v, 4.0 - 1e8 / kZ, 1e-14);
}

TEST(FvRiemann, ImpedanceMismatchMatchesTheExactSolution) {
  // Steel at 50 m/s bonded to aluminium at rest: the face state must be the exact solution's
  // state at the interface just after impact (core/exact.hpp, an independent implementation:
  // wave tracking), and the two waves must decompose the jump with each side's impedance.
  const SceneFile file = read_scene(load_scene_string(kSteelAluminium, "t.yaml", {}));
  const ExactSolution exact(file.scene);
  const double zs = kZ, za = 2700.0 * std::sqrt((76e9 + 4.0 * 26e9 / 3.0) / 2700.0);
  const fd::AcousticRiemann w = fd::acoustic_riemann(50.0, 0.0, zs, 0.0, 0.0, za);
  const double t = 1e-7, X = 1e-5;  // inside both waves' reach on either side
  EXPECT_NEAR(w.v, exact.velocity(X, t), 1e-12 * kImpact);
  EXPECT_NEAR(w.v, exact.velocity(-X, t), 1e-12 * kImpact);
  EXPECT_NEAR(w.sigma, exact.stress(X, t), 1e-12 * kZ * kImpact);
  EXPECT_NEAR(w.sigma, exact.stress(-X, t), 1e-12 * kZ * kImpact);
  EXPECT_NEAR(w.a + w.b, 0.0 - 50.0, 1e-12);                    // velocity jump
  EXPECT_NEAR(zs * w.a - za * w.b, 0.0, 1e-12 * zs * kImpact);  // stress jump (0)
}

// --------------------------------------------------------------------------------------------
// Layout, profile, components

TEST(FvLayout, FacesAreGridNodesCellsCarryVelocityAndStress) {
  FvRun r({});
  const fd::StaggeredGrid& g = r.fv->grid();
  ASSERT_EQ(g.cells(), 960u);
  ASSERT_EQ(g.nodes(), 962u);  // separable: two faces at the interface
  EXPECT_EQ(r.d->size(), 962u + 2 * 960u);
  const auto f = r.d->fields();
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].name, "position");
  EXPECT_EQ(f[0].size, 962u);
  EXPECT_EQ(f[1].name, "velocity");
  EXPECT_EQ(f[1].offset, 962u);
  EXPECT_EQ(f[2].name, "stress");
  EXPECT_EQ(f[2].offset, 962u + 960u);
  EXPECT_EQ(r.d->kick_range().offset, f[1].offset);
  EXPECT_EQ(r.d->kick_range().size, 960u);
  EXPECT_DOUBLE_EQ(r.d->max_stable_dt(r.y0), kSpacing / kC);  // Courant number 1
  EXPECT_TRUE(r.d->needs_post_step());                        // the one-step correction
  EXPECT_EQ(r.fv->limiter(), limiters::TvdLimiter::mc);       // the default
  EXPECT_EQ(r.fv->time_mode(), fd::GodunovFv::Time::one_step);
  // Initial state: each body at its own velocity, stress free, faces at X.
  EXPECT_EQ(r.y0[962 + 159], 50.0);
  EXPECT_EQ(r.y0[962 + 160], 0.0);
  EXPECT_EQ(r.y0[160], 0.0);
  EXPECT_EQ(r.y0[161], 0.0);
  const Totals t = r.d->totals(r.y0);
  EXPECT_NEAR(t.mass, kRho * 0.12, 1e-12 * kRho * 0.12);
  EXPECT_NEAR(t.momentum, kRho * 0.02 * kImpact, 1e-12 * t.momentum);
  EXPECT_EQ(t.strain_energy, 0.0);
}

TEST(FvLayout, OneProfilePointPerCellTilingTheReferenceLength) {
  FvRun r({});
  r.advance(5e-6);
  const auto prof = r.profile();
  ASSERT_EQ(prof.size(), 960u);
  double w = 0;
  const std::size_t nn = r.fv->grid().nodes();
  for (std::size_t j = 0; j < prof.size(); ++j) {
    const ProfilePoint& p = prof[j];
    EXPECT_LT(p.lo, p.hi);
    EXPECT_DOUBLE_EQ(p.X, 0.5 * (p.lo + p.hi));
    EXPECT_TRUE(std::isfinite(p.velocity) && std::isfinite(p.stress) && std::isfinite(p.density));
    // Density from the strain: rho0 / (1 + sigma / M); the cell's current length agrees.
    EXPECT_NEAR(p.density, kRho / (1.0 + p.stress / kM), 1e-9);
    const std::size_t i = r.fv->grid().left_node[j];
    EXPECT_NEAR(r.y()[i + 1] - r.y()[i], (p.hi - p.lo) * kRho / p.density, 1e-15);
    EXPECT_EQ(p.velocity, r.y()[nn + j]);
    w += p.hi - p.lo;
    if (j > 0 && prof[j - 1].body == p.body) {
      EXPECT_EQ(prof[j - 1].hi, p.lo);
    }
  }
  EXPECT_NEAR(w, 0.12, 1e-14);
}

TEST(FvLayout, ComponentsSayWhatWasBuilt) {
  FvRun plain({});
  auto c = plain.d->components();
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0],
            "fv: cell-centred Lagrangian finite volumes, 960 cells, 962 faces, exact "
            "acoustic Riemann solver at every face");
  EXPECT_NE(c[1].find("one_step"), std::string::npos) << c[1];
  EXPECT_NE(c[1].find("limiter mc"), std::string::npos) << c[1];
  EXPECT_NE(c[2].find("contact: separable"), std::string::npos);
  FvRun z({"method.stabilisation=fct", "method.fct.limiter=zalesak", "interfaces=bonded"});
  c = z.d->components();
  ASSERT_EQ(c.size(), 4u);
  EXPECT_NE(c[1].find("limiter lax_wendroff"), std::string::npos) << c[1];
  EXPECT_NE(c[2].find("zalesak"), std::string::npos) << c[2];
  EXPECT_NE(c[3].find("bonded"), std::string::npos) << c[3];
  EXPECT_EQ(z.fv->name(), "fv");
}

// --------------------------------------------------------------------------------------------
// Exactness at Courant number 1: the wave-propagation corrections vanish (1 - nu = 0) and
// Godunov's method shifts each characteristic variable by one cell per step, exactly.

namespace {

struct ExactnessErrors {
  double v = 0, s = 0, x = 0;  ///< m/s, Pa, m
};

/// Runs `steps` steps at Courant 1 and compares every cell with the exact cell average and
/// every face with the exact position.
ExactnessErrors courant_one_errors(FvRun& r, int steps) {
  const double dt = r.d->max_stable_dt(r.y0);
  const double t = steps * dt;
  r.advance(t);
  EXPECT_EQ(r.integ->stats().steps, steps);
  const ExactSolution exact(r.file.scene);
  ExactnessErrors e;
  for (const ProfilePoint& p : r.profile()) {
    e.v = std::max(e.v, std::abs(p.velocity - exact.average(Field::velocity, p.lo, p.hi, t)));
    e.s = std::max(e.s, std::abs(p.stress - exact.average(Field::stress, p.lo, p.hi, t)));
  }
  const fd::StaggeredGrid& g = r.fv->grid();
  for (const fd::BodyGrid& b : g.bodies) {
    for (std::size_t i = b.node_begin; i < b.node_end; ++i) {
      // A body's end face shares X with the next body's: ask the exact solution 1e-10 m inside
      // the face's own body (the error of that, 1e-10 m x strain, is < 4e-13 m).
      const double inward = (i + 1 == b.node_end) ? -1e-10 : 1e-10;
      const double X = g.node_X[i];
      e.x = std::max(e.x, std::abs(r.y()[i] - (exact.position(X + inward, t) - inward)));
    }
  }
  return e;
}

}  // namespace

TEST(FvExactness, CourantOneIsExactThroughImpactReleaseReflectionAndSeparation) {
  // 2000 steps = 38 us: impact, release from the flyer's free end, reflection at the target's
  // free end, and the tension pulse that opens the contact at 30.5 us. Every cell (the initial
  // jump's neighbours included) equals the exact cell average, for every limiter and for
  // Zalesak's FCT. Tolerances: round-off over 2000 steps (c dt / dX = 1 to a few ulps): 1e-8 of
  // the impact velocity and of the stress 25 Z; positions 1e-12 m.
  for (const std::vector<std::string>& sets : std::vector<std::vector<std::string>>{
           {"method.integrator.cfl=1"},
           {"method.integrator.cfl=1", "method.fv.limiter=none"},
           {"method.integrator.cfl=1", "method.fv.limiter=lax_wendroff"},
           {"method.integrator.cfl=1", "method.stabilisation=fct", "method.fct.limiter=zalesak"}}) {
    FvRun r(sets);
    const ExactnessErrors e = courant_one_errors(r, 2000);
    EXPECT_LT(e.v, 1e-8 * kImpact) << sets.back();
    EXPECT_LT(e.s, 1e-8 * kZ * 25.0) << sets.back();
    EXPECT_LT(e.x, 1e-12) << sets.back();
    const double t = 2000 * kSpacing / kC;
    const ExactSolution exact(r.file.scene);
    EXPECT_GT(exact.gap(0, t), 3e-4);  // the contact opened ...
    EXPECT_NEAR(r.fv->gap(0, r.y()), exact.gap(0, t), 1e-12) << sets.back();  // ... exactly
    EXPECT_FALSE(r.fv->contact_closed(0));
  }
}

TEST(FvExactness, BondedBodiesAtCourantOneAreExact) {
  FvRun r({"method.integrator.cfl=1", "interfaces=bonded"});
  EXPECT_EQ(r.fv->grid().nodes(), 961u);  // one shared face
  const ExactnessErrors e = courant_one_errors(r, 2000);
  EXPECT_LT(e.v, 1e-8 * kImpact);
  EXPECT_LT(e.s, 1e-8 * kZ * 25.0);
  EXPECT_LT(e.x, 1e-12);
}

TEST(FvExactness, HeldEndsAtCourantOneAreExactAndTheImpulseIsAccounted) {
  // The driven end sends -10 Z into the bar, the fixed end doubles it (1000 steps = 2.5
  // transits). The boundary impulse equals the momentum change, which is the exact one.
  FvRun r({}, kBar);
  const ExactnessErrors e = courant_one_errors(r, 1000);
  EXPECT_LT(e.v, 1e-8 * 10.0);
  EXPECT_LT(e.s, 1e-8 * kZ * 10.0);
  EXPECT_LT(e.x, 1e-12);
  const double t = 1000 * kSpacing / kC;
  const ExactSolution exact(r.file.scene);
  const double p = r.momentum(), p0 = r.d->totals(r.y0).momentum;
  EXPECT_EQ(p0, 0.0);
  EXPECT_GT(std::abs(p), 1.0);
  EXPECT_NEAR(p, exact.momentum(t), 1e-9 * std::abs(p));
  EXPECT_NEAR(r.d->boundary_impulse(), p - p0, 1e-12 * std::abs(p));
  EXPECT_NEAR(r.y()[0], 10.0 * t, 1e-17);  // the driven face moves at 10 m/s (sum of steps)
  EXPECT_EQ(r.y()[r.fv->grid().nodes() - 1], 0.05);  // the fixed face does not move
}

// --------------------------------------------------------------------------------------------
// Required accuracy on the flyer scene (issue 7): spacing 1.25e-4 m, Courant 0.5, one-step.

namespace {
struct LimiterBand {
  const char* limiter;
  double l1_max_10, l1_max_28;  ///< fraction of the impact speed
  double l1_min_10, l1_min_28;  ///< (bands where the issue names a value)
  bool tvd;
};
}  // namespace

class FvAccuracy : public ::testing::TestWithParam<LimiterBand> {};

TEST_P(FvAccuracy, FlyerVelocityErrorAndBounds) {
  // Bands from the measured values (printed), with a margin of about 15 %:
  //   mc          0.199 %, 0.257 %   issue: <= 0.3 % at both times, no over/undershoot > 0.1 %
  //               (the independent implementation quoted by the issue: 0.23 %, 0.28 %);
  //   none        1.32 %, 2.22 %     issue: "near 1.3 %" (at one transit, 10 us; the diffused
  //               front widens like sqrt(t), so the error at 28 us is larger);
  //   minmod      0.432 %, 0.618 %;  van_leer 0.248 %, 0.324 %;  superbee 0.068 %, 0.062 %;
  //   lax_wendroff 0.80 %, 1.21 %, with 24-25 % overshoot (not TVD: the Gibbs ringing).
  const LimiterBand b = GetParam();
  FvRun r({std::string("method.fv.limiter=") + b.limiter});
  const double p0 = r.momentum();
  for (double t : {10e-6, 28e-6}) {
    r.advance(t);
    const FieldError e = r.error(Field::velocity, t);
    const FieldError s = r.error(Field::stress, t);
    std::printf("%s\n", fmt_err(std::string("fv ") + b.limiter, t, e, kImpact).c_str());
    std::printf("%s\n",
                fmt_err(std::string("fv ") + b.limiter + " (stress)", t, s, kZ * 25.0).c_str());
    const bool early = t < 20e-6;
    EXPECT_LE(e.L1 / kImpact, early ? b.l1_max_10 : b.l1_max_28) << b.limiter;
    EXPECT_GE(e.L1 / kImpact, early ? b.l1_min_10 : b.l1_min_28) << b.limiter;
    if (b.tvd) {
      EXPECT_LE(e.overshoot, 1e-3) << b.limiter;
      EXPECT_LE(e.undershoot, 1e-3) << b.limiter;
      EXPECT_LE(s.overshoot, 1e-3) << b.limiter;
      EXPECT_LE(s.undershoot, 1e-3) << b.limiter;
    } else {
      EXPECT_GT(e.overshoot, 0.10) << b.limiter;  // Lax-Wendroff rings
    }
    EXPECT_NEAR(r.momentum(), p0, 1e-12 * p0) << b.limiter;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Limiters, FvAccuracy,
    ::testing::Values(LimiterBand{"mc", 0.0023, 0.0030, 0.0, 0.0, true},
                      LimiterBand{"none", 0.0145, 0.0250, 0.0120, 0.0200, true},
                      LimiterBand{"minmod", 0.0050, 0.0071, 0.0, 0.0, true},
                      LimiterBand{"van_leer", 0.0029, 0.0037, 0.0, 0.0, true},
                      LimiterBand{"superbee", 0.0008, 0.0008, 0.0, 0.0, true},
                      LimiterBand{"lax_wendroff", 0.0095, 0.0140, 0.0, 0.0, false}),
    [](const ::testing::TestParamInfo<LimiterBand>& param_info) {
      return std::string(param_info.param.limiter);
    });

TEST(FvAccuracy, LimitersRankFromCompressiveToDiffusive) {
  // On this contact-type front: superbee < mc < van_leer < minmod < none, at both times.
  std::vector<double> l1_10, l1_28;
  for (const char* l : {"superbee", "mc", "van_leer", "minmod", "none"}) {
    FvRun r({std::string("method.fv.limiter=") + l});
    r.advance(10e-6);
    l1_10.push_back(r.error(Field::velocity, 10e-6).L1);
    r.advance(28e-6);
    l1_28.push_back(r.error(Field::velocity, 28e-6).L1);
  }
  for (std::size_t k = 1; k < l1_10.size(); ++k) {
    EXPECT_LT(l1_10[k - 1], l1_10[k]) << k;
    EXPECT_LT(l1_28[k - 1], l1_28[k]) << k;
  }
}

// --------------------------------------------------------------------------------------------
// FCT on the finite volumes

class FvFct : public ::testing::TestWithParam<const char*> {};

TEST_P(FvFct, FlyerWithFct) {
  // Measured (printed), Courant 0.5, high-order step Lax-Wendroff:
  //   zalesak (characteristic)  L1 0.354 %, 0.520 %; no over/undershoot;
  //   widened filter            L1 0.182 %, 0.231 %; over/undershoot <= 0.015 %;
  //   boris_book filter         L1 0.167 %, 0.219 %; overshoot 0.55 %, undershoot 0.51 %.
  // Bands: 15 % above the measured L1; bounds 0.1 % (zalesak, widened), 1 % (boris_book: eq. 9
  // leaves ripples, as on the FD scheme).
  const std::string limiter = GetParam();
  FvRun r({"method.stabilisation=fct", "method.fct.limiter=" + limiter});
  const double p0 = r.momentum();
  for (double t : {10e-6, 28e-6}) {
    r.advance(t);
    const FieldError e = r.error(Field::velocity, t);
    std::printf("%s\n", fmt_err("fv fct " + limiter, t, e, kImpact).c_str());
    const bool early = t < 20e-6;
    if (limiter == "zalesak") {
      EXPECT_LE(e.L1 / kImpact, early ? 0.0041 : 0.0060);
    } else {
      EXPECT_LE(e.L1 / kImpact, early ? 0.0021 : 0.0027) << limiter;
    }
    const double bound = limiter == "boris_book" ? 0.01 : 1e-3;
    EXPECT_LE(e.overshoot, bound) << limiter;
    EXPECT_LE(e.undershoot, bound) << limiter;
    EXPECT_NEAR(r.momentum(), p0, 1e-12 * p0) << limiter;
  }
  EXPECT_EQ(r.d->stats().corrections, r.integ->stats().steps);
}

INSTANTIATE_TEST_SUITE_P(Limiters, FvFct, ::testing::Values("zalesak", "widened", "boris_book"));

TEST(FvFct, ZalesakOnConservedVariablesOvershoots) {
  // Why the default is characteristic (fv_godunov.hpp): limiting velocity and stress
  // separately lets the next Godunov step mix them into new extrema (measured 0.39 %, 0.94 %
  // overshoot), which the characteristic limiting does not (0, FvFct above).
  FvRun r({"method.stabilisation=fct", "method.fct.limiter=zalesak",
           "method.fv.zalesak_variables=conserved"});
  r.advance(28e-6);
  const FieldError e = r.error(Field::velocity, 28e-6);
  std::printf("%s\n", fmt_err("fv fct zalesak (conserved)", 28e-6, e, kImpact).c_str());
  EXPECT_GT(e.overshoot, 2e-3);
  EXPECT_LT(e.overshoot, 0.02);
}

TEST(FvFct, ZalesakWithTheFirstOrderFluxAsHighOrderIsGodunov) {
  // High order = low order (limiter none): no antidiffusion, the Godunov result exactly.
  FvRun z({"method.stabilisation=fct", "method.fct.limiter=zalesak", "method.fv.limiter=none"});
  FvRun g({"method.fv.limiter=none"});
  z.advance(10e-6);
  g.advance(10e-6);
  for (std::size_t i = 0; i < z.y().size(); ++i) ASSERT_EQ(z.y()[i], g.y()[i]) << i;
}

// --------------------------------------------------------------------------------------------
// The semi-discrete form under the Runge-Kutta integrators

TEST(FvSemiDiscrete, RungeKuttaIntegratorsMeetTheirBands) {
  // Godunov flux of MUSCL traces (mc slopes), Courant 0.5. Measured: ssprk2 0.353 %, 0.495 %;
  // ssprk3 0.308 %, 0.426 %; no over/undershoot (SSP methods keep the TVD property of the
  // forward-Euler step for cfl <= 1/2). Less accurate than the one-step wave-propagation form
  // (0.20 %, 0.26 %) at 2-3 times its cost per step. Bands: 15 % above measured.
  struct Case {
    const char* integrator;
    int stages;
    double l1_10, l1_28;
  };
  for (const Case& c : {Case{"ssprk2", 2, 0.0041, 0.0057}, Case{"ssprk3", 3, 0.0036, 0.0049}}) {
    FvRun r(
        {"method.fv.time=semi_discrete", std::string("method.integrator.name=") + c.integrator});
    EXPECT_EQ(r.fv->time_mode(), fd::GodunovFv::Time::semi_discrete);
    const double p0 = r.momentum();
    for (double t : {10e-6, 28e-6}) {
      r.advance(t);
      const FieldError e = r.error(Field::velocity, t);
      std::printf(
          "%s\n",
          fmt_err(std::string("fv semi_discrete mc ") + c.integrator, t, e, kImpact).c_str());
      EXPECT_LE(e.L1 / kImpact, t < 20e-6 ? c.l1_10 : c.l1_28) << c.integrator;
      EXPECT_LE(e.overshoot, 1e-3) << c.integrator;
      EXPECT_LE(e.undershoot, 1e-3) << c.integrator;
      EXPECT_NEAR(r.momentum(), p0, 1e-12 * p0) << c.integrator;
    }
    EXPECT_EQ(r.d->stats().rhs_evals, c.stages * r.integ->stats().steps) << c.integrator;
  }
}

TEST(FvSemiDiscrete, FirstOrderIsTheSameOperatorAsTheOneStepGodunov) {
  // With limiter none the semi-discrete rhs is Godunov's, so under forward Euler the two modes
  // give the same state, bit for bit.
  FvRun a({"method.fv.limiter=none"});
  FvRun b({"method.fv.limiter=none", "method.fv.time=semi_discrete"});
  a.advance(20e-6);
  b.advance(20e-6);
  for (std::size_t i = 0; i < a.y().size(); ++i) ASSERT_EQ(a.y()[i], b.y()[i]) << i;
}

TEST(FvSemiDiscrete, PostStepFilterUnderSsprk3) {
  // The paper's widened filter after each SSPRK3 step of the central (lax_wendroff) form.
  // Measured: L1 0.35 %, 0.48 %; over/undershoot <= 0.07 %.
  FvRun r({"method.fv.time=semi_discrete", "method.integrator.name=ssprk3",
           "method.stabilisation=fct"});
  EXPECT_EQ(r.fv->limiter(), limiters::TvdLimiter::lax_wendroff);
  const double p0 = r.momentum();
  for (double t : {10e-6, 28e-6}) {
    r.advance(t);
    const FieldError e = r.error(Field::velocity, t);
    std::printf("%s\n", fmt_err("fv semi_discrete ssprk3 fct widened", t, e, kImpact).c_str());
    EXPECT_LE(e.L1 / kImpact, t < 20e-6 ? 0.0041 : 0.0056);
    EXPECT_LE(e.overshoot, 1e-3);
    EXPECT_LE(e.undershoot, 1e-3);
    EXPECT_NEAR(r.momentum(), p0, 1e-12 * p0);
  }
}

// --------------------------------------------------------------------------------------------
// The one-step form and its integrator

TEST(FvOneStep, OneRhsPerStepAndTheCorrectionDoesNotDependOnTheCache) {
  // post_step reuses the faces of the forward-Euler rhs; if anything else called rhs in
  // between it recomputes them from y_old: the result must be the same.
  FvRun r({});
  r.advance(3e-6);
  EXPECT_EQ(r.d->stats().rhs_evals, r.integ->stats().steps);
  std::vector<double> y(r.y().begin(), r.y().end()), other(y.size(), 0.0);
  const double t = 3e-6, dt = 0.5 * r.d->max_stable_dt(y);
  // The integrator's own step.
  r.advance(t + dt);
  const std::vector<double> stepped(r.y().begin(), r.y().end());
  // By hand, with an extra rhs of another state in between.
  FvRun h({});
  h.advance(3e-6);
  std::vector<double> f(y.size()), y_new(y.size());
  h.d->rhs(t, y, f);
  for (std::size_t i = 0; i < y.size(); ++i) y_new[i] = y[i] + dt * f[i];
  h.d->rhs(t, h.y0, other);  // invalidates the cached faces
  h.d->post_step(t + dt, dt, y, y_new);
  for (std::size_t i = 0; i < y.size(); ++i) {
    ASSERT_NEAR(y_new[i], stepped[i], 1e-13 * (std::abs(stepped[i]) + 1e-3)) << i;
  }
}

TEST(FvOneStep, CorrectionVanishesForTheFirstOrderMethod) {
  // limiter none: post_step adds nothing to the forward-Euler Godunov step (no contact event).
  FvRun r({"method.fv.limiter=none", "interfaces=bonded"});
  r.advance(2e-6);
  std::vector<double> y(r.y().begin(), r.y().end()), f(y.size()), y_new(y.size());
  const double dt = 0.5 * r.d->max_stable_dt(y);
  r.d->rhs(2e-6, y, f);
  for (std::size_t i = 0; i < y.size(); ++i) y_new[i] = y[i] + dt * f[i];
  const std::vector<double> fe = y_new;
  r.d->post_step(2e-6 + dt, dt, y, y_new);
  for (std::size_t i = 0; i < y.size(); ++i) ASSERT_EQ(y_new[i], fe[i]) << i;
}

// --------------------------------------------------------------------------------------------
// Conservation

TEST(FvConservation, MomentumWithFreeEndsForEveryMode) {
  // Every face flux enters its two cells with opposite signs (closed contacts: faces L and R
  // are bit-identical), free faces carry exactly sigma = 0, FCT fluxes act on rho0 dX v and on
  // dX sigma / M: the total momentum is conserved to round-off through impact, release and
  // separation (40 us).
  for (const std::vector<std::string>& sets : std::vector<std::vector<std::string>>{
           {"method.fv.limiter=mc"},
           {"method.fv.limiter=superbee", "interfaces=bonded"},
           {"method.fv.limiter=lax_wendroff"},
           {"method.stabilisation=fct", "method.fct.limiter=zalesak"},
           {"method.stabilisation=fct", "method.fct.limiter=zalesak",
            "method.fv.zalesak_variables=conserved"},
           {"method.stabilisation=fct", "method.fct.limiter=widened"},
           {"method.stabilisation=fct", "method.fct.limiter=boris_book", "interfaces=bonded"},
           {"method.fv.time=semi_discrete", "method.integrator.name=ssprk3"},
           {"method.fv.time=semi_discrete", "method.integrator.name=ssprk2",
            "method.stabilisation=fct"},
           {"bodies.0.from=-0.0201", "bodies.0.to=-0.0001"}}) {
    FvRun r(sets);
    const Totals t0 = r.d->totals(r.y0);
    r.advance(40e-6);
    const Totals t1 = r.d->totals(r.y());
    EXPECT_NEAR(t1.momentum, t0.momentum, 1e-12 * t0.momentum) << sets[0];
    EXPECT_EQ(t1.mass, t0.mass);
    EXPECT_EQ(r.d->boundary_impulse(), 0.0);
    // The schemes are dissipative: no energy growth.
    EXPECT_LE(t1.energy(), t0.energy() * (1 + 1e-12)) << sets[0];
  }
}

TEST(FvConservation, FacePositionsAgreeWithTheStrains) {
  // x_{j+1/2} - x_{j-1/2} = dX_j (1 + sigma_j / M_j): the face positions integrate the same
  // face velocities as the strains (Zalesak: the limited ones); after the post-step filter the
  // interior faces are re-summed.
  for (const std::vector<std::string>& sets : std::vector<std::vector<std::string>>{
           {},
           {"method.stabilisation=fct", "method.fct.limiter=zalesak"},
           {"method.stabilisation=fct", "method.fct.limiter=widened"},
           {"method.fv.time=semi_discrete", "method.integrator.name=ssprk3"}}) {
    FvRun r(sets);
    r.advance(12e-6);
    const fd::StaggeredGrid& g = r.fv->grid();
    const std::size_t nn = g.nodes(), nc = g.cells();
    double worst = 0;
    for (std::size_t j = 0; j < nc; ++j) {
      const std::size_t i = g.left_node[j];
      const double len = r.y()[i + 1] - r.y()[i];
      worst =
          std::max(worst, std::abs(len - g.cell_dX[j] * (1 + r.y()[nn + nc + j] / g.cell_M[j])));
    }
    // Round-off of positions ~ 0.1 m over ~ 500 steps, against elongations dX eps ~ 2e-8 m.
    EXPECT_LT(worst, 1e-14) << (sets.empty() ? "mc" : sets.back());  // m
  }
}

// --------------------------------------------------------------------------------------------
// Contact at separable interfaces

TEST(FvContact, FlyerStopsAndSeparatesWhenThePulseReturns) {
  // Courant 0.5: the release stops the flyer at 6.1 us; the interface then carries no stress
  // (exactly: so round-off tension may open it, by picometres) until the tension pulse returns
  // at 30.5 us and throws the target's face off: gap 3.046e-4 m at 40 us (exact). Tolerances:
  // the flyer keeps < 0.1 % of the initial momentum; gap < 1 nm at 28 us, within 0.5 % of
  // exact at 40 us (measured: to 6 digits).
  for (const char* lim : {"mc", "none"}) {
    FvRun r({std::string("method.fv.limiter=") + lim});
    const ExactSolution exact(r.file.scene);
    const double p0 = r.momentum();
    r.advance(28e-6);
    EXPECT_GE(r.fv->gap(0, r.y()), 0.0) << lim;
    EXPECT_LT(r.fv->gap(0, r.y()), 1e-9) << lim;
    EXPECT_LT(std::abs(r.body_momentum(0)), 1e-3 * p0) << lim;
    r.advance(40e-6);
    std::printf("fv %-4s flyer momentum / initial at 40 us: %.2e; gap %.5e m (exact %.5e m)\n", lim,
                r.body_momentum(0) / p0, r.fv->gap(0, r.y()), exact.gap(0, 40e-6));
    EXPECT_FALSE(r.fv->contact_closed(0)) << lim;
    EXPECT_NEAR(r.fv->gap(0, r.y()), exact.gap(0, 40e-6), 5e-3 * exact.gap(0, 40e-6)) << lim;
    EXPECT_NEAR(r.momentum(), p0, 1e-12 * p0) << lim;
  }
}

TEST(FvContact, BodiesApartCloseWithinAStepAndImpact) {
  // The flyer starts 0.1 mm away: free flight is exact (no force), the gap closes at 2 us inside
  // a step (the closing time is resolved in the step), then the same impact follows, 2 us late:
  // at 12 us the same accuracy as the touching flyer at 10 us (mc: <= 0.3 %, no overshoot).
  FvRun r({"bodies.0.from=-0.0201", "bodies.0.to=-0.0001"});
  const ExactSolution exact(r.file.scene);
  const double p0 = r.momentum();
  r.advance(1e-6);
  EXPECT_NEAR(r.fv->gap(0, r.y()), exact.gap(0, 1e-6), 1e-15);
  EXPECT_EQ(r.body_momentum(1), 0.0);
  EXPECT_FALSE(r.fv->contact_closed(0));
  r.advance(5e-6);
  EXPECT_EQ(r.fv->gap(0, r.y()), 0.0);  // closed, in compression
  EXPECT_TRUE(r.fv->contact_closed(0));
  r.advance(12e-6);
  EXPECT_GE(r.fv->gap(0, r.y()), 0.0);  // no stress after 8.1 us: closed up to picometres
  EXPECT_LT(r.fv->gap(0, r.y()), 1e-9);
  EXPECT_NEAR(r.momentum(), p0, 1e-12 * p0);
  const FieldError e = r.error(Field::velocity, 12e-6);
  std::printf("%s\n", fmt_err("fv mc, bodies apart", 12e-6, e, kImpact).c_str());
  EXPECT_LT(e.L1 / kImpact, 0.003);
  EXPECT_LT(e.overshoot, 1e-3);
  EXPECT_LT(e.undershoot, 1e-3);
}

TEST(FvContact, TouchingBodiesMovingApartDoNotStick) {
  FvRun r({"bodies.0.velocity=-50"});
  const double p0 = r.momentum();
  r.advance(10e-6);
  EXPECT_NEAR(r.fv->gap(0, r.y()), 50 * 10e-6, 1e-15);
  EXPECT_EQ(r.body_momentum(0), p0);
  EXPECT_EQ(r.body_momentum(1), 0.0);
  const std::size_t nn = r.fv->grid().nodes();
  for (std::size_t j = 0; j < r.fv->grid().cells(); ++j) {
    ASSERT_EQ(r.y()[nn + j], j < 160 ? -50.0 : 0.0) << j;
  }
}

// --------------------------------------------------------------------------------------------
// Bonded material interface

TEST(FvBonded, ImpedanceMismatchAgainstTheExactSolution) {
  // Steel bonded to aluminium: reflection and transmission at the interface face come out of
  // the impedance-weighted Riemann solution. Measured at 10 us: mc L1 0.257 %, superbee
  // 0.094 %, none 1.65 %; no over/undershoot for the TVD limiters.
  struct Case {
    const char* limiter;
    double l1_max;
  };
  for (const Case& c : {Case{"mc", 0.0030}, Case{"superbee", 0.0011}, Case{"none", 0.019}}) {
    FvRun r({std::string("method.fv.limiter=") + c.limiter}, kSteelAluminium);
    const double p0 = r.momentum();
    r.advance(10e-6);
    const FieldError e = r.error(Field::velocity, 10e-6);
    std::printf("%s\n",
                fmt_err(std::string("fv steel|aluminium ") + c.limiter, 10e-6, e, kImpact).c_str());
    EXPECT_LT(e.L1 / kImpact, c.l1_max) << c.limiter;
    EXPECT_LT(e.overshoot, 1e-3) << c.limiter;
    EXPECT_LT(e.undershoot, 1e-3) << c.limiter;
    EXPECT_NEAR(r.momentum(), p0, 1e-12 * p0);
  }
}

TEST(FvBonded, TransmissionBasedLimiterAtAnImpedanceRatioOf400) {
  // Rubber | a very light, stiff layer | rubber (impedance ratio about 400, wave speeds 240
  // apart): the limiter's theta compares the part of the upwind wave that an interface
  // transmits into this face's family (Fogarty & LeVeque 1999). With the plain ratio of
  // velocity strengths the TVD limiters oscillated by several times the jump (found by
  // fuzzing; measured: minmod overshoot 455 %, van Leer undershoot 736 %, mc 851 %); with the
  // transmission-based theta minmod and van Leer are clean and mc's first-time undershoot is
  // 53 % (0 at the second time).
  const std::string scene = R"(scene: light_layer
materials:
  rubber: {model: linear_elastic, density: 1000, bulk_modulus: 2.0e9, shear_modulus: 1.0e6}
  light: {model: linear_elastic, density: 0.01, bulk_modulus: 1.0e9, shear_modulus: 1.0e8}
bodies:
  - {name: flyer, material: rubber, from: -2.0e-5, to: -1.0e-5, velocity: 10}
  - {name: layer, material: light, from: -1.0e-5, to: 0.0}
  - {name: target, material: rubber, from: 0.0, to: 2.0e-5}
interfaces: bonded
output: {times: [5e-9, 1e-8]}
method:
  discretisation: fv
  spacing: 2.5e-7
  integrator: {name: forward_euler, cfl: 0.9}
)";
  struct Case {
    const char* limiter;
    double bound;  // largest over- and undershoot allowed, fraction of the jump
  };
  for (const Case& c : {Case{"minmod", 1e-3}, Case{"van_leer", 1e-3}, Case{"mc", 0.6}}) {
    FvRun r({std::string("method.fv.limiter=") + c.limiter}, scene);
    for (double t : {5e-9, 1e-8}) {
      r.advance(t);
      const FieldError e = r.error(Field::velocity, t);
      std::printf("%s\n", fmt_err(std::string("fv rubber|light|rubber ") + c.limiter, t, e, 10.0).c_str());
      EXPECT_LT(e.overshoot, c.bound) << c.limiter << " t = " << t;
      EXPECT_LT(e.undershoot, c.bound) << c.limiter << " t = " << t;
    }
  }
}

// --------------------------------------------------------------------------------------------
// Parameters

TEST(FvParams, DefaultsAreResolved) {
  FvRun r({});
  std::string yaml = r.file.resolved_yaml();
  for (const char* key : {"limiter: mc", "time: one_step", "zalesak_variables: characteristic"}) {
    EXPECT_NE(yaml.find(key), std::string::npos) << key << "\n" << yaml;
  }
  FvRun f({"method.stabilisation=fct"});
  yaml = f.file.resolved_yaml();
  for (const char* key : {"limiter: lax_wendroff", "limiter: widened", "diffusion: 0.125"}) {
    EXPECT_NE(yaml.find(key), std::string::npos) << key << "\n" << yaml;
  }
  EXPECT_TRUE(r.file.warnings().empty());
}

TEST(FvParams, BadInputIsAnInputErrorNamingTheKey) {
  // The one-step form refuses integrators whose step is not forward Euler's, with the fix.
  std::string e = input_error({"method.integrator.name=leapfrog"});
  EXPECT_NE(e.find("method.fv.time"), std::string::npos) << e;
  EXPECT_NE(e.find("forward_euler"), std::string::npos) << e;
  EXPECT_NE(e.find("semi_discrete"), std::string::npos) << e;
  e = input_error({"method.integrator.name=ssprk3"});
  EXPECT_NE(e.find("method.fv.time"), std::string::npos) << e;
  // At a line of the file: the integrator's, where the scene has no fv block (it had none;
  // outside sweep 10), or the fv block's time key.
  EXPECT_TRUE(std::regex_search(e, std::regex(R"(test_fv\.yaml:[0-9]+: method\.integrator: with )"
                                              R"(method\.fv\.time one_step)")))
      << e;
  // Zalesak needs the one-step fluxes.
  e = input_error({"method.fv.time=semi_discrete", "method.integrator.name=ssprk3",
                   "method.stabilisation=fct", "method.fct.limiter=zalesak"});
  EXPECT_NE(e.find("zalesak"), std::string::npos) << e;
  // No artificial viscosity.
  e = input_error({"method.stabilisation=viscosity"});
  EXPECT_NE(e.find("method.stabilisation"), std::string::npos) << e;
  // Unknown names list the alternatives; unknown keys are errors.
  e = input_error({"method.fv.limiter=vanleer"});
  EXPECT_NE(e.find("method.fv.limiter"), std::string::npos) << e;
  EXPECT_NE(e.find("van_leer"), std::string::npos) << e;
  e = input_error({"method.fv.time=rk"});
  EXPECT_NE(e.find("semi_discrete"), std::string::npos) << e;
  e = input_error({"method.fv.order=2"});
  EXPECT_NE(e.find("method.fv"), std::string::npos) << e;
  e = input_error({"method.stabilisation=fct", "method.fct.limiter=mc"});
  EXPECT_NE(e.find("method.fct.limiter"), std::string::npos) << e;
}

TEST(FvParams, ForwardEulerOnTheSemiDiscreteFormWarnsAboveHalf) {
  // Forward Euler + MUSCL is TVD only for cfl <= 1/2 (measured: blows up at 0.75).
  FvRun ok({"method.fv.time=semi_discrete", "method.integrator.cfl=0.5"});
  EXPECT_TRUE(ok.file.warnings().empty());
  FvRun bad({"method.fv.time=semi_discrete", "method.integrator.cfl=0.75"});
  ASSERT_EQ(bad.file.warnings().size(), 1u);
  EXPECT_NE(bad.file.warnings()[0].find("cfl <= 0.5"), std::string::npos);
  bad.advance(10e-6);
  double vmax = 0;
  for (std::size_t j = 0; j < bad.fv->grid().cells(); ++j)
    vmax = std::max(vmax, std::abs(bad.y()[bad.fv->grid().nodes() + j]));
  EXPECT_GT(vmax, 1e3);  // the warning is right
}

TEST(FvParams, LaxWendroffSlopesWarnWhereTheIntegratorLeavesTheImaginaryAxis) {
  // Semi-discrete with phi = 1 is the central scheme (eigenvalues -+i c/dX sin(k dX)):
  // ssprk3 is stable to cfl sqrt(3), ssprk2 at none (|R(i y)|^2 = 1 + y^4 / 4). With FCT the
  // filter had held ssprk2's growth back as stress overshoots of 10-55 x the largest jump, at
  // status 0 (a sweep of unseen FV scenes, 2026-12-18).
  const auto warnings = [](const std::string& integ, const std::string& cfl,
                           const std::string& stab) {
    FvRun r({"method.fv.time=semi_discrete", "method.fv.limiter=lax_wendroff",
             "method.integrator.name=" + integ, "method.integrator.cfl=" + cfl,
             "method.stabilisation=" + stab});
    return r.d->integrator_warnings(*r.integ, r.file.scene.method.integrator.cfl);
  };
  auto w = warnings("ssprk2", "0.2", "none");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("method.fv.limiter: lax_wendroff slopes make the semi-discrete form the "
                      "central scheme"),
            std::string::npos)
      << w[0];
  EXPECT_NE(w[0].find("|R(i y)| = 1.0002 per step at y = 0.2"), std::string::npos) << w[0];
  w = warnings("ssprk2", "0.5", "fct");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("the FCT filter can hold the growth back"), std::string::npos) << w[0];
  EXPECT_TRUE(warnings("ssprk3", "1.7", "none").empty());
  EXPECT_EQ(warnings("ssprk3", "1.75", "none").size(), 1u);
  EXPECT_EQ(warnings("forward_euler", "0.1", "none").size(), 1u);
  // The TVD limiters and the one-step form are not the central scheme.
  FvRun mc({"method.fv.time=semi_discrete", "method.fv.limiter=mc",
            "method.integrator.name=ssprk2"});
  EXPECT_TRUE(mc.d->integrator_warnings(*mc.integ, 0.5).empty());
  // The warning is right: ssprk2 on the central scheme blows up (the flyer, 60 us).
  FvRun bad({"method.fv.time=semi_discrete", "method.fv.limiter=lax_wendroff",
             "method.integrator.name=ssprk2", "method.integrator.cfl=0.5"});
  bad.advance(60e-6);
  double vmax = 0;
  for (std::size_t j = 0; j < bad.fv->grid().cells(); ++j)
    vmax = std::max(vmax, std::abs(bad.y()[bad.fv->grid().nodes() + j]));
  EXPECT_GT(vmax, 1e3);
}

// A separable interface that stays closed carries the wave as a bonded one: with the paper's
// post-step filter the two bodies are then one chain. As separate chains their closed ends
// were diffused every step and never antidiffused, and a PMMA flyer on steel sent a wave
// train of 128 % / 153 % stress over- and undershoot into the steel at Courant 0.1 (a sweep
// of unseen scenes, 2026-12-18); the bonded scene, the same high-order step, had 0 / 0.9 %.
TEST(FvFct, AClosedSeparableInterfaceIsFilteredAsABondedOne) {
  const std::string pmma_on_steel = R"(scene: pmma_on_steel
materials:
  pmma:  {model: linear_elastic, density: 1180, bulk_modulus: 5.1e9, shear_modulus: 1.7e9}
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: flyer,  material: pmma,  from: -0.02, to: 0.0, velocity: 10}
  - {name: target, material: steel, from: 0.0,   to: 0.06}
interfaces: separable
output: {times: [5e-6]}
method:
  discretisation: fv
  spacing: 5e-4
  integrator: {name: ssprk3, cfl: 0.1}
  stabilisation: fct
  fct: {limiter: boris_book}
  fv: {time: semi_discrete}
)";
  for (const std::string time : {"semi_discrete", "one_step"}) {
    std::vector<std::string> sets = {"method.fv.time=" + time};
    if (time == "one_step") sets.push_back("method.integrator.name=forward_euler");
    FvRun separable(sets, pmma_on_steel);
    sets.push_back("interfaces=bonded");
    FvRun bonded(sets, pmma_on_steel);
    separable.advance(5e-6);  // the contact closes at the impact and opens after about 16 us
    bonded.advance(5e-6);
    ASSERT_TRUE(separable.fv->contact_closed(0)) << time;
    const std::size_t nc = separable.fv->grid().cells();
    ASSERT_EQ(bonded.fv->grid().cells(), nc);
    // Velocity and stress, cell by cell, relative to their scales (m/s, Pa).
    const auto sv = separable.y().subspan(separable.fv->grid().nodes());
    const auto bv = bonded.y().subspan(bonded.fv->grid().nodes());
    double worst = 0;
    for (std::size_t j = 0; j < nc; ++j) {
      worst = std::max(worst, std::abs(sv[j] - bv[j]) / 10.0);
      worst = std::max(worst, std::abs(sv[nc + j] - bv[nc + j]) / 3e7);
    }
    EXPECT_LT(worst, 1e-9) << time;
    const ExactSolution exact(separable.file.scene);
    const FieldError e = measure_error(separable.profile(), exact, Field::stress, 5e-6, 5e-4);
    EXPECT_LT(e.overshoot, 0.02) << time;
    EXPECT_LT(e.undershoot, 0.02) << time;
  }
}

TEST(FvParams, SuperbeeUnderThePostStepFilterWarnsAndGrows) {
  // fd/fv_godunov.cpp: superbee under the post-step filter (boris_book, widened) grows over long
  // runs at every Courant number (an outside sweep, 2026-12-18); other TVD limiters and
  // Zalesak's FCT do not, and get no such warning. A copper bar on a fixed end, 76 transits.
  const std::string bar = R"(scene: bar
materials:
  copper: {model: linear_elastic, density: 8960, bulk_modulus: 140e9, shear_modulus: 48e9}
bodies:
  - {name: b, material: copper, from: 0.0, to: 0.01, velocity: -10}
boundaries: {left: fixed, right: free}
end_time: 160e-6
method:
  discretisation: fv
  spacing: 5e-5
  integrator: {name: forward_euler, cfl: 0.4}
  stabilisation: fct
  fv: {limiter: superbee}
  fct: {limiter: boris_book}
)";
  const auto warns = [&](const std::vector<std::string>& sets) {
    FvRun r(sets, bar);
    for (const std::string& w : r.file.warnings()) {
      if (w.find("superbee under the post-step FCT filter") != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(warns({}));
  EXPECT_TRUE(warns({"method.fct.limiter=widened"}));
  EXPECT_TRUE(warns({"method.fv.time=semi_discrete", "method.integrator.name=ssprk3"}));
  EXPECT_FALSE(warns({"method.fct.limiter=zalesak"}));
  EXPECT_FALSE(warns({"method.fv.limiter=mc"}));
  EXPECT_FALSE(warns({"method.stabilisation=none"}));
  // What it warns about: superbee's energy grows past the run loop's limit, mc's decays.
  const auto run = [&](const std::string& limiter) {
    Simulation sim = build_simulation(read_scene(
        load_scene_string(bar, "bar.yaml", {"method.fv.limiter=" + limiter})));
    return run_simulation(sim, RunOptions{"", true});
  };
  const RunResult superbee = run("superbee");
  EXPECT_EQ(superbee.exit_status, kExitNumerical) << superbee.status;
  const RunResult mc = run("mc");
  EXPECT_EQ(mc.status, "completed") << mc.message;
  EXPECT_LT(mc.summary["conservation"]["energy_relative_change"].get<double>(), 0.0);
}

TEST(FvParams, PostStepFctFilterWarnsAboveItsGridScaleBound) {
  // One-step update + the filter's diffusion eta1 = 1/8 (fd/fv_godunov.cpp): stable only for
  // cfl <= sqrt(1 - 2 eta1) = 0.866 with the Lax-Wendroff correction (the default under FCT)
  // and cfl <= 1 - 2 eta1 = 0.75 with a TVD limiter; Zalesak's limiter has no such bound.
  const auto vmax_after = [](FvRun& r, double t) {
    r.advance(t);
    double vmax = 0;
    for (std::size_t j = 0; j < r.fv->grid().cells(); ++j)
      vmax = std::max(vmax, std::abs(r.y()[r.fv->grid().nodes() + j]));
    return vmax;
  };
  const std::vector<std::string> fct = {"method.stabilisation=fct", "method.fct.limiter=widened"};
  const auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.end(), fct.begin(), fct.end());
    return extra;
  };
  FvRun lw_ok(with({"method.integrator.cfl=0.85"}));
  EXPECT_TRUE(lw_ok.file.warnings().empty());
  EXPECT_LT(vmax_after(lw_ok, 20e-6), 60.0);  // bounded: the impact speed is 50 m/s
  FvRun lw_bad(with({"method.integrator.cfl=0.9"}));
  ASSERT_EQ(lw_bad.file.warnings().size(), 1u);
  EXPECT_NE(lw_bad.file.warnings()[0].find("sqrt(1 - 2 eta1) = 0.866"), std::string::npos)
      << lw_bad.file.warnings()[0];
  EXPECT_GT(vmax_after(lw_bad, 20e-6), 1e3);  // the warning is right
  FvRun mc_ok(with({"method.fv.limiter=mc", "method.integrator.cfl=0.75"}));
  EXPECT_TRUE(mc_ok.file.warnings().empty());
  FvRun mc_bad(with({"method.fv.limiter=mc", "method.integrator.cfl=0.8"}));
  ASSERT_EQ(mc_bad.file.warnings().size(), 1u);
  EXPECT_NE(mc_bad.file.warnings()[0].find("1 - 2 eta1 = 0.75"), std::string::npos);
  EXPECT_GT(vmax_after(mc_bad, 20e-6), 1e3);
  FvRun zalesak({"method.stabilisation=fct", "method.fct.limiter=zalesak", "method.integrator.cfl=1"});
  EXPECT_TRUE(zalesak.file.warnings().empty());
}

// FV's Zalesak FCT takes its two fluxes from the step (Godunov, Lax-Wendroff): the filter's
// coefficients and form do nothing there, and setting them is warned about, key by key
// (outside sweep 8: bitwise the same profiles, unwarned). Without them, no warning.
TEST(FvFct, ZalesakWarnsAboutTheFilterKeysItDoesNotUse) {
  const std::vector<std::string> base = {"method.stabilisation=fct", "method.fct.limiter=zalesak",
                                         "method.integrator.cfl=0.8"};
  FvRun plain(base);
  EXPECT_TRUE(plain.file.warnings().empty());
  std::vector<std::string> sets = base;
  for (const char* k : {"method.fct.diffusion=0.02", "method.fct.antidiffusion=0.3",
                        "method.fct.coefficients=lcpfct", "method.fct.form=explicit"}) {
    sets.push_back(k);
  }
  FvRun with(sets);
  const auto& w = with.file.warnings();
  ASSERT_EQ(w.size(), 4u);
  for (const char* k : {"method.fct.diffusion", "method.fct.antidiffusion",
                        "method.fct.coefficients", "method.fct.form"}) {
    const std::string expected = std::string(k) + ": not used by FV's Zalesak FCT";
    EXPECT_TRUE(std::any_of(w.begin(), w.end(), [&](const std::string& m) {
      return m.find(expected) != std::string::npos;
    })) << k;
  }
  plain.advance(10e-6);
  with.advance(10e-6);
  EXPECT_EQ(std::memcmp(plain.y().data(), with.y().data(), plain.y().size() * sizeof(double)), 0);
}

// --------------------------------------------------------------------------------------------
// The run loop: `method.discretisation: fv` through build_simulation / run_simulation

TEST(FvRunLoop, AnInvertedCellIsANumericalFailure) {
  // 20 km/s, three times steel's wave speed: the impact cells' strain passes -1 (J = 1 + eps
  // < 0, negative densities in the output before this check).
  register_fd();
  Simulation sim = build_simulation(
      read_scene(load_scene_string(kFlyer, "flyer.yaml", {"bodies.0.velocity=20000"})));
  RunOptions options;
  options.quiet = true;
  const RunResult r = run_simulation(sim, options);
  EXPECT_EQ(r.exit_status, 3);
  EXPECT_NE(r.message.find("fv: cell"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("inverted"), std::string::npos) << r.message;
}

// The node positions are checked as well as the strain: an unstable FV run (semi-discrete,
// backward Euler at cfl 4, FCT, a 700 m/s impact) had crossed a cell's nodes while its strain
// looked healthy, and ended "completed" (outside sweep 8). A state whose cell has crossed
// nodes and a sound strain is a numerical failure naming both; the same cell compressed to 1 %
// (above the limit of 1e-3) passes.
TEST(FvRunLoop, CrossedNodePositionsAreAFailureThoughTheStrainLooksSound) {
  FvRun r({});
  r.advance(5e-6);  // an impact under way: nodes moved, cells strained
  std::vector<double> y(r.y().begin(), r.y().end());
  EXPECT_NO_THROW(r.d->check_state(5e-6, y));
  const fd::StaggeredGrid& g = r.fv->grid();
  const std::size_t j = g.cells() / 2, i = g.left_node[j];
  const double dX = g.cell_dX[j];
  y[i + 1] = y[i] - 0.5 * dX;  // J = -0.5 from the positions; the strain untouched
  try {
    r.d->check_state(5e-6, y);
    FAIL() << "crossed nodes passed";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("inverted"), std::string::npos) << m;
    EXPECT_NE(m.find("nodes' positions give J = dx / dX = -5.000e-01"), std::string::npos) << m;
    EXPECT_NE(m.find("unstable"), std::string::npos) << m;
  }
  y[i + 1] = y[i] + 0.01 * dX;  // collapsed to 1 %: still above the limit of 1e-3
  EXPECT_NO_THROW(r.d->check_state(5e-6, y));
}

TEST(FvRunLoop, FlyerSceneRunsAndReportsErrors) {
  register_fd();
  Simulation sim =
      build_simulation(read_scene(load_scene_string(kFlyer, "flyer.yaml", {"end_time=28e-6"})));
  EXPECT_EQ(sim.discretisation->name(), "fv");
  RunOptions options;
  options.quiet = true;
  const RunResult r = run_simulation(sim, options);
  EXPECT_EQ(r.status, "completed") << r.message;
  ASSERT_EQ(r.errors.size(), 4u);  // velocity and stress at 10 and 28 us
  for (const FieldError& e : r.errors) {
    if (e.field == Field::velocity) {
      EXPECT_LE(e.L1 / kImpact, 0.003);
      EXPECT_LE(e.overshoot, 1e-3);
    }
  }
  EXPECT_EQ(r.summary["method"]["discretisation"], "fv");
  EXPECT_EQ(r.summary["method"]["fv"]["limiter"], "mc");
  EXPECT_NEAR(r.final.momentum, r.initial.momentum, 1e-12 * r.initial.momentum);
  EXPECT_EQ(r.stats.rhs_evals, r.stats.steps);
}

