// SPH kernels (sph/kernel.hpp): 1-D normalisation, derivative, support, registry, and the
// SPH-gradient facts of DESIGN.md that follow from them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/errors.hpp"
#include "core/simd.hpp"
#include "sph/kernel.hpp"

using fctlab::sph::Kernel;
using fctlab::sph::kernels;
using fctlab::sph::make_kernel;
namespace simd = fctlab::simd;

namespace {

/// Integral of f over [a, b] by 5-point Gauss-Legendre on `pieces` equal sub-intervals: exact
/// (to round-off) for piecewise polynomials of degree <= 9 whose knots are sub-interval ends.
template <class F>
double gauss(F f, double a, double b, int pieces) {
  static const double xg[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                               0.9061798459386640};
  static const double wg[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                               0.2369268850561891, 0.2369268850561891};
  double sum = 0;
  const double hw = 0.5 * (b - a) / pieces;
  for (int p = 0; p < pieces; ++p) {
    const double mid = a + (2 * p + 1) * hw;
    for (int k = 0; k < 5; ++k) sum += wg[k] * hw * f(mid + hw * xg[k]);
  }
  return sum;
}

class EveryKernel : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryKernel, NormalisedInOneDimension) {
  const auto k = make_kernel(GetParam());
  for (double h : {1e-4, 1.2e-3, 0.7}) {
    // Knots at 0, h, 2h: 4 pieces on [-2h, 2h] are exact for both piecewise polynomials.
    const double I = gauss([&](double x) { return k->W(std::abs(x), h); }, -2 * h, 2 * h, 4);
    EXPECT_NEAR(I, 1.0, 1e-13) << GetParam() << " h = " << h;
    // An independent crude check (midpoint rule), so the Gauss helper is not trusted alone.
    const int n = 20000;
    double mid = 0;
    for (int i = 0; i < n; ++i) mid += k->W(std::abs(-2 * h + (i + 0.5) * 4 * h / n), h) * 4 * h / n;
    EXPECT_NEAR(mid, 1.0, 1e-6) << GetParam();
  }
}

TEST_P(EveryKernel, DerivativeMatchesFiniteDifferences) {
  const auto k = make_kernel(GetParam());
  const double h = 2.5e-3;
  double dw_max = 0;
  for (int i = 1; i < 400; ++i) dw_max = std::max(dw_max, std::abs(k->dW(i * 2 * h / 400, h)));
  ASSERT_GT(dw_max, 0.0);
  const double d = 1e-6 * h;
  for (int i = 1; i < 200; ++i) {
    const double r = i * 2 * h / 200 + 1e-3 * h;  // not exactly on the knots
    const double fd = (k->W(r + d, h) - k->W(r - d, h)) / (2 * d);
    // Central differences: error O(d^2 W''') ~ 1e-12 of the scale; round-off ~ eps W / d ~ 1e-10.
    EXPECT_NEAR(k->dW(r, h), fd, 1e-7 * dw_max) << GetParam() << " r/h = " << r / h;
  }
}

TEST_P(EveryKernel, CompactSupportOfRadiusTwoH) {
  const auto k = make_kernel(GetParam());
  const double h = 1.5e-4;
  EXPECT_EQ(Kernel::support, 2.0);
  for (double q : {2.0, 2.0 + 1e-12, 2.5, 10.0}) {
    EXPECT_EQ(k->W(q * h, h), 0.0) << q;
    EXPECT_EQ(k->dW(q * h, h), 0.0) << q;
  }
  EXPECT_EQ(k->dW(0.0, h), 0.0);  // smooth at the centre
  for (int i = 0; i < 200; ++i) {
    const double r = i * 2 * h / 200;
    EXPECT_GT(k->W(r, h), 0.0) << r / h;
    if (i > 0) {
      EXPECT_LT(k->dW(r, h), 0.0) << r / h;  // monotone decreasing inside
    }
  }
  // Continuous at the edge of the support (W and dW/dr tend to 0).
  EXPECT_LT(k->W(2 * h * (1 - 1e-6), h), 1e-15 / h);
  EXPECT_LT(std::abs(k->dW(2 * h * (1 - 1e-6), h)), 1e-9 / (h * h));
}

TEST_P(EveryKernel, BatchEqualsScalar) {
  const auto k = make_kernel(GetParam());
  std::vector<double> r, h, inv_h, out(50);
  for (int i = 0; i < 50; ++i) {
    r.push_back(i * 1e-5);
    h.push_back(1e-4 * (1 + 0.01 * i));
    inv_h.push_back(1.0 / h.back());
  }
  simd::for_each_isa([&](simd::Isa isa) {  // every vector width (core/simd.hpp)
    std::fill(out.begin(), out.end(), -1.0);
    k->dW_batch(r, inv_h, out);  // takes 1 / h
    for (int i = 0; i < 50; ++i) EXPECT_EQ(out[i], k->dW(r[i], h[i])) << simd::isa_name(isa);
  });
}

TEST_P(EveryKernel, UniformGeometryEqualsTheDistancesAndTheBatch) {
  // The fused geometry of a run (Kernel::uniform_geometry): the distances, the copy of the
  // positions, the kernel derivatives bitwise those of dW_batch on the same distances, and
  // the staleness test, for every band width, with and without storing r, with 1/h per pair
  // and with one 1/h for the run (same_h); particles on an
  // irregular lattice (spacing 1e-4 m +- 30 %), i0 > 0 and s0 > 0 as inside an operator.
  const auto k = make_kernel(GetParam());
  simd::for_each_isa([&](simd::Isa isa) {  // every vector width (core/simd.hpp)
    SCOPED_TRACE(simd::isa_name(isa));
    const std::size_t n = 80, i0 = 5, i1 = 60, s0 = 7;
    std::vector<double> x(n);
    for (std::size_t i = 1; i < n; ++i) x[i] = x[i - 1] + 1e-4 * (1.0 + 0.3 * std::sin(1.7 * static_cast<double>(i)));
    for (std::size_t B = 1; B <= 4; ++B) {
      SCOPED_TRACE(B);
      const std::size_t np = s0 + B * (i1 - i0);
      std::vector<double> inv_h(np), r_ref(np), w_ref(np);
      for (std::size_t p = 0; p < np; ++p) {  // h about 0.6 B dx: some pairs outside the support
        inv_h[p] = 1.0 / (0.6e-4 * static_cast<double>(B) * (1.0 + 0.01 * static_cast<double>(p)));
      }
      for (std::size_t i = i0; i < i1; ++i) {
        for (std::size_t d = 1; d <= B; ++d) r_ref[s0 + B * (i - i0) + d - 1] = x[i + d] - x[i];
      }
      for (const bool same_h : {false, true}) {
        SCOPED_TRACE(same_h ? "same h" : "h per pair");
        // same_h: the reference takes inv_h[s0] for every pair; the kernel is given NaN for
        // every pair but s0, so that a read of another pair's 1/h shows in its output.
        std::vector<double> ih_ref = inv_h, ih_arg = inv_h;
        if (same_h) {
          for (std::size_t p = 0; p < np; ++p) {
            ih_ref[p] = inv_h[s0];
            ih_arg[p] = p == s0 ? inv_h[s0] : std::numeric_limits<double>::quiet_NaN();
          }
        }
        k->dW_batch(r_ref, ih_ref, w_ref);
        for (const bool store : {true, false}) {
          std::vector<double> gx(n, -1.0), r(np, -1.0), w(np, -1.0);
          const int stale = k->uniform_geometry(B, false, same_h, i0, i1, s0, x.data(), 0.0,
                                                ih_arg.data(), gx.data(),
                                                store ? r.data() : nullptr, w.data());
          EXPECT_EQ(stale, 0);
          for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(gx[i], i >= i0 && i < i1 ? x[i] : -1.0);
          for (std::size_t p = 0; p < np; ++p) {
            EXPECT_EQ(w[p], p >= s0 ? w_ref[p] : -1.0) << p;
            EXPECT_EQ(r[p], store && p >= s0 ? r_ref[p] : -1.0) << p;
          }
        }
        // stale: some i in [i0, i1) has x[i + B + 1] - x[i] below the radius
        double closest = 1.0;
        for (std::size_t i = i0; i < i1; ++i) closest = std::min(closest, x[i + B + 1] - x[i]);
        std::vector<double> gx(n), w(np);
        for (const double radius : {closest, std::nextafter(closest, 2.0)}) {
          EXPECT_EQ(k->uniform_geometry(B, true, same_h, i0, i1, s0, x.data(), radius,
                                        ih_arg.data(), gx.data(), nullptr, w.data()),
                    radius > closest ? 1 : 0);
        }
      }
    }
  });
}

INSTANTIATE_TEST_SUITE_P(Sph, EveryKernel, ::testing::Values("cubic_spline", "wendland_c2"));

TEST(SphKernelRegistry, NamesAndUnknownName) {
  EXPECT_EQ(kernels().names(), (std::vector<std::string>{"cubic_spline", "wendland_c2"}));
  for (const auto& n : kernels().names()) EXPECT_EQ(make_kernel(n)->name(), n);
  try {
    make_kernel("gaussian", "method.sph.kernel");
    FAIL() << "no error for an unknown kernel";
  } catch (const fctlab::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("gaussian"), std::string::npos) << m;
    EXPECT_NE(m.find("cubic_spline, wendland_c2"), std::string::npos) << m;
  }
}

TEST(SphKernelRegistry, CubicSplineClosedForm) {
  // the 1-D cubic spline: W(0) = 2/(3h); W(h) = 1/(6h).
  const auto k = make_kernel("cubic_spline");
  const double h = 3e-4;
  EXPECT_NEAR(k->W(0, h) * h, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(k->W(h, h) * h, 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(k->dW(h, h) * h * h, -0.5, 1e-15);  // (2/3)(-3/4)
  const auto w = make_kernel("wendland_c2");
  EXPECT_NEAR(w->W(0, h) * h, 5.0 / 8.0, 1e-15);
}

/// sum_j dx (x_j - x_i) dW_ij/dx_i on an infinite uniform lattice: the SPH derivative of
/// f = x, which is 1 for an exact gradient.
double linear_gradient(const Kernel& k, double h_over_dx) {
  const double dx = 1e-4, h = h_over_dx * dx;
  double s = 0;
  for (int j = 1; j * dx < 2 * h; ++j) s += 2 * dx * (j * dx) * (-k.dW(j * dx, h));
  return s;
}

TEST(SphKernelFacts, CubicSplineGradientOfALinearField) {
  // DESIGN.md, Facts: at h = dx the cubic spline reduces SPH to central differences (exact for
  // linear fields); at h = 1.2 dx the SPH gradient is 2.2 % too large.
  const auto k = make_kernel("cubic_spline");
  EXPECT_NEAR(linear_gradient(*k, 1.0), 1.0, 1e-14);
  const double g = linear_gradient(*k, 1.2);
  EXPECT_NEAR(g, 1.0224, 5e-4) << g;
}

}  // namespace
