#pragma once
// SPH smoothing kernels in one dimension (DESIGN.md: sph/ "kernels"), with a registry keyed by
// readable names (style 2). Every kernel here has compact support of radius 2h and is
// normalised in 1-D: the integral of W(|x|, h) over the real line is 1 (units of W: 1/m).
//
//   cubic_spline  Monaghan & Lattanzio (1985); Liu & Liu (2003), ch. 3, with the 1-D
//                 factor alpha_d = 2/(3h) (h = dx reduces the SPH gradient to central
//                 differences);
//   wendland_c2   Wendland (1995) C2 function (1 - s)^3 (1 + 3s), s = r/(2h), with the 1-D
//                 factor 5/(8h) (Dehnen & Aly 2012 list the same function for 1-D).
//
// Conventions: r >= 0 is the distance |x_i - x_j| (m), q = r/h. dW(r, h) is dW/dr (1/m^2),
// which is <= 0; the gradient with respect to x_i is dW(r, h) * (x_i - x_j) / r.
#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "core/registry.hpp"
#include "core/simd.hpp"

namespace fctlab::sph {

class Kernel {
 public:
  /// Support radius in units of h: W = 0 for r >= support * h.
  static constexpr double support = 2.0;

  virtual ~Kernel() = default;
  virtual std::string name() const = 0;
  /// W(r, h), 1/m.
  virtual double W(double r, double h) const = 0;
  /// dW/dr at (r, h), 1/m^2 (<= 0).
  virtual double dW(double r, double h) const = 0;
  /// Batch form for the operator's inner loops (one virtual call per batch, not per pair):
  /// out[p] = dW(r[p], h) where inv_h[p] = 1 / h (1/m), bitwise. The operator keeps 1 / h_ij
  /// per pair from its neighbour-list rebuild, so that the batch has no division: two
  /// divisions per pair were a quarter of the SPH right-hand side on a Zen 1
  /// (studies/bench/notes.md).
  virtual void dW_batch(std::span<const double> r, std::span<const double> inv_h,
                        std::span<double> out) const = 0;
  /// The pair geometry of a uniform run of the SPH operator fused with the batch: particles
  /// i in [i0, i1) with band width `width` (1 .. 4), the pair (i, i + d), d = 1 .. width, at
  /// index s0 + width (i - i0) + d - 1; out = dW of r = x[i + d] - x[i] with inv_h of the
  /// pair, bitwise what dW_batch gives for those r. Also gx[i] = x[i], r of the pairs when
  /// r is not null, and with check the neighbour list's staleness test of the run: 1 if
  /// x[i + width + 1] - x[i] < radius for some i, else 0. One pass, where the separate
  /// distance pass and batch wrote the distances and read them back (32 B per particle at
  /// h = 1.2 dx; studies/bench/notes.md). With same_h every pair of the run has the inverse
  /// smoothing length inv_h[s0] (the caller checked), which is then read once instead of per
  /// pair (the same numbers; B x 8 B per particle less to read).
  virtual int uniform_geometry(std::size_t width, bool check, bool same_h, std::size_t i0,
                               std::size_t i1, std::size_t s0, const double* x, double radius,
                               const double* inv_h, double* gx, double* r,
                               double* out) const = 0;
};

/// A kernel is defined by its dimensionless shape f(q) on 0 <= q < 2, its 1-D normalisation
/// constant a (W = a f(q) / h), and a f'(q) with the constant folded in (`adf`: one
/// multiplication fewer per pair). The batch loop is written once here and inlined
/// per kernel (CRTP), so the choice of kernel costs one virtual call per batch.
template <class Shape>
class ShapeKernel : public Kernel {
 public:
  std::string name() const override { return Shape::name; }
  double W(double r, double h) const override {
    const double q = r / h;
    return q < support ? Shape::norm * Shape::f(q) / h : 0.0;
  }
  double dW(double r, double h) const override { return dW_inv(r, 1.0 / h); }
  /// dW/dr = a f'(q) / h^2 with q = r / h (1/m^2), from 1/h: q = r (1/h), a f'(q) (1/h)^2.
  static double dW_inv(double r, double inv_h) {
    const double q = r * inv_h;
    return q < support ? Shape::adf(q) * (inv_h * inv_h) : 0.0;
  }
  /// The same numbers as dW, without control flow in the loop: every value is computed and
  /// the result selected (Shape::adf_select evaluates both pieces of a piecewise shape), so
  /// the loop vectorises. With the branches it ran scalar: 27 % of the SPH right-hand side at
  /// N = 1e5 (studies/bench/RESULTS.md). The project's -fno-trapping-math (top-level
  /// CMakeLists.txt) lets GCC compute the operations it would otherwise keep under the
  /// condition; it changes no value. Compiled for the baseline, AVX2 and AVX-512, chosen at
  /// run time (core/simd.hpp: the same rounding on every variant).
  void dW_batch(std::span<const double> r, std::span<const double> inv_h,
                std::span<double> out) const override {
    const double* __restrict rp = r.data();
    const double* __restrict ip = inv_h.data();
    double* __restrict op = out.data();
    const std::size_t n = out.size();
    simd::dispatch([&]() FCTLAB_SIMD_INLINE {
      for (std::size_t p = 0; p < n; ++p) {  // dW_inv without control flow
        const double q = rp[p] * ip[p];
        const double d = Shape::adf_select(q) * (ip[p] * ip[p]);
        op[p] = q < support ? d : 0.0;
      }
    });
  }
  int uniform_geometry(std::size_t width, bool check, bool same_h, std::size_t i0,
                       std::size_t i1, std::size_t s0, const double* x, double radius,
                       const double* inv_h, double* gx, double* r, double* out) const override {
    const auto pick = [&]<std::size_t B, bool kSameH>() {
      if (check) {
        return r != nullptr
                   ? geometry<B, true, true, kSameH>(i0, i1, s0, x, radius, inv_h, gx, r, out)
                   : geometry<B, true, false, kSameH>(i0, i1, s0, x, radius, inv_h, gx, r, out);
      }
      return r != nullptr
                 ? geometry<B, false, true, kSameH>(i0, i1, s0, x, radius, inv_h, gx, r, out)
                 : geometry<B, false, false, kSameH>(i0, i1, s0, x, radius, inv_h, gx, r, out);
    };
    const auto pick_h = [&]<std::size_t B>() {
      return same_h ? pick.template operator()<B, true>() : pick.template operator()<B, false>();
    };
    switch (width) {
      case 1: return pick_h.template operator()<1>();
      case 2: return pick_h.template operator()<2>();
      case 3: return pick_h.template operator()<3>();
      default: return pick_h.template operator()<4>();
    }
  }

 private:
  /// uniform_geometry for band width B: fixed offsets, no inner control flow (the loop
  /// vectorises; with the window ends read from the neighbour list, AVX2 code emulated a
  /// gather with scalar loads: a quarter of the right-hand side at N = 1e3 on a Zen 1). In
  /// AVX-512 where the CPU has it: BM_SphRhs 3.8 -> 3.0 ns per particle at N = 1e3, 4.3 ->
  /// 3.9 at 1e5 on the Zen 5 of 2026-12-17 (alternating runs against the AVX2 build).
  template <std::size_t B, bool kCheck, bool kStoreR, bool kSameH>
  static int geometry(std::size_t i0, std::size_t i1, std::size_t s0, const double* __restrict x,
                      double radius, const double* __restrict ip, double* __restrict gx,
                      double* __restrict rp, double* __restrict op) {
    if (i1 <= i0) return 0;
    const double ih = kSameH ? ip[s0] : 0.0;  // the run's one 1/h (1/m)
    return simd::dispatch([&]() FCTLAB_SIMD_INLINE {
      int stale = 0;
      for (std::size_t i = i0; i < i1; ++i) {
        const std::size_t S = s0 + B * (i - i0);
        if constexpr (kCheck) stale |= static_cast<int>(x[i + B + 1] - x[i] < radius);
        gx[i] = x[i];
#pragma GCC unroll 4
        for (std::size_t d = 1; d <= B; ++d) {
          const std::size_t p = S + d - 1;
          const double rr = x[i + d] - x[i];  // m
          if constexpr (kStoreR) rp[p] = rr;
          const double iph = kSameH ? ih : ip[p];
          const double q = rr * iph;  // as dW_batch
          const double dw = Shape::adf_select(q) * (iph * iph);
          op[p] = q < support ? dw : 0.0;
        }
      }
      (void)radius, (void)rp, (void)ih;
      return stale;
    });
  }
};

/// Cubic B-spline (M4): f = 1 - 3/2 q^2 + 3/4 q^3 (q < 1), 1/4 (2 - q)^3 (1 <= q < 2),
/// 1-D normalisation 2/3 (Monaghan & Lattanzio 1985).
struct CubicSplineShape {
  static constexpr const char* name = "cubic_spline";
  static constexpr double norm = 2.0 / 3.0;
  static double f(double q) {
    if (q < 1.0) return 1.0 - 1.5 * q * q + 0.75 * q * q * q;
    const double s = 2.0 - q;
    return 0.25 * s * s * s;
  }
  /// a f'(q) = 2/3 (-3 q + 9/4 q^2) = q (3/2 q - 2) (q < 1), 2/3 (-3/4) (2 - q)^2 (q >= 1).
  static double adf(double q) {
    if (q < 1.0) return q * (1.5 * q - 2.0);
    const double s = 2.0 - q;
    return -0.5 * (s * s);
  }
  /// adf with both pieces computed, then selected (bitwise adf; for dW_batch).
  [[gnu::always_inline]] static inline double adf_select(double q) {
    const double inner = q * (1.5 * q - 2.0);
    const double s = 2.0 - q;
    const double outer = -0.5 * (s * s);
    return q < 1.0 ? inner : outer;
  }
};

/// Wendland C2 on support 2h: f = (1 - q/2)^3 (1 + 3q/2), f' = -3 q (1 - q/2)^2,
/// 1-D normalisation 5/8 (integral of f over -2 < q < 2 is 8/5).
struct WendlandC2Shape {
  static constexpr const char* name = "wendland_c2";
  static constexpr double norm = 5.0 / 8.0;
  static double f(double q) {
    const double s = 1.0 - 0.5 * q;
    return s * s * s * (1.0 + 1.5 * q);
  }
  /// a f'(q) = 5/8 (-3 q) (1 - q/2)^2.
  static double adf(double q) {
    const double s = 1.0 - 0.5 * q;
    return -1.875 * q * (s * s);
  }
  [[gnu::always_inline]] static inline double adf_select(double q) { return adf(q); }
};

using CubicSpline = ShapeKernel<CubicSplineShape>;
using WendlandC2 = ShapeKernel<WendlandC2Shape>;

using KernelFactory = std::function<std::unique_ptr<Kernel>()>;
/// Every registered kernel (`fctlab list`; method.sph.kernel).
const Registry<KernelFactory>& kernels();
/// The kernel of that name; an unknown name throws InputError listing the registered ones,
/// prefixed with `where`.
std::unique_ptr<Kernel> make_kernel(const std::string& name, const std::string& where = "kernel");

}  // namespace fctlab::sph
