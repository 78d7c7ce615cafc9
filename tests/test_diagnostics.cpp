// Error norms and profile diagnostics (core/diagnostics) on profiles built from the exact
// solution itself, so every expected number is known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/diagnostics.hpp"
#include "core/output.hpp"
#include "core/run.hpp"
#include "core/simd.hpp"

using namespace fctlab;

namespace {

Scene flyer() {
  Scene s;
  s.name = "flyer";
  s.materials.push_back({"steel", std::make_shared<LinearElastic>(7800, 222.5e9, 85.3e9)});
  s.bodies.push_back({"flyer", 0, -0.02, 0.0, 50.0});
  s.bodies.push_back({"target", 0, 0.0, 0.10, 0.0});
  s.end_time = 10e-6;
  s.output_times = {10e-6};
  s.method.spacing = 1e-3;
  return s;
}

/// Samples of width dx whose values are the exact averages (an "exact" numerical solution).
std::vector<ProfilePoint> exact_profile(const Scene& s, const ExactSolution& ex, double t, double dx) {
  std::vector<ProfilePoint> p;
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    const int n = static_cast<int>(std::lround(s.bodies[b].length() / dx));
    for (int k = 0; k < n; ++k) {
      ProfilePoint q;
      q.body = static_cast<int>(b);
      q.lo = s.bodies[b].from + k * dx;
      q.hi = q.lo + dx;
      q.X = q.x = 0.5 * (q.lo + q.hi);
      q.velocity = ex.average(Field::velocity, q.lo, q.hi, t);
      q.stress = ex.average(Field::stress, q.lo, q.hi, t);
      p.push_back(q);
    }
  }
  return p;
}

}  // namespace

TEST(Diagnostics, ExactAveragesHaveZeroErrorAndNoOvershoot) {
  const Scene s = flyer();
  const ExactSolution ex(s);
  const double t = 2e-6;
  const auto p = exact_profile(s, ex, t, 1e-3);
  for (Field f : {Field::velocity, Field::stress}) {
    const FieldError e = measure_error(p, ex, f, t, 1e-3);
    EXPECT_NEAR(e.L1, 0.0, 1e-9 * (f == Field::velocity ? 50 : 1.3e9));
    EXPECT_NEAR(e.Linf, 0.0, 1e-9 * (f == Field::velocity ? 50 : 1.3e9));
    EXPECT_NEAR(e.overshoot, 0.0, 1e-12);  // round-off of the exact averages
    EXPECT_NEAR(e.undershoot, 0.0, 1e-12);
    // A front that falls inside one sample is one partial value: the 10-90 % rise spans at
    // most two sample spacings, at least 0.8 of one.
    EXPECT_GE(e.front_width, 0.8 - 1e-9);
    EXPECT_LE(e.front_width, 2.0 + 1e-9);
  }
}

TEST(Diagnostics, KnownPerturbationGivesKnownNorms) {
  const Scene s = flyer();
  const ExactSolution ex(s);
  const double t = 2e-6;
  auto p = exact_profile(s, ex, t, 1e-3);
  // Raise one sample in the target's undisturbed part by 5 m/s: an overshoot of 5/25 of the
  // largest velocity jump (25 m/s), L1 = 5 * dx / L, Linf = 5.
  std::size_t k = p.size() - 10;
  p[k].velocity += 5.0;
  const FieldError e = measure_error(p, ex, Field::velocity, t, 1e-3);
  EXPECT_NEAR(e.Linf, 5.0, 1e-9);
  EXPECT_NEAR(e.L1, 5.0 * 1e-3 / 0.12, 1e-9);
  EXPECT_NEAR(e.L2, std::sqrt(25.0 * 1e-3 / 0.12), 1e-9);
  EXPECT_NEAR(e.overshoot, 0.0, 1e-12);  // 5 m/s is within the exact range [0, 50]
  p[k].velocity += 50.0;               // now 55 m/s: 5 m/s beyond the maximum 50
  const FieldError e2 = measure_error(p, ex, Field::velocity, t, 1e-3);
  EXPECT_NEAR(e2.overshoot, 5.0 / 25.0, 1e-9);
  p[k].velocity = -2.5;
  const FieldError e3 = measure_error(p, ex, Field::velocity, t, 1e-3);
  EXPECT_NEAR(e3.undershoot, 2.5 / 25.0, 1e-9);
}

// A bonded foam bar whose exact stress is uniform at t but for round-off (the waves of an
// impact and of a driven end cancel): the overshoot was relative to that round-off "jump"
// (1.8e15 in summary.json; a sweep of unseen scenes, 2026-12-18). With the scene's scale of
// the field it is relative to that scale, and the round-off front has no width.
TEST(Diagnostics, AFieldWithoutAJumpAtTMeasuresOvershootAgainstTheScenesScale) {
  Scene s;
  s.name = "uniform_at_t";
  s.materials.push_back({"foam", std::make_shared<LinearElastic>(300, 0.2e9, 0.1e9)});
  s.bodies.push_back({"flyer", 0, -0.01, 0.0, 200.0});
  s.bodies.push_back({"target", 0, 0.0, 0.03, 0.0});
  s.right.kind = Boundary::Kind::velocity;
  s.right.velocity = -3;
  s.interfaces = InterfaceKind::bonded;
  const double t = 7.589466384404111e-05;
  s.end_time = t;
  s.output_times = {t};
  s.method.spacing = 1e-3;
  const ExactSolution ex(s);
  const auto [lo, hi] = ex.range(Field::stress, t);
  const double scale = s.materials[0].model->impedance() * s.velocity_scale();  // Pa
  ASSERT_LT(hi - lo, 1e-6 * scale) << "the exact stress is not uniform at t";
  auto p = exact_profile(s, ex, t, 1e-3);
  p[5].stress = hi + 0.01 * scale;
  const FieldError e = measure_error(p, ex, Field::stress, t, 1e-3, scale);
  EXPECT_NEAR(e.overshoot, 0.01, 1e-9);
  EXPECT_TRUE(std::isnan(e.front_width));
  // Without a scale the old definition stands (J = the exact field's round-off jump or range).
  const FieldError raw = measure_error(p, ex, Field::stress, t, 1e-3);
  EXPECT_GT(raw.overshoot, 1e3);
}

TEST(Diagnostics, FrontWidthOfALinearRampIsMeasuredInSpacings) {
  // A ramp from 0 to 1 over 10 samples of spacing 1: the 10-90 % width is 8 spacings.
  std::vector<ProfilePoint> p;
  for (int k = 0; k < 40; ++k) {
    ProfilePoint q;
    q.X = k;
    q.lo = k - 0.5;
    q.hi = k + 0.5;
    q.velocity = std::clamp((k - 15.0) / 10.0, 0.0, 1.0);
    p.push_back(q);
  }
  EXPECT_NEAR(front_width(p, Field::velocity, 20.0, 0.0, 1.0, 19.0, 1.0), 8.0, 1e-12);
  // Downward jumps are measured the same way.
  for (auto& q : p) q.velocity = 1 - q.velocity;
  EXPECT_NEAR(front_width(p, Field::velocity, 20.0, 1.0, 0.0, 19.0, 1.0), 8.0, 1e-12);
}

TEST(Diagnostics, TotalVariationStaysWithinBodies) {
  std::vector<ProfilePoint> p(4);
  p[0].velocity = 0;
  p[1].velocity = 2;
  p[2].velocity = 10;  // the jump between bodies 0 and 1 does not count
  p[2].body = p[3].body = 1;
  p[3].velocity = 7;
  EXPECT_DOUBLE_EQ(total_variation(p, Field::velocity), 2.0 + 3.0);
}

TEST(AllFinite, FindsEveryNonFiniteValueWhereverItIs) {
  // The run loop's per-step test (core/run.cpp: two lanes at a time and a scalar tail in
  // SSE2, the exponent bits in wider vectors): every length around the lane widths, every
  // position, both infinities and both NaN signs, on every instruction set the CPU has.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const double finite[] = {0.0, -0.0, 1.0, -2.5e300, std::numeric_limits<double>::max(),
                           -std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::denorm_min(), 1e-310};
  simd::for_each_isa([&](simd::Isa isa) {  // each form (core/run.cpp)
    SCOPED_TRACE(simd::isa_name(isa));
    for (std::size_t n = 0; n <= 19; ++n) {
      std::vector<double> y(n);
      for (std::size_t i = 0; i < n; ++i) y[i] = finite[i % std::size(finite)];
      EXPECT_TRUE(all_finite(y)) << n;
      for (std::size_t p = 0; p < n; ++p) {
        for (const double bad : {kInf, -kInf, kNaN, -kNaN}) {
          std::vector<double> z = y;
          z[p] = bad;
          EXPECT_FALSE(all_finite(z)) << "n = " << n << ", value " << bad << " at " << p;
        }
      }
    }
  });
}

// A light flyer (1e-4 of steel's density and moduli: the same wave speed, 1e-4 of its
// impedance) rebounds off a steel target at about -50 m/s; the only front inside a body is the
// target's 0.005 m/s pulse. The largest jump of the velocity over the reference length is the
// one across the open interface (-50 against 0), so an 18 m/s excursion in the flyer is an
// undershoot of about 18/50; against the in-body pulse it had read 3600 (an outside sweep).
TEST(Diagnostics, OvershootCountsTheJumpAcrossAnOpenInterface) {
  Scene s;
  s.name = "rebound";
  s.materials.push_back({"light", std::make_shared<LinearElastic>(0.78, 22.25e6, 8.53e6)});
  s.materials.push_back({"steel", std::make_shared<LinearElastic>(7800, 222.5e9, 85.3e9)});
  s.bodies.push_back({"flyer", 0, -0.02, 0.0, 50.0});
  s.bodies.push_back({"target", 1, 0.0, 0.10, 0.0});
  const double t = 9e-6;  // after the release: the flyer has left at about -50 m/s
  s.end_time = t;
  s.output_times = {t};
  s.method.spacing = 1e-3;
  const ExactSolution ex(s);
  const auto [lo, hi] = ex.range(Field::velocity, t);
  ASSERT_LT(lo, -49.9);
  ASSERT_LT(hi, 0.01);
  double in_body = 0;
  for (const auto& j : ex.jumps(Field::velocity, t)) in_body = std::max(in_body, std::abs(j.right - j.left));
  ASSERT_LT(in_body, 0.02);
  const double across = ex.largest_interface_jump(Field::velocity, t);
  EXPECT_NEAR(across, -lo, 0.02);
  auto p = exact_profile(s, ex, t, 1e-3);
  p[3].velocity = lo - 18.0;
  const FieldError e = measure_error(p, ex, Field::velocity, t, 1e-3, 50.0);
  EXPECT_NEAR(e.undershoot, 18.0 / across, 1e-9);
}
