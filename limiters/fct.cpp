// The shared FCT module: see fct.hpp for the sign convention, the mass rule, the end rule and
// the contracts. Equations cited as "eq. N" are those of the founding paper
// (seed/fct_in_sph_paper.txt); LCPFCT is Boris, Landsberg, Oran & Gardner (1993), NRL
// Memorandum Report "LCPFCT - a flux-corrected transport algorithm for solving generalized
// continuity equations" and its library source; Zalesak is J. Comput. Phys. 31 (1979) 335.
#include "limiters/fct.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/simd.hpp"
#include "core/simd_vec.hpp"

namespace fctlab::limiters {
namespace {

/// Grows a scratch vector to at least n entries; never shrinks, so a time loop with a
/// constant (or falling) n allocates nothing after its first call.
template <class T>
void grow(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (k > 0) s += ", ";
    s += names[k];
  }
  return s;
}

[[noreturn]] void unknown(const char* family, const std::string& name,
                          const std::vector<std::string>& allowed) {
  throw std::invalid_argument("unknown " + std::string(family) + " '" + name +
                              "'; allowed: " + join(allowed));
}

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

#ifdef FCTLAB_CHECK_INVARIANTS
[[noreturn]] void invariant_failed(const char* what, double a, double b, std::size_t where) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "FCT invariant violated: %s (%.17g vs %.17g at entry %zu)", what,
                a, b, where);
  throw std::logic_error(buf);
}
/// Contract 2 (no new extrema of the diffused field, fct.hpp) holds for these options and for
/// finite fields: with an infinite or NaN entry in V^n or V~ the bounds are not checked (the
/// kernels must still give the reference's bits, tests/test_fct.cpp, FctStreaming.*NonFinite*).
bool bounds_guaranteed(const FctOptions& options, std::span<const double> v_old,
                       std::span<const double> v) {
  const auto finite = [](double x) { return std::isfinite(x); };
  return (options.limiter != FctLimiter::boris_book || options.prelimit ||
          options.sign_from_diffused || options.form == FctForm::explicit_) &&
         std::all_of(v_old.begin(), v_old.end(), finite) && std::all_of(v.begin(), v.end(), finite);
}
#endif

/// The chain form of FCT, paper eqs. 6-11, closed (periodic = false) or a ring.
void correct_chain(std::span<const double> v_old, std::span<double> v, std::span<const double> mass,
                   double courant, const FctOptions& options, FctWorkspace& work, bool periodic) {
  const std::size_t n = v.size();
  require(v_old.size() == n, "fct_correct: v_old and v differ in size");
  require(mass.empty() || mass.size() == n, "fct_correct: mass must be empty or match v");
  const FctEtas eta = fct_coefficients(options, courant);
  if (n < 2) return;  // no interface: nothing moves
#ifdef FCTLAB_CHECK_INVARIANTS
  const bool bounded = bounds_guaranteed(options, v_old, v);  // before v becomes V^{n+1}
#endif

  // Interfaces k = 0 .. nf-1, interface k between entries k and up(k).
  const std::size_t nf = periodic ? n : n - 1;
  const auto up = [n](std::size_t k) { return k + 1 == n ? std::size_t{0} : k + 1; };
  const bool unit = mass.empty();
  const auto m = [&](std::size_t i) { return unit ? 1.0 : mass[i]; };

  grow(work.diffused, n);
  grow(work.flux, n);
  grow(work.limited, n);
  grow(work.a, n);
  grow(work.b, n);
  double* vbar = work.diffused.data();
  double* flux = work.flux.data();
  double* corrected = work.limited.data();
  double* delta = work.a.data();
  double* m_half = work.b.data();

  // Interface masses m_{k+1/2} = min(m_k, m_{k+1}) (fct.hpp, "Masses"); exactly 1 without masses.
  for (std::size_t k = 0; k < nf; ++k) m_half[k] = unit ? 1.0 : std::min(mass[k], mass[up(k)]);

  // Interface k's flux into entry i from its left (k = i-1) and right (k = i) interfaces;
  // a closed chain has neither left of entry 0 nor right of entry n-1.
  const auto left_of = [&](std::size_t i, const double* f) {
    return i > 0 ? f[i - 1] : (periodic ? f[n - 1] : 0.0);
  };
  const auto right_of = [&](std::size_t i, const double* f) { return i < nf ? f[i] : 0.0; };

  // Paper eq. 6: diffusive fluxes of time n, F_k = eta1 m_{k+1/2} (V^n_{k+1} - V^n_k).
  for (std::size_t k = 0; k < nf; ++k)
    flux[k] = eta.diffusion * m_half[k] * (v_old[up(k)] - v_old[k]);
  // Paper eq. 7: V-bar_i = V~_i + (F_i - F_{i-1}) / m_i.
  for (std::size_t i = 0; i < n; ++i)
    vbar[i] = v[i] + (right_of(i, flux) - left_of(i, flux)) / m(i);

  // Paper eq. 8: antidiffusive fluxes F_k = eta2 m_{k+1/2} (W_{k+1} - W_k), W = V~ (phoenical,
  // eq. 8 as printed) or W = V-bar (explicit).
  const double* w = options.form == FctForm::phoenical ? v.data() : vbar;
  for (std::size_t k = 0; k < nf; ++k) flux[k] = eta.antidiffusion * m_half[k] * (w[up(k)] - w[k]);
  // Paper eq. 9: Delta_k = V-bar_{k+1} - V-bar_k.
  for (std::size_t k = 0; k < nf; ++k) delta[k] = vbar[up(k)] - vbar[k];

  if (options.limiter == FctLimiter::zalesak) {
    // Zalesak (1979) on the chain's pairs (k, k+1): low order = V-bar, no V^n in the bounds
    // (so that contract 2, bounds of the diffused field, holds). Pair convention: +A_p goes
    // to the first entry, and antidiffusion takes F_k from entry k (eq. 10), so A_p = -F_k.
    grow(work.pairs, nf);
    for (std::size_t k = 0; k < nf; ++k) {
      work.pairs[k] = Pair{static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(up(k))};
      corrected[k] = -flux[k];
    }
    zalesak_limit(std::span<const Pair>(work.pairs.data(), nf), std::span<const double>(vbar, n),
                  {}, mass, std::span<double>(corrected, nf), work.zalesak,
                  ZalesakOptions{options.prelimit});
    for (std::size_t k = 0; k < nf; ++k) corrected[k] = -corrected[k];
  } else {
    // Delta_j for a limiter term; a closed chain has none outside 0 .. nf-1.
    const auto wrap = [&](std::ptrdiff_t j) {
      const auto nn = static_cast<std::ptrdiff_t>(n);
      return static_cast<std::size_t>(((j % nn) + nn) % nn);
    };
    const auto exists = [&](std::ptrdiff_t j) {
      return periodic || (j >= 0 && j < static_cast<std::ptrdiff_t>(nf));
    };
    const bool widened = options.limiter == FctLimiter::widened;
    for (std::size_t k = 0; k < nf; ++k) {
      const auto kk = static_cast<std::ptrdiff_t>(k);
      const double f = flux[k];
      // S = sign(F_k) (eq. 9; F_k = 0 gives 0 anyway), or LCPFCT's S = sign(Delta_k).
      const double s = (options.sign_from_diffused ? delta[k] : f) >= 0.0 ? 1.0 : -1.0;
      // Zalesak (1979) prelimiting: a flux pointing down the diffused gradient is dropped.
      if (options.prelimit && f * delta[k] < 0.0) {
        corrected[k] = 0.0;
        continue;
      }
      const double m_lo = m(k), m_hi = m(up(k));  // the entry that loses / gains (S > 0)
      double bound = std::abs(f);                 // |F_k| (eq. 9)
      // Eq. 9: S Delta_{k-1}, S Delta_{k+1}; a missing one counts as 0 (mirror end) or, with
      // open_ends, is left out.
      const double missing = options.open_ends ? std::numeric_limits<double>::infinity() : 0.0;
      bound = std::min(bound, exists(kk - 1) ? s * m_lo * delta[wrap(kk - 1)] : missing);
      bound = std::min(bound, exists(kk + 1) ? s * m_hi * delta[wrap(kk + 1)] : missing);
      if (widened) {
        // Eq. 11 adds S Delta_k, S Delta_{k-2}, S Delta_{k+2}; missing ones are left out.
        bound = std::min(bound, s * m_half[k] * delta[k]);
        if (exists(kk - 2)) bound = std::min(bound, s * m_lo * delta[wrap(kk - 2)]);
        if (exists(kk + 2)) bound = std::min(bound, s * m_hi * delta[wrap(kk + 2)]);
      }
      corrected[k] = s * std::max(0.0, bound);  // F^c_k = S max[0, min(...)] (eqs. 9, 11)
    }
  }

#ifdef FCTLAB_CHECK_INVARIANTS
  double before = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    before += m(i) * v[i];
    scale += std::abs(m(i) * v[i]) + std::abs(m(i) * vbar[i]);
  }
#endif

  // Paper eq. 10: V^{n+1}_i = V-bar_i - (F^c_i - F^c_{i-1}) / m_i.
  for (std::size_t i = 0; i < n; ++i)
    v[i] = vbar[i] - (right_of(i, corrected) - left_of(i, corrected)) / m(i);

#ifdef FCTLAB_CHECK_INVARIANTS
  // Contract 1: conservation of sum m_i V_i.
  double after = 0.0;
  for (std::size_t i = 0; i < n; ++i) after += m(i) * v[i];
  if (std::abs(after - before) > 1e-12 * scale + 1e-300)
    invariant_failed("sum m V not conserved", after, before, 0);
  // Contract 2: bounds of the diffused field over i-1 .. i+1, where guaranteed.
  // With open ends (Boris-Book family) the two end entries are not bounded.
  const bool open = options.open_ends && !periodic && options.limiter != FctLimiter::zalesak;
  if (bounded) {
    for (std::size_t i = open ? 1 : 0; i < (open ? n - 1 : n); ++i) {
      double lo = vbar[i], hi = vbar[i];
      if (i > 0 || periodic) {
        const double x = vbar[i > 0 ? i - 1 : n - 1];
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
      if (i + 1 < n || periodic) {
        const double x = vbar[up(i)];
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
      const double tol = 1e-12 * (std::abs(lo) + std::abs(hi)) + 1e-300;
      if (v[i] > hi + tol) invariant_failed("new maximum", v[i], hi, i);
      if (v[i] < lo - tol) invariant_failed("new minimum", v[i], lo, i);
    }
  }
#endif
}


// ---- the streaming form of the closed chain (every limiter) -------------------------------
//
// The same arithmetic as correct_chain above, entry by entry and operation by operation (so
// the results are bitwise identical; tests/test_fct.cpp, FctStreaming, compares every option
// set against fct_correct_reference), reorganised for speed: correct_chain makes six passes
// over n-sized scratch arrays (m_half, two flux passes, V-bar, Delta, F^c) plus the final
// one, i.e. about 13 arrays of n doubles streamed through memory. Here the chain is cut into
// blocks of kBlock entries, and each block makes three loops:
//   A. V-bar of the block and its halo (eqs. 6-7, the diffusive fluxes formed in registers,
//      each once: F_{i-1} is a lane shift of the vector of F_i);
//   B. F^c of its interfaces (eqs. 8-9 or 11: the antidiffusive flux and the Deltas formed in
//      registers from V~ and V-bar, each Delta once, the limiter's Delta_{k-2} .. Delta_{k+2}
//      lane shifts of three consecutive vectors of them, SlidingDeltas; for Zalesak's
//      limiter, B': the fluxes, R+/- of the entries and the limited fluxes, as
//      zalesak_limit's chain kernel);
//   C. V^{n+1} of its entries (eq. 10), written over V~; fused with B (with B's last loop for
//      Zalesak) on the interior (correct_fused): each vector of F^c is used at once, and
//      F^c_{i-1} is a lane shift of it and the previous vector.
// Only V-bar (and Zalesak's A, R+/-) are stored, in L1-sized scratch, and F^c at the ends of
// the fused range; a value taken from a register instead of being formed again is the same
// operation on the same operands: the same bits. These forms use explicit vectors (Vec; GCC
// vector extensions, 2 / 4 / 8 lanes for the baseline / AVX2 / AVX-512 variants), since a
// lane shift of a value carried from the previous iteration is not something GCC 12's
// auto-vectoriser produces. Measured on the bench machine (AMD EPYC, AVX-512, shared: the
// figures move by 10-20 %), ns per entry at N = 1e4 incl. the benchmark's restoring copy,
// BM_FctStep / Widened / Zalesak, alternating runs of the two executables: the former three
// separate loops (F^c stored and reloaded, each Delta and flux formed again from reloaded
// V-bar and V^n) 0.75-0.84 / 0.93-1.04 / 1.56-1.87; B and C fused 0.61-0.64 / 0.84-0.99 /
// 1.19-1.25; and with each Delta and diffusive flux formed once 0.54-0.55 / 0.67-0.70 / 1.15
// (AVX2: 0.97 / 1.17 / 2.05 -> 0.85 / 1.04 / 1.56). Tried and dropped: fusing A into the
// same loop as well (V-bar stored 4 vectors ahead of the interfaces being limited, which then
// reload it: 25 % slower, the loads wait for the not yet committed stores; 16 vectors ahead:
// no gain), and a software prefetch of the next block's V^n and V~ from the fused loop (no
// gain beyond the noise at N = 1e5, 1e6), and block starts moved to where v is 64-byte
// aligned (std::vector puts it 16 bytes past a boundary; no gain beyond the noise in
// alternating runs at N = 1e3 .. 1e6), and unrolling loop A and the fused loop by two (#pragma
// GCC unroll 2, which removes the register copies of the carried vectors: no gain either).
// For Zalesak, also tried and dropped: all of B' fused
// with C in one vector loop (A_{k+1} .. A_{k+kW} and R+/- of entries k+1 .. k+kW formed one
// vector ahead, A_k and R_k by lane shifts, nothing stored but V^{n+1}; bitwise the same on
// every ISA): min over alternating runs, ns per entry incl. the copy, N = 1e3 / 1e4 / 1e5 /
// 1e6, AVX-512: 1.12 / 1.06 / 1.22 / 1.83 before, 1.21 / 1.18 / 1.30 / 1.55 fused, i.e.
// slower wherever the data are in cache. Probably that loop was bound by the FP pipes, not
// by loads and stores (inferred from its code, about 42 vector FP operations per 8 entries
// then, two of them divisions; the bench VM exposes no cycle counters); the separate loops
// ran the same operations. Carrying V-bar and W by lane shifts instead of three and two
// loads was slower again (1.33 / 1.29 / 1.42 / 1.72: the shuffles compete with the
// arithmetic). B' now takes 33 vector FP operations per 8 entries with AVX-512 (V-bar 5, A
// 3, R+/- 16, C A and eq. 10 9; the exact rewrites are at zalesak_pp, zalesak_r, zalesak_c):
// min over 11 alternating runs of the two executables (the commit before and this one), ns
// per entry incl. the copy, N = 1e3 / 1e4 / 1e5 / 1e6: 1.00 / 1.13 / 1.25 / 1.77 before,
// 0.91 / 1.01 / 1.15 / 1.71 after (single pairs of runs scatter by +-10 %, and at 1e6 the
// two overlap; AVX2 at 1e3 / 1e5: 1.48 / 1.59 -> 1.30 / 1.44, baseline 3.83 / 3.91 ->
// 2.73 / 2.76). Less than the operation count (-21 %) suggests, so these loops are not bound
// by the FP pipes alone (in the R+/- loop, for one, GCC reloads V-bar and A: 9 vector loads
// per 8 entries for 5 values).
// Pitfalls met on the way: a generic lambda around the fused call is compiled for the
// default target, not the enclosing AVX-512 one, and GCC 12 did not inline it (vectors split
// into SSE2 pieces, 3.8 ns per entry); zalesak_r's former select form as `?:` on Vec<8> was
// expanded lane by lane with branches (-Wvector-operation-performance; 13 ns per entry at
// 1e5), bit blends by the comparison mask avoid it; an ordered test (f < 0) | (f > 0) on
// Vec<8> was split lane by lane too (2 ns per entry, no warning), though alone it compiles
// to one vcmpneq_oqpd; and with constant operands vmin / vmax become a comparison and a
// blend (vopaque). Memory traffic is the minimum: V^n and V~ read
// once, V^{n+1} written once (and the masses read once when given). The halo (kHalo entries
// on either side, recomputed by both neighbouring blocks) needs V~ of the last entries of the
// previous block, which that block has already overwritten with V^{n+1}: it keeps them in
// `tail` before writing.
// Only the first and last two interfaces of the chain (where the end rule applies), the halo
// before the block and the fewer than kW interfaces left after the fused vectors take the
// general per-entry code (or limit_interior); everything else is branch-free.

constexpr std::size_t kBlock = 512;  // entries per block: 2 scratch arrays of ~4 KB (L1)
constexpr std::size_t kHalo = 8;     // >= 5 = the reach of eq. 11 through V-bar and eq. 6

/// Paper eqs. 8-9, 11 on interior interfaces [k0, k1) of a block, where every Delta exists
/// and W = V~ (phoenical) or V-bar (explicit) is at w[k], w[k + 1]:
/// F_k = eta2 m_{k+1/2} (W_{k+1} - W_k) (eq. 8), Delta_j = V-bar_{j+1} - V-bar_j (eq. 9),
/// F^c_k = S max[0, min(|F_k|, S m Delta_{k-1}, S m Delta_{k+1}, ...)]. The option flags are
/// template parameters so that the loop has no control flow and vectorises; with them as
/// run-time tests inside the loop GCC 12 left the widened instances scalar and branchy
/// (measured: 8.4 ns per entry at N = 1e5 against 4.9 at 1e4, the branch predictor learning
/// the smaller repeated input). Same operations, in the same order, as limit_one in
/// correct_closed_streaming and as correct_chain, so the results are bitwise the same.
template <bool kUnit, bool kWidened, bool kSignFromDiffused, bool kPrelimit>
[[gnu::always_inline]] inline void limit_interior(std::ptrdiff_t k0, std::ptrdiff_t k1,
                                                  double eta2, const double* __restrict w,
                                                  const double* __restrict vb,
                                                  const double* __restrict ms,
                                                  double* __restrict fc) {
  for (std::ptrdiff_t k = k0; k < k1; ++k) {
    const double mhk = kUnit ? 1.0 : std::min(ms[k], ms[k + 1]);  // m_{k+1/2}
    const double f = kUnit ? eta2 * (w[k + 1] - w[k]) : eta2 * mhk * (w[k + 1] - w[k]);
    const double d0 = vb[k + 1] - vb[k];
    const double dm1 = vb[k] - vb[k - 1], dp1 = vb[k + 2] - vb[k + 1];
    const double sg = (kSignFromDiffused ? d0 : f) >= 0.0 ? 1.0 : -1.0;
    double bound = std::abs(f);
    if constexpr (kUnit) {
      (void)mhk;
      bound = std::min(bound, sg * dm1);
      bound = std::min(bound, sg * dp1);
      if constexpr (kWidened) {
        bound = std::min(bound, sg * d0);
        bound = std::min(bound, sg * (vb[k - 1] - vb[k - 2]));
        bound = std::min(bound, sg * (vb[k + 3] - vb[k + 2]));
      }
    } else {
      const double s_lo = sg * ms[k], s_hi = sg * ms[k + 1];
      bound = std::min(bound, s_lo * dm1);
      bound = std::min(bound, s_hi * dp1);
      if constexpr (kWidened) {
        bound = std::min(bound, sg * mhk * d0);
        bound = std::min(bound, s_lo * (vb[k - 1] - vb[k - 2]));
        bound = std::min(bound, s_hi * (vb[k + 3] - vb[k + 2]));
      }
    }
    const double c = sg * std::max(0.0, bound);
    if constexpr (kPrelimit) {
      fc[k] = f * d0 < 0.0 ? 0.0 : c;
    } else {
      fc[k] = c;
    }
  }
}

// ---- explicit vectors for the fused loops (GCC vector extensions) ------------------------
//
// Vectors of kW doubles: 2 (SSE2, the baseline), 4 (AVX2), 8 (AVX-512); the operations are
// the element-wise ones of the scalar code (each lane rounds exactly as the scalar operation
// does), written out so that a value of the neighbouring entry can be taken from a register
// (shift) instead of being stored and reloaded. Loads and stores go through memcpy
// (unaligned). std::min(a, b) is (b < a) ? b : a and std::max(a, b) is (a < b) ? b : a;
// vmin and vmax are those selects lane by lane (the same result, NaN and signed zeros
// included), std::abs clears the sign bit, as vabs does.
// (GCC's -Wpsabi note on these vectors is silenced for this file in limiters/CMakeLists.txt.)
// Vec, vload, vstore: core/simd_vec.hpp.
using simd::Vec;
using simd::vload;
using simd::vstore;
/// vbroadcast(x): x in every lane, bit for bit. (The former V{} + x gave +0.0 for x = -0.0:
/// +0 + -0 is +0. correct_fused's first F^c_{k0-1} and loop A's first F_{ia0-1} come through
/// here, and a -0.0 there changed the sign of a zero V^{n+1}, e.g. -0 - (-0 - +0) = +0 where
/// the reference has -0 - (-0 - -0) = -0; tests/test_fct.cpp, FctStreaming.*SignedZeros*.)
using simd::vbroadcast;
/// vbroadcast(x), hidden from GCC's constant propagation (the value is unchanged): with a
/// constant operand GCC 12 expands the select of vmin / vmax as a comparison and a blend (for
/// 0, a comparison and a zeroing move), two vector operations, where with a register operand
/// it emits one min / max instruction (Zalesak's R+/-: 21 instead of 16 operations per
/// vector, AVX-512).
template <class V>
[[gnu::always_inline]] inline V vopaque(double x) {
  V v = vbroadcast<V>(x);
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  __asm__("" : "+x"(v));
#endif
  return v;
}
template <class V>
[[gnu::always_inline]] inline V vmin(V a, V b) {
  return b < a ? b : a;
}
template <class V>
[[gnu::always_inline]] inline V vmax(V a, V b) {
  return a < b ? b : a;
}
template <int kW>
[[gnu::always_inline]] inline typename Vec<kW>::d vabs(typename Vec<kW>::d x) {
  using I = typename Vec<kW>::i;
  return (typename Vec<kW>::d)((I)x & (I{} + 0x7fffffffffffffffLL));
}
/// The lanes of the entries kS before (kS > 0) or -kS after (kS < 0) those of `cur`, from
/// the neighbouring vector `prev` (kS > 0) or `next` (kS < 0), |kS| <= kW.
template <int kW, int kS>
[[gnu::always_inline]] inline typename Vec<kW>::d shift(typename Vec<kW>::d a,
                                                        typename Vec<kW>::d b) {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  if constexpr (kW == 8) {
    // valignq by name (only ever inlined into the AVX-512 variant): the 8 lanes from lane
    // kW - kS (kS > 0) or -kS (kS < 0) of the 16 of a (low) and b (high), the shift above.
    // As a shuffle, GCC 12 emits a vpermt2pd, which needs its index vector in a register and
    // overwrites one of its sources: a register copy per shift, and in the fused loop an index
    // reloaded every iteration (widened: 45 -> 40 instructions per 8 interfaces). Measured in
    // one process, the two forms in alternating blocks (30 pairs, median ratio valignq /
    // vpermt2pd, AVX-512, Zen 5, 2026-12-18), N = 1e3 / 1e4 / 1e5 / 1e6: BM_FctStep 0.95 /
    // 0.97 / 0.97 / 0.97, widened 0.98 / 0.96 / 0.96 / 0.97, Zalesak 1.02 / 1.02 / 1.01 / 0.96.
    typename Vec<kW>::d out;
    __asm__("valignq %3, %1, %2, %0" : "=v"(out) : "v"(a), "v"(b), "i"(kS > 0 ? kW - kS : -kS));
    return out;
  }
#endif
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return __builtin_shufflevector(a, b, (kS > 0 ? kW - kS + I : -kS + I)...);
  }(std::make_index_sequence<kW>{});
}

// shift<kW, kS>(a, b) as two steps: rotate each vector by kS lanes (rot; lane i takes lane
// (i - kS) mod kW), then take each lane from the rotated a or the rotated b (join). Only
// data move, so the result is shift's, bit for bit. A loop that shifts across consecutive
// vectors then rotates each vector once and carries it to the next iteration (Shifted),
// one single-source permute and one blend per shift. This is the AVX2 form (kW = 4), where
// a two-source lane shift is a vperm2f128 and a vshufpd: on the Zen 1 bench machine (128-bit
// FP pipes) vperm2f128 is 8 micro-ops against vpermpd's 3 and vblendpd's 2 (AMD's Zen
// software optimisation guide, Agner Fog's instruction tables), and on other AVX2 cores the
// pair is the same two shuffle-port operations as before, one of them now a blend, which
// runs on any vector ALU. The baseline (one shufpd) and AVX-512 (one valignq) keep shift.
// Measured on a Zen 1 machine (AMD EPYC family 23 model 1, AVX2, no AVX-512; shared, its
// speed moving by 2x between phases), ns per entry incl. the benchmark's restoring copy, min
// over 8 alternating runs of the two executables, N = 1e3 / 1e5: BM_FctStep 6.03 / 7.05 ->
// 5.00 / 6.07, Widened 6.56 / 7.91 -> 6.15 / 7.65, FctStepZalesak 7.95 / 9.24 -> 7.62 / 9.01
// (with this, the max(0, b) of limit_vector as one instruction). Before, the AVX2 variant
// was no faster than the baseline one on that machine (BM_FctStep 3.38 against 2.74 at 1e3).
template <int kW, int kS>
[[gnu::always_inline]] inline typename Vec<kW>::d rot(typename Vec<kW>::d x) {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return __builtin_shufflevector(x, x, ((static_cast<int>(I) - kS + 2 * kW) % kW)...);
  }(std::make_index_sequence<kW>{});
}
template <int kW, int kS>
[[gnu::always_inline]] inline typename Vec<kW>::d join(typename Vec<kW>::d ra,
                                                       typename Vec<kW>::d rb) {
  constexpr int kFromA = kS > 0 ? kS : kW + kS;  // lanes [0, kFromA) come from a
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  if constexpr (kW == 4) {
    // vblendpd by name (only ever inlined into the AVX2 variant): as a shuffle, GCC 12 emits
    // the half-and-half join (kS = +-2) as a vperm2f128, the 8 micro-op instruction this
    // form is there to avoid. (The AVX2 builtins and intrinsics cannot be named in code that
    // is not itself compiled for AVX2; an asm operand can.)
    typename Vec<kW>::d out;
    __asm__("vblendpd %3, %2, %1, %0" : "=x"(out) : "x"(ra), "x"(rb), "i"((0xf << kFromA) & 0xf));
    return out;
  }
#endif
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return __builtin_shufflevector(ra, rb, (static_cast<int>(I) < kFromA ? I : kW + I)...);
  }(std::make_index_sequence<kW>{});
}
/// Whether the streaming kernels use the rotate-and-join form of shift (above).
template <int kW>
inline constexpr bool kRotateShifts = kW == 4;

/// shift<kW, kS>(a, b) along a sequence of vectors x_0, x_1, ...: constructed from x_0,
/// next(x_j) returns shift<kW, kS>(x_{j-1}, x_j) (kS > 0: lanes of the entries before x_j's),
/// and x_j becomes the one before; in the rotate-and-join form each x is rotated once.
template <int kW, int kS>
struct Shifted {
  using V = typename Vec<kW>::d;
  V held;  // x_{j-1}, or rot(x_{j-1}) in the rotate-and-join form
  explicit Shifted(V first) {
    if constexpr (kRotateShifts<kW>) {
      held = rot<kW, kS>(first);
    } else {
      held = first;
    }
  }
  [[gnu::always_inline]] V next(V x) {
    if constexpr (kRotateShifts<kW>) {
      const V r = rot<kW, kS>(x);
      const V out = join<kW, kS>(held, r);
      held = r;
      return out;
    } else {
      const V out = shift<kW, kS>(held, x);
      held = x;
      return out;
    }
  }
};

/// limit_interior for the kW interfaces k .. k+kW-1 at once, as a vector of F^c: the same
/// operations, lane by lane, in the same order. The Deltas Delta_{k-2} .. Delta_{k+2} (eq. 9)
/// of the lanes come from `deltas` (SlidingDeltas, below).
template <int kW, bool kUnit, bool kWidened, bool kSignFromDiffused, bool kPrelimit, class Deltas>
[[gnu::always_inline]] inline typename Vec<kW>::d limit_vector(std::ptrdiff_t k, double eta2,
                                                               const double* w,
                                                               const double* __restrict ms,
                                                               const Deltas& deltas) {
  using V = typename Vec<kW>::d;
  const V wk = vload<V>(w + k), wk1 = vload<V>(w + k + 1);
  V mhk{}, m0{}, m1{};
  if constexpr (!kUnit) {
    m0 = vload<V>(ms + k);
    m1 = vload<V>(ms + k + 1);
    mhk = vmin(m0, m1);  // m_{k+1/2}
  }
  V f;
  if constexpr (kUnit) {
    f = eta2 * (wk1 - wk);  // eq. 8
  } else {
    f = eta2 * mhk * (wk1 - wk);
  }
  const V d0 = deltas.at0(), dm1 = deltas.template at<1>(), dp1 = deltas.template at<-1>();
  const V zero{};
  const auto positive = (kSignFromDiffused ? d0 : f) >= zero;  // S = +1 (eq. 9), lane mask
  // S x as a sign flip: x XOR (S < 0 ? sign bit : 0). The product by +-1 is exact, so the two
  // agree bit for bit on every finite x and on infinities and signed zeros; they differ only in
  // the sign of a NaN x, and a NaN never survives here: min(b, NaN) is b, and once b is NaN
  // (NaN |F|) max(0, b) is 0 (vmin, vmax select as std::min, std::max do). The flip can run
  // on any vector ALU, the product only on the multiply pipes; measured (AVX-512, medians of
  // four alternating runs of the two executables): widened 0.66-0.77 -> 0.64-0.68 ns per
  // entry at N = 1e3 and 0.74-0.86 -> 0.72-0.79 at 1e5, Boris-Book unchanged (0.53-0.68).
  using I = typename Vec<kW>::i;
  const I flip = I(~positive) & (I{} + static_cast<long long>(0x8000000000000000ULL));
  const auto sx = [flip](V x) { return V(I(x) ^ flip); };
  V bound = vabs<kW>(f);
  if constexpr (kUnit) {
    bound = vmin(bound, sx(dm1));
    bound = vmin(bound, sx(dp1));
    if constexpr (kWidened) {
      bound = vmin(bound, sx(d0));
      bound = vmin(bound, sx(deltas.template at<2>()));
      bound = vmin(bound, sx(deltas.template at<-2>()));
    }
  } else {
    // (S m) Delta of the scalar code is S (m Delta): the rounding of a product is symmetric
    // in the sign of its operands, so both are +-(m Delta) bit for bit.
    bound = vmin(bound, sx(m0 * dm1));
    bound = vmin(bound, sx(m1 * dp1));
    if constexpr (kWidened) {
      bound = vmin(bound, sx(mhk * d0));
      bound = vmin(bound, sx(m0 * deltas.template at<2>()));
      bound = vmin(bound, sx(m1 * deltas.template at<-2>()));
    }
  }
  // max(0, b) is never NaN; with 0 in a register (vopaque) it is one max instruction, with
  // the constant GCC 12 emits a comparison and an and.
  const V c = sx(vmax(vopaque<V>(0.0), bound));
  if constexpr (kPrelimit) {
    return f * d0 < zero ? zero : c;
  } else {
    return c;
  }
}

/// Delta_j = V-bar_{j+1} - V-bar_j (eq. 9) of three consecutive vectors of interfaces,
/// [k-kW, k), [k, k+kW), [k+kW, k+2kW), each Delta formed once (one subtraction per interface);
/// the Deltas k-2 .. k+2 of the limiter are lane shifts of them. Lanes of the outer vectors
/// beyond the two next to the middle one may read V-bar outside the block's range (scratch
/// memory, in bounds): they are never used.
/// kReload (the avx2_reload variant): Delta_{k-2} .. Delta_{k+2} are formed again from V-bar
/// reloaded from L1 instead of shifted, the same subtraction of the same operands (the same
/// bits): fewer floating-point-pipe operations and more loads (measured: default_isa).
template <int kW, bool kReload = false>
struct SlidingDeltas {
  using V = typename Vec<kW>::d;
  const double* vb;
  V cur, next;
  // Delta_{k-kS} of the lanes for kS = 1, -1, 2, -2 (made in load_next; the ones a limiter
  // does not use are dead code, removed by the compiler with their Shifted state).
  V at1, atm1, at2, atm2;
  Shifted<kW, 1> s1;
  Shifted<kW, -1> sm1;
  Shifted<kW, 2> s2;
  Shifted<kW, -2> sm2;
  SlidingDeltas(const double* vbar, std::ptrdiff_t k)
      : SlidingDeltas(vbar, delta_of(vbar, k - kW), delta_of(vbar, k)) {}
  static V delta_of(const double* vbar, std::ptrdiff_t j) {
    return vload<V>(vbar + j + 1) - vload<V>(vbar + j);
  }
  V delta(std::ptrdiff_t j) const { return delta_of(vb, j); }
  void load_next(std::ptrdiff_t k) {
    next = delta(k + kW);
    if constexpr (kReload) {
      at1 = delta(k - 1);
      atm1 = delta(k + 1);
      at2 = delta(k - 2);
      atm2 = delta(k + 2);
      return;
    }
    at1 = s1.next(cur);    // shift(prev, cur)
    atm1 = sm1.next(next);  // shift(cur, next)
    if constexpr (kRotateShifts<kW>) {
      // rot<2> = rot<-2> when kW = 4: sm2 holds rot(cur) already, s2 rot(prev).
      at2 = join<kW, 2>(s2.held, sm2.held);
      s2.held = sm2.held;
    } else {
      at2 = s2.next(cur);
    }
    atm2 = sm2.next(next);
  }
  void advance() { cur = next; }
  V at0() const { return cur; }
  /// Delta_{k - kS} of each lane.
  template <int kS>
  V at() const {
    static_assert(kS == 1 || kS == -1 || kS == 2 || kS == -2);
    if constexpr (kS == 1) return at1;
    if constexpr (kS == -1) return atm1;
    if constexpr (kS == 2) return at2;
    if constexpr (kS == -2) return atm2;
  }

 private:
  // prev: the Deltas of the interfaces [k-kW, k), c: those of [k, k+kW).
  SlidingDeltas(const double* vbar, V prev, V c)
      : vb(vbar), cur(c), s1(prev), sm1(c), s2(prev), sm2(c) {}
};

/// Loops B and C fused on entries [k0, k0 + kW m) within [k0, k1): `limit(k)` gives F^c of
/// the kW interfaces k .. k+kW-1 as a vector (limit_vector, or Zalesak's C_k A_k), then
/// V^{n+1}_i = V-bar_i - (F^c_i - F^c_{i-1}) / m_i (eq. 10) of the kW entries with the same
/// indices, F^c_{i-1} taken from the previous vector by a lane shift (F^c_{k0-1}, computed
/// before, from fc). F^c is thus neither stored nor reloaded (the last one is stored, for the
/// entries after the loop). `out` holds V~ on entry, and W = V~ in the phoenical form, so
/// `limit` may read it: each vector reads W_k .. W_{k+kW} before it writes V^{n+1}_k ..
/// V^{n+1}_{k+kW-1}, and no later vector reads those. Returns the end k0 + kW m.
/// The next block's inputs (V^n, V~, and the masses unless unit), which correct_fused
/// prefetches while it works on data already in L1: entry k + kBlock of each array as it
/// reaches interface k. The block's loop A then finds them in cache, where it had waited on
/// memory while the fused loop below left it idle (loop A streams, the fused loop computes).
/// Measured (studies/bench/notes.md, tenth session; with against without in one process):
/// the leapfrog + FCT step 0.91-0.92x at N = 1e6, 0.90-0.94x at 1e7, 0.97-1.01x at 1e3 ..
/// 1e5; the kernel alone 0.92x at 1e5 and 1e6; distances of 256, 1024 and 2048 entries
/// gained less (0.93-0.95x). Addresses as integers: past the chain's end they are never
/// dereferenced (a prefetch does not fault), and no pointer is formed beyond the arrays.
struct NextBlock {
  std::uintptr_t v_old = 0, v = 0, mass = 0;  // byte address of entry k + kBlock at k = 0; 0: none
};

template <int kW, bool kUnit, class Limit>
[[gnu::always_inline]] inline std::ptrdiff_t correct_fused(std::ptrdiff_t k0, std::ptrdiff_t k1,
                                                          const Limit& limit,
                                                          const double* __restrict vb,
                                                          const double* __restrict ms,
                                                          double* __restrict fc, double* out,
                                                          const NextBlock& next) {
  using V = typename Vec<kW>::d;
  // Only the last lane of the first vector, F^c_{k0-1}, is used.
  Shifted<kW, 1> prev(vbroadcast<V>(fc[k0 - 1]));
  V last{};
  const auto step = [&](std::ptrdiff_t k) {
    if (next.v) {
      const std::uintptr_t o = static_cast<std::uintptr_t>(k) * sizeof(double);
      __builtin_prefetch(reinterpret_cast<const void*>(next.v_old + o));
      __builtin_prefetch(reinterpret_cast<const void*>(next.v + o));
      if constexpr (!kUnit) __builtin_prefetch(reinterpret_cast<const void*>(next.mass + o));
    }
    const V c = limit(k);
    const V dc = c - prev.next(c);  // F^c_i - F^c_{i-1}
    if constexpr (kUnit) {
      vstore(out + k, vload<V>(vb + k) - dc);  // eq. 10
    } else {
      vstore(out + k, vload<V>(vb + k) - dc / vload<V>(ms + k));
    }
    last = c;
  };
  std::ptrdiff_t k = k0;
  for (; k + kW <= k1; k += kW) step(k);
  if (k > k0) fc[k - 1] = last[kW - 1];
  return k;
}

/// m_i of the streaming kernels: exactly 1 without masses (kUnit), so that x / m_i and
/// m_i x are x itself and the unit-mass instances perform the paper's arithmetic.
template <bool kUnit>
[[gnu::always_inline]] inline double mass_of(const double* ms, std::ptrdiff_t i) {
  if constexpr (kUnit) {
    (void)ms, (void)i;
    return 1.0;
  } else {
    return ms[i];
  }
}

/// P+_i and P-_i (Zalesak 1979, Sec. III) of a chain entry i with both of its pairs: pair i-1
/// = (i-1, i), flux a0 = A_{i-1/2}, of which i is the second entry (terms of -a0), and pair i
/// = (i, i+1), flux a1 = A_{i+1/2}. The general path sums from +0.0, pair i-1's term first:
/// P+ = (0 + max(0, -a0)) + max(0, a1), P- = (0 + min(0, -a0)) + min(0, a1). The same bits
/// in three operations each, not five: (i) 0 + t = t for each term, since max(0, x) is +0.0
/// or x > 0 (NaN gives +0.0) and min(0, x) is +0.0 or x < 0, never -0.0 (GCC cannot see that
/// and emits the additions); (ii) max(0, -a0) = -min(-0, a0) (-a0 where a0 < 0, else +0.0),
/// and the two terms commute (IEEE addition is commutative, and neither term is NaN), so P+
/// = max(0, a1) + -min(-0, a0) = max(0, a1) - min(-0, a0) (x - y is x + (-y)); (iii) for P-
/// the terms -max(0, a0) and min(-0, a1) are those of the general path where negative and
/// -0.0 instead of +0.0 where zero: a negative term plus a zero of either sign is that term,
/// two negative ones are the same sum, so P- has the general path's bits except that it is
/// -0.0 where the general path's is +0.0, which zalesak_r needs. With two terms the order of
/// summation is immaterial; only the general path's start at +0.0 had to be matched.
[[gnu::always_inline]] inline double zalesak_pp(double a0, double a1) {
  return std::max(0.0, a1) - std::min(-0.0, a0);
}
[[gnu::always_inline]] inline double zalesak_pm(double a0, double a1) {
  return std::min(-0.0, a1) - std::max(0.0, a0);
}

/// R+/- = min(1, Q+/- / P+/-), 1 where P+/- = 0 (Zalesak 1979, eqs. of Sec. III), with
/// Q+ = m (u_max - u_low) >= 0, Q- = m (u_min - u_low) <= 0, for the fast kernels: pp = P+ is
/// never NaN and is +0.0 when zero, pm = P- is never NaN and is -0.0 when zero (the callers
/// sum their terms so, zalesak_pp / zalesak_pm). Where P != 0 this is the general path's
/// min(1, Q / P) of the same operands. Where P = 0 no select is needed: u_max and u_min take
/// the entry's own u_low as the first operand of every max / min (max(a, b) keeps a unless
/// a < b), so u_max - u_low is >= +0 or NaN and u_min - u_low <= 0 or NaN, and with m > 0
/// (fct.hpp) Q+ / +0 and Q- / -0 are +inf or NaN; min(1, +inf) = min(1, NaN) = 1 (std::min(1,
/// x) is x < 1 ? x : 1). The former form divided by (P != 0 ? P : +-1) and selected, four
/// vector operations more per vector. (With a mass < 0, Q+ / +0 could be -inf where the
/// general path has 1; no result would change even so: R is never NaN, and an R of an entry
/// with P = 0 only meets fluxes +-0 or NaN, which zalesak_c passes through as they are.)
[[gnu::always_inline]] inline void zalesak_r(double mi, double hi, double lo, double ul, double pp,
                                             double pm, double& rp, double& rm) {
  const double qp = mi * (hi - ul);
  const double qm = mi * (lo - ul);
  rp = std::min(1.0, qp / pp);
  rm = std::min(1.0, qm / pm);
}

/// The constants of zalesak_r_vector, made once per loop (vopaque).
template <class V>
struct ZalesakConstants {
  V zero = vopaque<V>(0.0), minus_zero = vopaque<V>(-0.0), one = vopaque<V>(1.0);
};

/// zalesak_pp, zalesak_pm and zalesak_r for the entries i .. i+kW-1 of a chain at once, the
/// same operations lane by lane (std::max(0, x) = 0 < x ? x : 0 is vmax(0, x), std::min(-0, x)
/// = x < -0 ? x : -0 is vmin(-0, x), std::min(1, q) is vmin(1, q)): a0, a1 the fluxes of
/// pairs i-1 and i of each lane, ms the masses (kUnit: none; 1 x is x, as with the scalar
/// code's mass_of). Stores R+ at rp + i, R- at rm + i.
template <bool kUnit, class V>
[[gnu::always_inline]] inline void zalesak_r_vector(const double* ms, std::ptrdiff_t i, V hi, V lo,
                                                    V ul, V a0, V a1, const ZalesakConstants<V>& c,
                                                    double* rp, double* rm) {
  const V pp = vmax(c.zero, a1) - vmin(c.minus_zero, a0);  // zalesak_pp
  const V pm = vmin(c.minus_zero, a1) - vmax(c.zero, a0);  // zalesak_pm
  V qp = hi - ul, qm = lo - ul;
  if constexpr (!kUnit) {
    const V m = vload<V>(ms + i);
    qp = m * qp;
    qm = m * qm;
  }
  vstore(rp + i, vmin(c.one, V(qp / pp)));
  vstore(rm + i, vmin(c.one, V(qm / pm)));
}

/// Zalesak's C_k A_k of one interface k (pair (k, k+1), flux f = A_k; Zalesak 1979, Sec. III):
/// C_k = min(R+_k, R-_{k+1}) for A > 0, min(R-_k, R+_{k+1}) for A < 0, and A = 0 stays 0 (as
/// +0.0 or -0.0). The test f != 0 must stay: R- is -0.0 at a local minimum (Q- = +0) that some
/// flux lowers (P- < 0), and R * (+-0) would flip the sign of a zero flux next to it
/// (tests/test_fct.cpp, Zalesak.*; R * f = f for f = +-0 only if R has a clear sign bit). A
/// quiet NaN A passes the test and comes back from the multiplication as it is (C is never
/// NaN), as the general path, which multiplies only A > 0 or A < 0, leaves it. (A signalling
/// NaN is quietened here, and was so before; the ordered test, (f < 0) | (f > 0), costs no
/// more on AVX-512 in isolation, but GCC 12 split it lane by lane inside the kernels.) The
/// same in both fast kernels and, lane by lane, in zalesak_c_vector.
[[gnu::always_inline]] inline double zalesak_c(double f, double rp0, double rm0, double rp1,
                                               double rm1) {
  const double c = f > 0.0 ? std::min(rp0, rm1) : std::min(rm0, rp1);
  return f != 0.0 ? c * f : f;
}
/// zalesak_c for kW interfaces k .. k+kW-1. The min of the two selected operands (the former
/// form, min(up ? R+_k : R-_k, up ? R-_{k+1} : R+_{k+1})) is, lane by lane, the select of the
/// two mins (the same operands, in the same order, as the lane's case): with AVX-512 a min and
/// a masked min, one blend fewer.
template <class V>
[[gnu::always_inline]] inline V zalesak_c_vector(V f, V rp0, V rm0, V rp1, V rm1) {
  const V zero{};
  const V c = f > zero ? vmin(rp0, rm1) : vmin(rm0, rp1);
  return f != zero ? c * f : f;
}

template <int kW, bool kUnit, FctLimiter kLimiter, bool kReload = false>
[[gnu::always_inline]] inline void correct_closed_streaming_body(
    std::span<const double> v_old, std::span<double> v, std::span<const double> mass,
    const FctEtas& eta, const FctOptions& options, FctWorkspace& work) {
  using idx = std::ptrdiff_t;
  const idx n = static_cast<idx>(v.size());
  const idx nf = n - 1;  // closed chain: interfaces 0 .. n-2
  // Scratch starts on a 64-byte boundary (+ 8 doubles of slack): the block's vector loops
  // then load and store whole cache lines.
  const std::size_t cap = std::min(v.size(), kBlock) + 2 * kHalo + 8;
  grow(work.diffused, cap);
  grow(work.limited, cap);
  const auto aligned = [](std::vector<double>& a) {
    const auto addr = reinterpret_cast<std::uintptr_t>(a.data());
    return a.data() + ((64 - addr % 64) % 64) / sizeof(double);
  };
  double* const vbar_base = aligned(work.diffused);
  double* const fc_base = aligned(work.limited);
  constexpr bool kWidened = kLimiter == FctLimiter::widened;
  constexpr bool kZalesak = kLimiter == FctLimiter::zalesak;
  // Zalesak's scratch: A_k, R+_i, R-_i of the block (same layout as V-bar and F^c).
  double* af_base = nullptr;
  double* rp_base = nullptr;
  double* rm_base = nullptr;
  if constexpr (kZalesak) {
    for (auto* a : {&work.flux, &work.a, &work.b}) grow(*a, cap);
    af_base = aligned(work.flux);
    rp_base = aligned(work.a);
    rm_base = aligned(work.b);
  }
  const bool phoenical = options.form == FctForm::phoenical;
  const bool sign_from_diffused = options.sign_from_diffused;
  const bool prelimit = options.prelimit;
  const double missing = options.open_ends ? std::numeric_limits<double>::infinity() : 0.0;
  const double eta1 = eta.diffusion, eta2 = eta.antidiffusion;
  const double* __restrict vo = v_old.data();
  double* __restrict vv = v.data();
  const double* __restrict ms = kUnit ? nullptr : mass.data();
  double tail[kHalo];  // V~ of the previous block's last kHalo entries

#ifdef FCTLAB_CHECK_INVARIANTS
  double before = 0.0, after = 0.0, scale = 0.0;
  const bool bounded = bounds_guaranteed(options, v_old, v);
  const bool open = options.open_ends && !kZalesak;  // Zalesak has no end rule
#endif
  const auto m = [&](idx i) { return mass_of<kUnit>(ms, i); };
  // m_{k+1/2} = min(m_k, m_{k+1}) (fct.hpp, "Masses").
  const auto mh = [&](idx k) {
    if constexpr (kUnit) {
      (void)k;
      return 1.0;
    } else {
      return std::min(ms[k], ms[k + 1]);
    }
  };
  // Paper eq. 6: F_k = eta1 m_{k+1/2} (V^n_{k+1} - V^n_k); 0 outside the chain (what
  // left_of/right_of return in correct_chain).
  const auto diffusive = [&](idx k) {
    if (k < 0 || k >= nf) return 0.0;
    if constexpr (kUnit) {
      return eta1 * (vo[k + 1] - vo[k]);
    } else {
      return eta1 * mh(k) * (vo[k + 1] - vo[k]);
    }
  };

  for (idx s = 0; s < n; s += static_cast<idx>(kBlock)) {
    const idx e = std::min(n, s + static_cast<idx>(kBlock));
    // Ranges (global indices), each clipped to the chain: F^c on [kc0, kc1), Delta on
    // [kd0, kd1), V-bar on [iv0, iv1).
    const idx kc0 = std::max<idx>(s - 1, 0), kc1 = std::min(e, nf);
    const idx kd0 = std::max<idx>(kc0 - 2, 0), kd1 = std::min(kc1 + 2, nf);
    const idx iv0 = kd0, iv1 = std::min(kd1 + 1, n);
    // Block-local arrays: local index = global index - s + kHalo.
    const idx off = static_cast<idx>(kHalo) - s;
    NextBlock next;  // (none for the last block)
    if (e < n) {
      constexpr auto kAhead = static_cast<std::uintptr_t>(kBlock * sizeof(double));
      next.v_old = reinterpret_cast<std::uintptr_t>(vo) + kAhead;
      next.v = reinterpret_cast<std::uintptr_t>(vv) + kAhead;
      next.mass = kUnit ? 0 : reinterpret_cast<std::uintptr_t>(ms) + kAhead;
    }
    double* __restrict vbar = vbar_base + off;  // eq. 7
    double* __restrict fc = fc_base + off;      // F^c (eqs. 9, 11)
    // V~_i: from the block's input, or for the halo before it, from tail.
    const auto vt = [&](idx i) { return i < s ? tail[i - (s - static_cast<idx>(kHalo))] : vv[i]; };

    // A. Paper eq. 7: V-bar_i = V~_i + (F_i - F_{i-1}) / m_i. Branch-free where both fluxes
    // exist and V~ is the block's own (entries max(s, 1) .. nf-1).
    const idx ia0 = std::min(std::max({iv0, s, idx{1}}), iv1);
    const idx ia1 = std::max(ia0, std::min(iv1, nf));
    const auto vbar_one = [&](idx i) {
      if constexpr (kUnit) {
        return vt(i) + (diffusive(i) - diffusive(i - 1));
      } else {
        return vt(i) + (diffusive(i) - diffusive(i - 1)) / ms[i];
      }
    };
    for (idx i = iv0; i < ia0; ++i) vbar[i] = vbar_one(i);
    // Vectors of kW entries: the diffusive flux F_i of each interface (eq. 6) is formed once,
    // F_{i-1} is its lane shift (the same value as forming it again from V^n_{i-1}, V^n_i).
    idx ia = ia0;
    if (ia1 - ia0 >= kW) {
      using V = typename Vec<kW>::d;
      const auto flux_vector = [&](idx i) {
        const V d = vload<V>(vo + i + 1) - vload<V>(vo + i);
        if constexpr (kUnit) {
          return V(eta1 * d);  // eq. 6
        } else {
          return V(eta1 * vmin(vload<V>(ms + i), vload<V>(ms + i + 1)) * d);
        }
      };
      // Only the last lane, F_{ia0-1}, is used (ia0 >= 1: interface ia0-1 exists).
      Shifted<kW, 1> f_prev(vbroadcast<V>(kUnit ? eta1 * (vo[ia0] - vo[ia0 - 1])
                                                : eta1 * mh(ia0 - 1) * (vo[ia0] - vo[ia0 - 1])));
      for (; ia + kW <= ia1; ia += kW) {
        const V f = flux_vector(ia);
        V fm1;
        if constexpr (kReload) {
          fm1 = flux_vector(ia - 1);  // F_{i-1} formed again from V^n (the same bits)
        } else {
          fm1 = f_prev.next(f);
        }
        const V df = f - fm1;  // F_i - F_{i-1}
        if constexpr (kUnit) {
          vstore(vbar + ia, vload<V>(vv + ia) + df);  // eq. 7
        } else {
          vstore(vbar + ia, vload<V>(vv + ia) + df / vload<V>(ms + ia));
        }
      }
    }
    for (idx i = ia; i < ia1; ++i) {
      if constexpr (kUnit) {
        vbar[i] = vv[i] + (eta1 * (vo[i + 1] - vo[i]) - eta1 * (vo[i] - vo[i - 1]));
      } else {
        vbar[i] = vv[i] + (eta1 * std::min(ms[i], ms[i + 1]) * (vo[i + 1] - vo[i]) -
                           eta1 * std::min(ms[i - 1], ms[i]) * (vo[i] - vo[i - 1])) /
                              ms[i];
      }
    }
    for (idx i = ia1; i < iv1; ++i) vbar[i] = vbar_one(i);

    // The next block's halo needs this block's V~, about to be overwritten (a block that is
    // not the last has kBlock >= kHalo entries); called once the interfaces before the block
    // (the halo) have read tail.
    const auto save_tail = [&] {
      if (e < n) {
        const idx t0 = e - static_cast<idx>(kHalo);
        for (idx i = 0; i < static_cast<idx>(kHalo); ++i) tail[i] = vv[t0 + i];
      }
    };
    // Once the fluxes of the block's first interfaces are known and before V^{n+1} overwrites
    // V~: no flux crosses the chain's first end; the conservation check's sum of V~ (with
    // FCTLAB_CHECK_INVARIANTS); the next block's tail.
    const auto before_writing = [&] {
      if (s - 1 < kc0) fc[s - 1] = 0.0;
#ifdef FCTLAB_CHECK_INVARIANTS
      for (idx i = s; i < e; ++i) {
        before += m(i) * vv[i];
        scale += std::abs(m(i) * vv[i]) + std::abs(m(i) * vbar[i]);
      }
#endif
      save_tail();
    };
    // C. Paper eq. 10: V^{n+1}_i = V-bar_i - (F^c_i - F^c_{i-1}) / m_i, one entry.
    const auto correct_one = [&](idx i) {
      if constexpr (kUnit) {
        vv[i] = vbar[i] - (fc[i] - fc[i - 1]);
      } else {
        vv[i] = vbar[i] - (fc[i] - fc[i - 1]) / ms[i];
      }
    };
    if constexpr (kZalesak) {
      // B'. Zalesak (1979) on the chain's pairs (k, k+1), as zalesak_limit's chain kernel with
      // low order u_low = V-bar and no V^n in the bounds (correct_chain): A_k = -F_k with F_k
      // the eq. 8 flux (antidiffusion takes F_k from entry k), prelimited if asked; R+/- of
      // the entries kc0 .. kc1; C_k A_k; F^c_k = -C_k A_k.
      double* __restrict af = af_base + off;
      double* __restrict rp = rp_base + off;
      double* __restrict rm = rm_base + off;
      const idx ka0 = std::max<idx>(kc0 - 1, 0), ka1 = std::min(kc1 + 1, nf);
      const auto antidiffusive = [&](double wk1, double wk, idx k) {
        const double f = kUnit ? eta2 * (wk1 - wk) : eta2 * mh(k) * (wk1 - wk);  // eq. 8
        const double a = -f;
        return prelimit && a * (vbar[k + 1] - vbar[k]) > 0.0 ? 0.0 : a;
      };
      const idx kb = std::min(std::max(ka0, s), ka1);  // from here on V~ is the block's own
      for (idx k = ka0; k < kb; ++k) {
        af[k] = phoenical ? antidiffusive(vt(k + 1), vt(k), k)
                          : antidiffusive(vbar[k + 1], vbar[k], k);
      }
      const double* __restrict w = phoenical ? vv : vbar;
      for (idx k = kb; k < ka1; ++k) af[k] = antidiffusive(w[k + 1], w[k], k);
      // R+/- of entries [kc0, r1); entry 0 has pair 0 only, entry n-1 pair n-2 only; P+/- as
      // in zalesak_pp / zalesak_pm (for the end entries' single terms, 0 + max(0, +-A) is
      // max(0, +-A), and P- is written as -0.0 where zero).
      const idx r1 = std::min(kc1 + 1, n);
      idx i0 = kc0;
      if (kc0 == 0) {
        zalesak_r(m(0), std::max(vbar[0], vbar[1]), std::min(vbar[0], vbar[1]), vbar[0],
                  std::max(0.0, af[0]), std::min(-0.0, af[0]), rp[0], rm[0]);
        i0 = 1;
      }
      const idx i1 = std::max(i0, std::min(r1, nf));
      idx ir = i0;
      {
        using V = typename Vec<kW>::d;
        const ZalesakConstants<V> cz;
        for (; ir + kW <= i1; ir += kW) {
          const V v0 = vload<V>(vbar + ir), vm1 = vload<V>(vbar + ir - 1);
          const V vp1 = vload<V>(vbar + ir + 1);
          zalesak_r_vector<kUnit>(ms, ir, vmax(vmax(v0, vm1), vp1), vmin(vmin(v0, vm1), vp1), v0,
                                  vload<V>(af + ir - 1), vload<V>(af + ir), cz, rp, rm);
        }
      }
      for (idx i = ir; i < i1; ++i) {
        const double hi = std::max(std::max(vbar[i], vbar[i - 1]), vbar[i + 1]);
        const double lo = std::min(std::min(vbar[i], vbar[i - 1]), vbar[i + 1]);
        zalesak_r(m(i), hi, lo, vbar[i], zalesak_pp(af[i - 1], af[i]),
                  zalesak_pm(af[i - 1], af[i]), rp[i], rm[i]);
      }
      if (r1 == n) {
        zalesak_r(m(nf), std::max(vbar[nf], vbar[nf - 1]), std::min(vbar[nf], vbar[nf - 1]),
                  vbar[nf], std::max(0.0, -af[nf - 1]), -std::max(0.0, af[nf - 1]), rp[nf],
                  rm[nf]);
      }
      // F^c_k = -C_k A_k (zalesak_c).
      const auto limit_one = [&](idx k) {
        return -zalesak_c(af[k], rp[k], rm[k], rp[k + 1], rm[k + 1]);
      };
      // The same, kW interfaces at once (correct_fused).
      const auto limit = [&](idx k) {
        using V = typename Vec<kW>::d;
        return V(-zalesak_c_vector(vload<V>(af + k), vload<V>(rp + k), vload<V>(rm + k),
                                   vload<V>(rp + k + 1), vload<V>(rm + k + 1)));
      };
      const idx kz0 = std::min(std::max(kc0, s), kc1);
      for (idx k = kc0; k < kz0; ++k) fc[k] = limit_one(k);
      before_writing();
      // B' (its last loop) + C fused on [kz0, kf): F^c in registers, V^{n+1} over V~.
      const idx kf = correct_fused<kW, kUnit>(kz0, kc1, limit, vbar, ms, fc, vv, next);
      for (idx k = kf; k < kc1; ++k) fc[k] = limit_one(k);
      if (kc1 < e) fc[e - 1] = 0.0;  // nor the last
      for (idx i = kf; i < e; ++i) correct_one(i);
    } else {
      // B. Paper eqs. 8, 9, 11: F^c_k = S max[0, min(|F_k|, S Delta_{k-1}, S Delta_{k+1}, ...)].
      // The general form, with the end rule (fct.hpp, "Chain ends"), as in correct_chain.
      const auto dl = [&](idx j) { return vbar[j + 1] - vbar[j]; };  // Delta_j (eq. 9)
      const auto limit_one = [&](idx k) {
        const double wk1 = phoenical ? vt(k + 1) : vbar[k + 1], wk = phoenical ? vt(k) : vbar[k];
        const double f = kUnit ? eta2 * (wk1 - wk) : eta2 * mh(k) * (wk1 - wk);  // eq. 8
        const double sg = (sign_from_diffused ? dl(k) : f) >= 0.0 ? 1.0 : -1.0;
        if (prelimit && f * dl(k) < 0.0) return 0.0;
        const double m_lo = m(k), m_hi = m(k + 1);
        double bound = std::abs(f);
        bound = std::min(bound, k - 1 >= 0 ? sg * m_lo * dl(k - 1) : missing);
        bound = std::min(bound, k + 1 < nf ? sg * m_hi * dl(k + 1) : missing);
        if constexpr (kWidened) {
          bound = std::min(bound, sg * mh(k) * dl(k));
          if (k - 2 >= 0) bound = std::min(bound, sg * m_lo * dl(k - 2));
          if (k + 2 < nf) bound = std::min(bound, sg * m_hi * dl(k + 2));
        }
        return sg * std::max(0.0, bound);
      };
      // Interior interfaces max(2, s) .. nf-3: every Delta exists and V~ is the block's own.
      const idx ki0 = std::min(std::max({kc0, s, idx{2}}), kc1);
      const idx ki1 = std::max(ki0, std::min(kc1, nf - 2));
      for (idx k = kc0; k < ki0; ++k) fc[k] = limit_one(k);
      before_writing();
      // B + C fused on [ki0, kf): F^c in registers, V^{n+1} written over V~.
      const double* w = phoenical ? vv : vbar;
      idx kf = ki0;
      const auto fused = [&]<bool kSfd, bool kPre>() {
        SlidingDeltas<kW, kReload> deltas(vbar, ki0);
        const auto limit = [&](idx k) {
          deltas.load_next(k);
          const auto c = limit_vector<kW, kUnit, kWidened, kSfd, kPre>(k, eta2, w, ms, deltas);
          deltas.advance();
          return c;
        };
        kf = correct_fused<kW, kUnit>(ki0, ki1, limit, vbar, ms, fc, vv, next);
        limit_interior<kUnit, kWidened, kSfd, kPre>(kf, ki1, eta2, w, vbar, ms, fc);
      };
      if (sign_from_diffused) {
        if (prelimit) {
          fused.template operator()<true, true>();
        } else {
          fused.template operator()<true, false>();
        }
      } else if (prelimit) {
        fused.template operator()<false, true>();
      } else {
        fused.template operator()<false, false>();
      }
      for (idx k = ki1; k < kc1; ++k) fc[k] = limit_one(k);
      if (kc1 < e) fc[e - 1] = 0.0;  // nor the last
      // C. Paper eq. 10 on the entries outside the fused range.
      for (idx i = s; i < ki0; ++i) correct_one(i);
      for (idx i = kf; i < e; ++i) correct_one(i);
    }
#ifdef FCTLAB_CHECK_INVARIANTS
    for (idx i = s; i < e; ++i) {
      after += m(i) * vv[i];
      // Contract 2: bounds of the diffused field over i-1 .. i+1, where guaranteed (with open
      // ends, not at the two end entries).
      if (!bounded || (open && (i == 0 || i == n - 1))) continue;
      double lo = vbar[i], hi = vbar[i];
      if (i > 0) lo = std::min(lo, vbar[i - 1]), hi = std::max(hi, vbar[i - 1]);
      if (i + 1 < n) lo = std::min(lo, vbar[i + 1]), hi = std::max(hi, vbar[i + 1]);
      const double tol = 1e-12 * (std::abs(lo) + std::abs(hi)) + 1e-300;
      if (vv[i] > hi + tol) invariant_failed("new maximum", vv[i], hi, static_cast<std::size_t>(i));
      if (vv[i] < lo - tol) invariant_failed("new minimum", vv[i], lo, static_cast<std::size_t>(i));
    }
#endif
  }
#ifdef FCTLAB_CHECK_INVARIANTS
  // Contract 1: conservation of sum m_i V_i.
  if (std::abs(after - before) > 1e-12 * scale + 1e-300)
    invariant_failed("sum m V not conserved", after, before, 0);
#endif
}

// ---- instruction-set variants ----------------------------------------------------------
//
// The streaming kernels are compiled three times: for the x86-64 baseline (SSE2), with AVX2,
// and with AVX-512 (F, VL, DQ), chosen at run time (current_isa(); fct_kernel_isa in
// fct.hpp). The targets add wider vectors only, no new arithmetic: this file is compiled
// with -ffp-contract=off (limiters/CMakeLists.txt), so no a * b + c becomes a fused
// multiply-add (GCC's default for C++ is -ffp-contract=fast, and avx512f brings FMA), and
// every operation (add, subtract, multiply, divide, min, max, compare, select) rounds
// exactly as in the baseline code: the results are bitwise the same on every variant
// (tests/test_fct.cpp runs its bitwise tests on each one the machine has). Measured on the
// bench machine (AMD EPYC, BM_FctStep, N = 1e5): 2.9 ns per entry for the baseline and 1.7
// for AVX2 with the former six-array block; with the three-loop block 1.0 (AVX2) and 0.8-0.9
// (AVX-512); the fused vector form: see the block comment of the streaming kernel, and
// studies/bench/RESULTS.md for the current figures.
// zen1 is not an instruction set of its own but a choice per limiter among the forms: eq. 9
// in the baseline's 2-lane code compiled for AVX2 (VEX encoding), the widened eq. 11 in the
// baseline form, Zalesak's limiter (the streaming kernel with it, and the chain kernel) in
// AVX2 (see default_isa).
enum class Isa { baseline, avx2, avx2_reload, zen1, avx512 };
/// The variants, narrowest first, with their names (fct_kernel_isa, fct_kernel_isas,
/// set_fct_kernel_isa).
constexpr std::pair<Isa, const char*> kIsas[] = {
    {Isa::baseline, "baseline"},
    {Isa::avx2, "avx2"},
    {Isa::avx2_reload, "avx2_reload"},
    {Isa::zen1, "zen1"},
    {Isa::avx512, "avx512"}};

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define FCTLAB_FCT_X86 1
#endif

/// The instruction sets as core/simd.hpp detects them (the FCT variants' own dispatch: its
/// zen1 and avx2_reload forms are choices within AVX2).
bool isa_supported(Isa isa) {
  switch (isa) {
    case Isa::baseline:
      return true;
    case Isa::avx2:
    case Isa::avx2_reload:
    case Isa::zen1:
      return simd::supported(simd::Isa::avx2);
    case Isa::avx512:
      return simd::supported(simd::Isa::avx512);
  }
  return false;
}

/// The default variant: the widest the CPU has, except on Zen 1 (AMD family 17h, model 1:
/// 128-bit pipes, so that every AVX2 operation is two micro-ops and a lane-crossing shuffle
/// several), where it is zen1. There, in 6 alternating rounds of the variants (min, ns per
/// entry incl. the benchmark's copy, N = 1e3 / 1e5 / 1e6, 2026-12-17), the baseline form beat
/// both AVX2 forms for the Boris-Book family (BM_FctStep baseline 2.60 / 2.63 / 4.52, avx2
/// 2.92 / 2.93 / 4.87, avx2_reload 2.72 / 2.80 / 4.70; widened 3.11 / 3.13 / 5.04, 3.51 /
/// 3.55 / 5.38, 3.59 / 3.68 / 5.58), while AVX2 stayed ahead for Zalesak's limiter, whose two
/// divisions per entry run on the division unit whatever the width (BM_FctStepZalesak 4.57 /
/// 4.65 / 6.54 baseline, 4.40 / 4.47 / 6.36 avx2; BM_ZalesakStep 3.54 / 3.68 / 5.90, 3.40 /
/// 3.46 / 5.85). The baseline's code in the VEX encoding was faster again for eq. 9 and not
/// for eq. 11 (6 rounds, N = 1e3 / 1e4 / 1e5: BM_FctStep 2.55 / 2.44 / 2.56 -> 2.26 / 2.26 /
/// 2.44, widened 3.16 / 3.06 / 3.35 -> 3.37 / 3.25 / 3.35; a second series of 5 rounds the
/// same way). (The session before had compared only the two AVX2 forms there, and made
/// avx2_reload the default.) Elsewhere with AVX2 only, the shift form: on the AVX-512 machine
/// of 2026-12-16, AVX2 forced, forming each Delta and flux once by shifts was 12 % faster
/// than reloading (the streaming kernel's block comment) and the AVX2 variant well ahead of
/// the baseline (1.7 against 2.9 ns per entry at N = 1e5 with the former block).
Isa default_isa() {
  if (isa_supported(Isa::avx512)) return Isa::avx512;
  if (!isa_supported(Isa::avx2)) return Isa::baseline;
#ifdef FCTLAB_FCT_X86
  if (__builtin_cpu_is("znver1")) return Isa::zen1;
#endif
  return Isa::avx2;
}

std::atomic<Isa>& isa_choice() {
  static std::atomic<Isa> choice{default_isa()};
  return choice;
}

Isa current_isa() { return isa_choice().load(std::memory_order_relaxed); }

template <bool kUnit, FctLimiter kLimiter>
void correct_closed_streaming_base(std::span<const double> v_old, std::span<double> v,
                                   std::span<const double> mass, const FctEtas& eta,
                                   const FctOptions& options, FctWorkspace& work) {
  correct_closed_streaming_body<2, kUnit, kLimiter>(v_old, v, mass, eta, options, work);
}

#ifdef FCTLAB_FCT_X86
template <bool kUnit, FctLimiter kLimiter, bool kReload>
[[gnu::target("avx2")]] void correct_closed_streaming_avx2(std::span<const double> v_old,
                                                           std::span<double> v,
                                                           std::span<const double> mass,
                                                           const FctEtas& eta,
                                                           const FctOptions& options,
                                                           FctWorkspace& work) {
  correct_closed_streaming_body<4, kUnit, kLimiter, kReload>(v_old, v, mass, eta, options, work);
}
/// The baseline's 2-lane code compiled for AVX2: the same vectors in the VEX encoding
/// (three-operand forms, no register copies); zen1's form for eq. 9 (default_isa).
template <bool kUnit, FctLimiter kLimiter>
[[gnu::target("avx2")]] void correct_closed_streaming_vex128(std::span<const double> v_old,
                                                             std::span<double> v,
                                                             std::span<const double> mass,
                                                             const FctEtas& eta,
                                                             const FctOptions& options,
                                                             FctWorkspace& work) {
  correct_closed_streaming_body<2, kUnit, kLimiter>(v_old, v, mass, eta, options, work);
}
template <bool kUnit, FctLimiter kLimiter>
[[gnu::target("avx512f,avx512vl,avx512dq")]] void correct_closed_streaming_avx512(
    std::span<const double> v_old, std::span<double> v, std::span<const double> mass,
    const FctEtas& eta, const FctOptions& options, FctWorkspace& work) {
  correct_closed_streaming_body<8, kUnit, kLimiter>(v_old, v, mass, eta, options, work);
}
#endif

template <bool kUnit, FctLimiter kLimiter>
void correct_closed_streaming(std::span<const double> v_old, std::span<double> v,
                              std::span<const double> mass, const FctEtas& eta,
                              const FctOptions& options, FctWorkspace& work) {
  switch (current_isa()) {
#ifdef FCTLAB_FCT_X86
    case Isa::avx512:
      return correct_closed_streaming_avx512<kUnit, kLimiter>(v_old, v, mass, eta, options, work);
    case Isa::zen1:  // per limiter, the form measured fastest on Zen 1 (default_isa)
      if constexpr (kLimiter == FctLimiter::boris_book) {
        return correct_closed_streaming_vex128<kUnit, kLimiter>(v_old, v, mass, eta, options,
                                                               work);
      }
      if constexpr (kLimiter == FctLimiter::widened) break;  // the baseline form, below
      [[fallthrough]];
    case Isa::avx2:
      return correct_closed_streaming_avx2<kUnit, kLimiter, false>(v_old, v, mass, eta, options,
                                                                   work);
    case Isa::avx2_reload:
      return correct_closed_streaming_avx2<kUnit, kLimiter, true>(v_old, v, mass, eta, options,
                                                                  work);
#endif
    default:
      break;
  }
  correct_closed_streaming_base<kUnit, kLimiter>(v_old, v, mass, eta, options, work);
}

}  // namespace

std::string fct_kernel_isa() {
  for (const auto& [isa, name] : kIsas)
    if (isa == current_isa()) return name;
  return "?";
}

std::vector<std::string> fct_kernel_isas() {
  std::vector<std::string> names;
  for (const auto& [isa, name] : kIsas)
    if (isa_supported(isa)) names.push_back(name);
  return names;
}

void set_fct_kernel_isa(const std::string& name) {
  std::vector<std::string> all;
  for (const auto& [isa, isa_name] : kIsas) {
    all.push_back(isa_name);
    if (name != isa_name) continue;
    if (!isa_supported(isa))
      throw std::invalid_argument("FCT kernel instruction set '" + name +
                                  "' is not supported by this CPU");
    isa_choice().store(isa, std::memory_order_relaxed);
    return;
  }
  unknown("FCT kernel instruction set", name, all);
}

FctEtas fct_coefficients(const FctOptions& options, double courant) {
  const double eps = std::abs(courant);
  switch (options.coefficients) {
    case FctCoefficients::constant:
      require(std::isfinite(options.diffusion) && options.diffusion >= 0.0,
              "FCT diffusion coefficient must be finite and >= 0");
      require(std::isfinite(options.antidiffusion) && options.antidiffusion >= 0.0,
              "FCT antidiffusion coefficient must be finite and >= 0");
      return {options.diffusion, options.antidiffusion};
    case FctCoefficients::boris_book:
      // Boris & Book (1976): nu = 1/6 + eps^2/3, mu = 1/6 - eps^2/6 (fourth-order phases).
      return {1.0 / 6.0 + eps * eps / 3.0, 1.0 / 6.0 - eps * eps / 6.0};
    case FctCoefficients::lcpfct: {
      // LCPFCT subroutine VELOCITY (uniform Cartesian grid, LH = 1):
      //   SCRH = min(1/6, |EPSH|)^2 / 3
      //   NULH = 1/6 + (EPSH + SCRH)(EPSH - SCRH)/3,  MULH = 1/4 - NULH/2
      //   NULH = NULH + SCRH,  MULH = MULH + SCRH
      // i.e. the Boris-Book pair with eps^2 -> eps^2 - s^2, plus s on both. The code's own
      // comment: with s = 0 the eps dependence gives fourth-order phases (uniform grid,
      // constant velocity); with s nonzero "slightly better results are obtained in some of
      // the tests". (Read from the LCPFCT library source, scivision/LCPFCT, lcpfct.f.)
      // Unlimited and in the phoenical form the two s parts nearly cancel; where the limiter
      // clips the antidiffusion, the extra diffusion s remains.
      const double t = std::min(1.0 / 6.0, eps);
      const double s = t * t / 3.0;
      const double nu = 1.0 / 6.0 + (eps + s) * (eps - s) / 3.0;
      const double mu = 0.25 - 0.5 * nu;
      return {nu + s, mu + s};
    }
  }
  throw std::invalid_argument("unknown FctCoefficients value");
}

void fct_correct(std::span<const double> v_old, std::span<double> v, std::span<const double> mass,
                 double courant, const FctOptions& options, FctWorkspace& work) {
  // A closed chain: the streaming form (the same numbers as correct_chain, one pass).
  const std::size_t n = v.size();
  require(v_old.size() == n, "fct_correct: v_old and v differ in size");
  require(mass.empty() || mass.size() == n, "fct_correct: mass must be empty or match v");
  const FctEtas eta = fct_coefficients(options, courant);
  if (n < 2) return;  // no interface: nothing moves
  const auto run = [&]<bool kUnit>() {
    switch (options.limiter) {
      case FctLimiter::boris_book:
        return correct_closed_streaming<kUnit, FctLimiter::boris_book>(v_old, v, mass, eta,
                                                                       options, work);
      case FctLimiter::widened:
        return correct_closed_streaming<kUnit, FctLimiter::widened>(v_old, v, mass, eta, options,
                                                                    work);
      case FctLimiter::zalesak:
        return correct_closed_streaming<kUnit, FctLimiter::zalesak>(v_old, v, mass, eta, options,
                                                                    work);
    }
  };
  if (mass.empty()) {
    run.template operator()<true>();
  } else {
    run.template operator()<false>();
  }
}

void fct_correct_reference(std::span<const double> v_old, std::span<double> v,
                           std::span<const double> mass, double courant,
                           const FctOptions& options, FctWorkspace& work) {
  correct_chain(v_old, v, mass, courant, options, work, /*periodic=*/false);
}

void fct_correct_periodic(std::span<const double> v_old, std::span<double> v,
                          std::span<const double> mass, double courant, const FctOptions& options,
                          FctWorkspace& work) {
  correct_chain(v_old, v, mass, courant, options, work, /*periodic=*/true);
}

namespace {

/// zalesak_limit on a chain (pair k = (k, k + 1), k = 0 .. n-2; flux k = A_{k+1/2}), the
/// operations of the general pair-graph loops in the same order (so the results are bitwise
/// the same: min and max are exact, and every sum P+/-_i receives its terms in the pair order,
/// pair i-1's first, then pair i's). Zalesak (1979), Sec. III.
///
/// Streaming form, like the Boris-Book kernel above: the chain is cut into blocks of
/// kZalesakBlock entries; per block one loop forms R+/- of its entries (and of the first entry
/// of the next block) into L1-sized scratch, and a second one limits the block's fluxes in
/// place. Memory traffic: u_low (and u_prev) read once, the fluxes read and written once.
/// The flux A_{s-1} that entry s (first of a block) needs was overwritten by the previous
/// block: it is kept in `tail` before. Both loops are branch-free explicit vectors (Vec, kW
/// lanes, as the Boris-Book kernel's): R = min(1, Q / P) for every entry, with P = +-0.0
/// where nothing enters (zalesak_pp, zalesak_r: no selects), then C A by zalesak_c_vector; the
/// scalar code around them (the end entries, the last entries of a block) takes the same
/// operations. This file is compiled with -fno-trapping-math (limiters/CMakeLists.txt):
/// without it GCC 12 keeps the selects of scalar code as branches ("control flow in loop"),
/// since an operation it would then run unconditionally could raise a floating-point flag.
/// It changes no value (the flags are never read, no trap is enabled); tests/test_fct.cpp
/// pins the bits (against the general pair-graph path). Measured (BM_ZalesakStep, N = 1e5,
/// bench machine): 15 ns per entry with the former four whole-chain passes and
/// data-dependent branches (mispredicted on rough data; 4 ns at N <= 1e4, where the
/// predictor learnt the benchmark's repeated input), about 2.5 ns with the two auto-vectorised
/// loops (AVX2), of which the two divisions took about 0.4 (measured by replacing them with
/// multiplications). Now, with the R+/- and C A loops in explicit vectors (AVX-512: 16 and 5
/// vector operations per vector, where GCC's vectorisation of the former scalar form took 24
/// and about 17) and the fluxes read in place unless prelimited (no copy into scratch): min
/// over 11 alternating runs of the commit before and this one, ns per entry incl. the copy,
/// N = 1e3 / 1e4 / 1e5 / 1e6, AVX-512: 1.34 / 1.39 / 1.54 / 2.22 before, 0.92 / 0.84 / 0.93 /
/// 1.63 after (AVX2 at 1e3 / 1e5: 1.78 / 1.85 -> 1.23 / 1.27, baseline 4.32 / 4.52 -> 2.03 /
/// 2.12).
/// studies/bench/RESULTS.md has the figures of its last full run.
constexpr std::size_t kZalesakBlock = 1024;  // 3 scratch arrays of 8 KB (L1)

template <int kW, bool kUnit, bool kPrev>
[[gnu::always_inline]] inline void zalesak_chain_body(std::span<const double> u_low,
                                                      std::span<const double> u_prev,
                                                      std::span<const double> mass,
                                                      std::span<double> flux,
                                                      ZalesakWorkspace& work,
                                                      const ZalesakOptions& options) {
  using idx = std::ptrdiff_t;
  const idx n = static_cast<idx>(u_low.size()), nf = n - 1;
  const double* __restrict ul = u_low.data();
  const double* __restrict upv = kPrev ? u_prev.data() : nullptr;
  const double* __restrict ms = kUnit ? nullptr : mass.data();
  double* __restrict a = flux.data();
  const bool prelimit = options.prelimit;
  // An entry's own extremes max/min(u_low, u_prev) (Zalesak's u^a bounds include u^n).
  const auto own_hi = [&](idx i) {
    if constexpr (kPrev) {
      return std::max(ul[i], upv[i]);
    } else {
      return ul[i];
    }
  };
  const auto own_lo = [&](idx i) {
    if constexpr (kPrev) {
      return std::min(ul[i], upv[i]);
    } else {
      return ul[i];
    }
  };
  const auto m = [&](idx i) { return mass_of<kUnit>(ms, i); };
  // Prelimiting: +A into i while u_low_{i+1} > u_low_i is diffusive (as the general form).
  const auto pre = [&](idx k) {
    const double f = a[k];
    return prelimit && f * (ul[k + 1] - ul[k]) > 0.0 ? 0.0 : f;
  };
  double tail = 0.0;  // A_{s-1} as the limiter read it (prelimited, not yet limited)
  for (idx s = 0; s < n; s += static_cast<idx>(kZalesakBlock)) {
    const idx e = std::min(n, s + static_cast<idx>(kZalesakBlock));
    const idx r1 = std::min(n, e + 1);    // R+/- of entries [s, r1)
    const idx kf1 = std::min(r1, nf);     // fluxes read: [s - 1, kf1)
    const idx kl1 = std::min(e, nf);      // fluxes limited and written: [s, kl1)
    // Block-local arrays: local index = global index - s + 1.
    double* __restrict af = work.p_plus.data() - s + 1;
    double* __restrict rp = work.r_plus.data() - s + 1;
    double* __restrict rm = work.r_minus.data() - s + 1;
    // The fluxes as the limiter reads them, fl[k] for k in [s, kf1): prelimited into af, or
    // else the input itself (a[s .. kl1) is overwritten only after both loops have read it;
    // the former copy into af cost a vector load and store per vector). A_{s-1}, overwritten
    // by the previous block, is `tail`.
    const double* fl = a;
    if (prelimit) {
      for (idx k = s; k < kf1; ++k) af[k] = pre(k);
      fl = af;
    }
    const auto flux_at = [&](idx k) { return k < s ? tail : fl[k]; };
    // Per entry: bounds over i-1, i, i+1; P+/- from pair i-1 (i is its j: -A) then pair i
    // (+A); then R+/-. Entry 0 has pair 0 only, entry n-1 pair n-2 only; the end entries'
    // single terms: P+ = 0 + max(0, +-A) is max(0, +-A) (zalesak_pp, (i)), P- is written
    // with -0.0 where zero (zalesak_pm, (iii)).
    const auto r_one = [&](idx i) {
      const double hi = std::max(std::max(own_hi(i), own_hi(i - 1)), own_hi(i + 1));
      const double lo = std::min(std::min(own_lo(i), own_lo(i - 1)), own_lo(i + 1));
      const double a0 = flux_at(i - 1), a1 = fl[i];
      zalesak_r(m(i), hi, lo, ul[i], zalesak_pp(a0, a1), zalesak_pm(a0, a1), rp[i], rm[i]);
    };
    const idx i1 = std::min(r1, nf);
    idx i0 = s;
    if (s == 0) {
      zalesak_r(m(0), std::max(own_hi(0), own_hi(1)), std::min(own_lo(0), own_lo(1)), ul[0],
                std::max(0.0, fl[0]), std::min(-0.0, fl[0]), rp[0], rm[0]);
      i0 = 1;
    } else if (s < i1) {
      r_one(s);  // A_{s-1} from tail
      i0 = s + 1;
    }
    idx ir = i0;
    {
      using V = typename Vec<kW>::d;
      const ZalesakConstants<V> cz;
      // own_hi / own_lo of the kW entries from j.
      const auto own_hi_v = [&](idx j) {
        if constexpr (kPrev) {
          return vmax(vload<V>(ul + j), vload<V>(upv + j));
        } else {
          return vload<V>(ul + j);
        }
      };
      const auto own_lo_v = [&](idx j) {
        if constexpr (kPrev) {
          return vmin(vload<V>(ul + j), vload<V>(upv + j));
        } else {
          return vload<V>(ul + j);
        }
      };
      for (; ir + kW <= i1; ir += kW) {
        const V hi = vmax(vmax(own_hi_v(ir), own_hi_v(ir - 1)), own_hi_v(ir + 1));
        const V lo = vmin(vmin(own_lo_v(ir), own_lo_v(ir - 1)), own_lo_v(ir + 1));
        zalesak_r_vector<kUnit>(ms, ir, hi, lo, vload<V>(ul + ir), vload<V>(fl + ir - 1),
                                vload<V>(fl + ir), cz, rp, rm);
      }
    }
    for (idx i = ir; i < i1; ++i) r_one(i);
    if (r1 == n) {
      const double al = flux_at(nf - 1);
      zalesak_r(m(nf), std::max(own_hi(nf), own_hi(nf - 1)), std::min(own_lo(nf), own_lo(nf - 1)),
                ul[nf], std::max(0.0, -al), -std::max(0.0, al), rp[nf], rm[nf]);
    }
    if (kl1 > s) tail = fl[kl1 - 1];
    // C_k A_k (zalesak_c), in explicit vectors (as GCC 12 vectorised the scalar form, with
    // AVX-512, it took about 17 vector operations per vector instead of 5). Each vector reads
    // its fluxes before it writes them (fl may be a).
    idx k = s;
    {
      using V = typename Vec<kW>::d;
      for (; k + kW <= kl1; k += kW) {
        vstore(a + k, zalesak_c_vector(vload<V>(fl + k), vload<V>(rp + k), vload<V>(rm + k),
                                       vload<V>(rp + k + 1), vload<V>(rm + k + 1)));
      }
    }
    for (; k < kl1; ++k) a[k] = zalesak_c(fl[k], rp[k], rm[k], rp[k + 1], rm[k + 1]);
  }
}

// The instruction-set variants, as the Boris-Book kernel's (same bits on every one).
template <bool kUnit, bool kPrev>
void zalesak_chain_base(std::span<const double> u_low, std::span<const double> u_prev,
                        std::span<const double> mass, std::span<double> flux,
                        ZalesakWorkspace& work, const ZalesakOptions& options) {
  zalesak_chain_body<2, kUnit, kPrev>(u_low, u_prev, mass, flux, work, options);
}

#ifdef FCTLAB_FCT_X86
template <bool kUnit, bool kPrev>
[[gnu::target("avx2")]] void zalesak_chain_avx2(std::span<const double> u_low,
                                                std::span<const double> u_prev,
                                                std::span<const double> mass,
                                                std::span<double> flux, ZalesakWorkspace& work,
                                                const ZalesakOptions& options) {
  zalesak_chain_body<4, kUnit, kPrev>(u_low, u_prev, mass, flux, work, options);
}
template <bool kUnit, bool kPrev>
[[gnu::target("avx512f,avx512vl,avx512dq")]] void zalesak_chain_avx512(
    std::span<const double> u_low, std::span<const double> u_prev, std::span<const double> mass,
    std::span<double> flux, ZalesakWorkspace& work, const ZalesakOptions& options) {
  zalesak_chain_body<8, kUnit, kPrev>(u_low, u_prev, mass, flux, work, options);
}
#endif

template <bool kUnit, bool kPrev>
void zalesak_chain_dispatch(std::span<const double> u_low, std::span<const double> u_prev,
                            std::span<const double> mass, std::span<double> flux,
                            ZalesakWorkspace& work, const ZalesakOptions& options) {
  switch (current_isa()) {
#ifdef FCTLAB_FCT_X86
    case Isa::avx512:
      return zalesak_chain_avx512<kUnit, kPrev>(u_low, u_prev, mass, flux, work, options);
    case Isa::avx2:
    case Isa::avx2_reload:  // the chain kernel has no lane shifts: one AVX2 form
    case Isa::zen1:
      return zalesak_chain_avx2<kUnit, kPrev>(u_low, u_prev, mass, flux, work, options);
#endif
    default:
      return zalesak_chain_base<kUnit, kPrev>(u_low, u_prev, mass, flux, work, options);
  }
}

/// The chain kernel for the given masses / u_prev (n >= 2); sizes its block scratch.
void zalesak_chain(std::span<const double> u_low, std::span<const double> u_prev,
                   std::span<const double> mass, std::span<double> flux, ZalesakWorkspace& work,
                   const ZalesakOptions& options) {
  const std::size_t cap = std::min(u_low.size(), kZalesakBlock) + 2;
  for (auto* v : {&work.p_plus, &work.r_plus, &work.r_minus}) grow(*v, cap);
  if (mass.empty()) {
    if (u_prev.empty()) {
      zalesak_chain_dispatch<true, false>(u_low, u_prev, mass, flux, work, options);
    } else {
      zalesak_chain_dispatch<true, true>(u_low, u_prev, mass, flux, work, options);
    }
  } else if (u_prev.empty()) {
    zalesak_chain_dispatch<false, false>(u_low, u_prev, mass, flux, work, options);
  } else {
    zalesak_chain_dispatch<false, true>(u_low, u_prev, mass, flux, work, options);
  }
}

}  // namespace

void zalesak_limit(std::span<const Pair> pairs, std::span<const double> u_low,
                   std::span<const double> u_prev, std::span<const double> mass,
                   std::span<double> flux, ZalesakWorkspace& work) {
  zalesak_limit(pairs, u_low, u_prev, mass, flux, work, ZalesakOptions{});
}

void zalesak_limit(std::span<const Pair> pairs, std::span<const double> u_low,
                   std::span<const double> u_prev, std::span<const double> mass,
                   std::span<double> flux, ZalesakWorkspace& work, const ZalesakOptions& options) {
  const std::size_t n = u_low.size();
  require(u_prev.empty() || u_prev.size() == n,
          "zalesak_limit: u_prev must be empty or match u_low");
  require(mass.empty() || mass.size() == n, "zalesak_limit: mass must be empty or match u_low");
  require(flux.size() == pairs.size(), "zalesak_limit: one flux per pair");
  // A chain (pair p = (p, p + 1), the FD, FV and SPH particle-order chains; its indices are
  // in range by construction): the same arithmetic in streaming loops without indexed
  // scatter (zalesak_chain above), with block-sized scratch only.
  // (A reduction without an early exit, which the compiler vectorises: the check then costs
  // a fraction of a nanosecond per pair instead of a nanosecond.)
  bool chain = n >= 2 && pairs.size() == n - 1;
  if (chain) {
    unsigned off_chain = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const auto k = static_cast<std::uint32_t>(p);
      off_chain |= static_cast<unsigned>(pairs[p].i != k) |
                   static_cast<unsigned>(pairs[p].j != k + 1);
    }
    chain = off_chain == 0;
  }
  if (chain) {
    zalesak_chain(u_low, u_prev, mass, flux, work, options);
    return;
  }
  for (const Pair& p : pairs) require(p.i < n && p.j < n, "zalesak_limit: pair index out of range");

  for (auto* a : {&work.p_plus, &work.p_minus, &work.q_plus, &work.q_minus, &work.r_plus,
                  &work.r_minus, &work.u_max, &work.u_min})
    grow(*a, n);
  double* p_plus = work.p_plus.data();
  double* p_minus = work.p_minus.data();
  double* q_plus = work.q_plus.data();
  double* q_minus = work.q_minus.data();
  double* r_plus = work.r_plus.data();
  double* r_minus = work.r_minus.data();
  double* u_max = work.u_max.data();
  double* u_min = work.u_min.data();
  const auto m = [&](std::size_t i) { return mass.empty() ? 1.0 : mass[i]; };

  // Zalesak (1979), step "u^a": each entry's own extremes of u_low and u_prev (kept in r+/r-
  // for now), then the local bounds over the entry and its pair neighbours.
  for (std::size_t i = 0; i < n; ++i) {
    r_plus[i] = r_minus[i] = u_low[i];
    if (!u_prev.empty()) {
      r_plus[i] = std::max(r_plus[i], u_prev[i]);
      r_minus[i] = std::min(r_minus[i], u_prev[i]);
    }
    u_max[i] = r_plus[i];
    u_min[i] = r_minus[i];
    p_plus[i] = p_minus[i] = 0.0;
  }
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const std::size_t i = pairs[p].i, j = pairs[p].j;
    if (i == j) {
      flux[p] = 0.0;
      continue;
    }
    u_max[i] = std::max(u_max[i], r_plus[j]);
    u_max[j] = std::max(u_max[j], r_plus[i]);
    u_min[i] = std::min(u_min[i], r_minus[j]);
    u_min[j] = std::min(u_min[j], r_minus[i]);
    // Prelimiting (Zalesak 1979; Kuzmin): +A_p into i while u_low_j > u_low_i is diffusive.
    if (options.prelimit && flux[p] * (u_low[j] - u_low[i]) > 0.0) flux[p] = 0.0;
    // P+_i, P-_i: sums of the positive and negative contributions to m_i u_i.
    const double a = flux[p];
    p_plus[i] += std::max(0.0, a);
    p_minus[i] += std::min(0.0, a);
    p_plus[j] += std::max(0.0, -a);
    p_minus[j] += std::min(0.0, -a);
  }
  // Q+_i = m_i (u_max - u_low) >= 0, Q-_i = m_i (u_min - u_low) <= 0;
  // R+/- = min(1, Q+/- / P+/-), and 1 where there is no such contribution.
  for (std::size_t i = 0; i < n; ++i) {
    q_plus[i] = m(i) * (u_max[i] - u_low[i]);
    q_minus[i] = m(i) * (u_min[i] - u_low[i]);
    r_plus[i] = p_plus[i] > 0.0 ? std::min(1.0, q_plus[i] / p_plus[i]) : 1.0;
    r_minus[i] = p_minus[i] < 0.0 ? std::min(1.0, q_minus[i] / p_minus[i]) : 1.0;
  }
  // C_p = min(R+_i, R-_j) for A_p > 0 (raises i, lowers j), min(R-_i, R+_j) for A_p < 0.
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const std::size_t i = pairs[p].i, j = pairs[p].j;
    const double a = flux[p];
    if (a > 0.0)
      flux[p] = std::min(r_plus[i], r_minus[j]) * a;
    else if (a < 0.0)
      flux[p] = std::min(r_minus[i], r_plus[j]) * a;
  }
}

void apply_pair_fluxes(std::span<const Pair> pairs, std::span<const double> flux,
                       std::span<const double> mass, std::span<double> u) {
  const std::size_t n = u.size();
  require(flux.size() == pairs.size(), "apply_pair_fluxes: one flux per pair");
  require(mass.empty() || mass.size() == n, "apply_pair_fluxes: mass must be empty or match u");
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const std::size_t i = pairs[p].i, j = pairs[p].j;
    require(i < n && j < n, "apply_pair_fluxes: pair index out of range");
    if (i == j) continue;
    if (mass.empty()) {
      u[i] += flux[p];
      u[j] -= flux[p];
    } else {
      u[i] += flux[p] / mass[i];
      u[j] -= flux[p] / mass[j];
    }
  }
}

// ---- names -----------------------------------------------------------------------------

std::vector<std::string> fct_limiter_names() { return {"boris_book", "widened", "zalesak"}; }
std::vector<std::string> fct_coefficient_names() { return {"constant", "boris_book", "lcpfct"}; }
std::vector<std::string> fct_form_names() { return {"phoenical", "explicit"}; }

FctLimiter parse_fct_limiter(const std::string& name) {
  if (name == "boris_book") return FctLimiter::boris_book;
  if (name == "widened") return FctLimiter::widened;
  if (name == "zalesak") return FctLimiter::zalesak;
  unknown("FCT limiter", name, fct_limiter_names());
}

FctCoefficients parse_fct_coefficients(const std::string& name) {
  if (name == "constant") return FctCoefficients::constant;
  if (name == "boris_book") return FctCoefficients::boris_book;
  if (name == "lcpfct") return FctCoefficients::lcpfct;
  unknown("FCT coefficient set", name, fct_coefficient_names());
}

FctForm parse_fct_form(const std::string& name) {
  if (name == "phoenical") return FctForm::phoenical;
  if (name == "explicit") return FctForm::explicit_;
  unknown("FCT form", name, fct_form_names());
}

std::string fct_limiter_name(FctLimiter l) {
  switch (l) {
    case FctLimiter::boris_book:
      return "boris_book";
    case FctLimiter::widened:
      return "widened";
    case FctLimiter::zalesak:
      return "zalesak";
  }
  return "?";
}

std::string fct_coefficients_name(FctCoefficients c) {
  switch (c) {
    case FctCoefficients::constant:
      return "constant";
    case FctCoefficients::boris_book:
      return "boris_book";
    case FctCoefficients::lcpfct:
      return "lcpfct";
  }
  return "?";
}

std::string fct_form_name(FctForm f) {
  switch (f) {
    case FctForm::phoenical:
      return "phoenical";
    case FctForm::explicit_:
      return "explicit";
  }
  return "?";
}

std::string describe_fct_limiter(FctLimiter l) {
  switch (l) {
    case FctLimiter::boris_book:
      return "Boris-Book limiter, paper eq. 9: min(S Delta_{i-1}, S Delta_{i+1}, |F|), half-width "
             "1";
    case FctLimiter::widened:
      return "widened limiter, paper eq. 11: min over S Delta_{i-2..i+2} and |F|, half-width 2";
    case FctLimiter::zalesak:
      return "Zalesak (1979) P+/Q+/R+ limiter on the chain's pairs, bounds of the diffused field";
  }
  return "?";
}

std::string describe_fct_coefficients(FctCoefficients c) {
  switch (c) {
    case FctCoefficients::constant:
      return "constant eta1 = diffusion, eta2 = antidiffusion (paper: 1/8, 1/8)";
    case FctCoefficients::boris_book:
      return "Boris-Book eta1 = 1/6 + eps^2/3, eta2 = 1/6 - eps^2/6 (eps = Courant number)";
    case FctCoefficients::lcpfct:
      return "LCPFCT (Boris et al. 1993): Boris-Book with eps^2 -> eps^2 - s^2, plus "
             "s = min(1/6,|eps|)^2/3 on both";
  }
  return "?";
}

std::string describe_fct_form(FctForm f) {
  switch (f) {
    case FctForm::phoenical:
      return "phoenical: antidiffusive fluxes from the transported values (paper eq. 8)";
    case FctForm::explicit_:
      return "explicit: antidiffusive fluxes from the diffused values";
  }
  return "?";
}

}  // namespace fctlab::limiters
