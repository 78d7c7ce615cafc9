#pragma once
// Run-time choice of the vector instruction set for hot loops (x86-64 with GCC or Clang;
// elsewhere everything runs the baseline code).
//
//   simd::dispatch([&]() FCTLAB_SIMD_INLINE { for (...) ...; });
//   simd::dispatch<simd::Isa::avx2>(...)   // at most AVX2
//
// runs the lambda's body compiled for the widest instruction set the CPU has among the
// baseline (SSE2), AVX2 and AVX-512 (F, VL, DQ): each dispatch_* wrapper has its target
// attribute, and the always-inline lambda is compiled into each wrapper, where GCC's
// vectoriser uses that target's vectors. The wider targets add vector width only, no new
// arithmetic: the project builds with -ffp-contract=off (top-level CMakeLists.txt), so no
// a * b + c becomes a fused multiply-add (avx512f brings FMA; GCC's default for C++ would
// fuse), and every operation rounds as in the baseline: bitwise the same numbers on every
// variant (the tests that compare the variants force each one with simd::set_isa).
// Why not GCC's target_clones: it does not apply to templates and lambdas, which is where
// the solvers' loops live (their template parameters choose the physics at compile time).

#include <span>
#include <string>
#include <type_traits>
#include <vector>

/// The attribute that makes a dispatched lambda inline into each target's wrapper.
#define FCTLAB_SIMD_INLINE __attribute__((always_inline))

namespace fctlab::simd {

enum class Isa { baseline, avx2, avx512 };

/// The name of an instruction set ("baseline", "avx2", "avx512").
const char* isa_name(Isa isa);
/// Whether this CPU runs it.
bool supported(Isa isa);
/// The instruction set dispatch() uses: the widest supported, unless set_isa chose another.
Isa current_isa();
/// Forces dispatch() to `isa` (tests and benchmarks comparing the variants); throws
/// std::invalid_argument if the CPU does not support it.
void set_isa(Isa isa);
/// Every instruction set this CPU supports, narrowest first.
std::vector<Isa> supported_isas();

/// Whether every value of y is finite (std::isfinite of each), branch-free in the widest
/// vectors (simd.cpp): the run loop's per-step test of the state, the ERK adapter's norm.
bool all_finite(std::span<const double> y);

/// f(isa) with dispatch() forced to each supported instruction set in turn, narrowest first;
/// the choice before the call is restored afterwards, also when f throws (tests comparing
/// the variants).
template <class F>
void for_each_isa(F f) {
  struct Restore {
    Isa isa;
    ~Restore() { set_isa(isa); }
  } restore{current_isa()};
  for (const Isa isa : supported_isas()) {
    set_isa(isa);
    f(isa);
  }
}

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define FCTLAB_SIMD_X86 1
template <class F>
[[gnu::target("avx512f,avx512vl,avx512dq")]] decltype(auto) dispatch_avx512(const F& f) {
  return f();
}
template <class F>
[[gnu::target("avx2")]] decltype(auto) dispatch_avx2(const F& f) {
  return f();
}
#endif
template <class F>
decltype(auto) dispatch_baseline(const F& f) {
  return f();
}

/// f() in the current instruction set's code, at most kMax (a loop that measured slower in
/// wider vectors caps its width: sph/sph.cpp).
template <Isa kMax = Isa::avx512, class F>
decltype(auto) dispatch(const F& f) {
#ifdef FCTLAB_SIMD_X86
  const Isa isa = current_isa();
  if constexpr (kMax == Isa::avx512) {
    if (isa == Isa::avx512) return dispatch_avx512(f);
  }
  if constexpr (kMax != Isa::baseline) {
    if (isa != Isa::baseline) return dispatch_avx2(f);
  }
#endif
  return dispatch_baseline(f);
}

/// f(std::integral_constant<int, W>{}) in the current instruction set's code, at most kMax,
/// W being the doubles per vector of that set (baseline 2, AVX2 4, AVX-512 8): for loops
/// written in explicit vectors of W lanes (GCC vector extensions), whose width the code must
/// know. f must be an always-inline lambda (FCTLAB_SIMD_INLINE), as for dispatch().
template <Isa kMax = Isa::avx512, class F>
decltype(auto) dispatch_lanes(const F& f) {
#ifdef FCTLAB_SIMD_X86
  const Isa isa = current_isa();
  if constexpr (kMax == Isa::avx512) {
    if (isa == Isa::avx512) {
      return dispatch_avx512(
          [&]() FCTLAB_SIMD_INLINE { return f(std::integral_constant<int, 8>{}); });
    }
  }
  if constexpr (kMax != Isa::baseline) {
    if (isa != Isa::baseline) {
      return dispatch_avx2([&]() FCTLAB_SIMD_INLINE { return f(std::integral_constant<int, 4>{}); });
    }
  }
#endif
  return f(std::integral_constant<int, 2>{});
}

}  // namespace fctlab::simd
