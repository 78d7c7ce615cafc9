#pragma once
// Explicit vectors of doubles for loops that take a neighbour's value from a register (a lane
// shift) instead of reloading or recomputing it: the FCT kernels (limiters/fct.cpp) and the
// SPH pair sums (sph/sph.cpp). GCC vector extensions, 2 (SSE2, the baseline), 4 (AVX2) or
// 8 (AVX-512) lanes; their operations are the element-wise ones of the scalar code, each lane
// rounding as the scalar operation does (the project builds with -ffp-contract=off). Used in
// functions compiled for the matching instruction set (simd::dispatch_lanes, or the FCT
// kernels' own variants); loads and stores are unaligned (memcpy).

#include <cstddef>
#include <utility>

namespace fctlab::simd {

/// Vec<kW>::d: kW doubles; Vec<kW>::i: kW 64-bit integers (bit operations on the doubles).
template <int kW>
struct Vec;
template <>
struct Vec<2> {
  typedef double d __attribute__((vector_size(16)));
  typedef long long i __attribute__((vector_size(16)));
};
template <>
struct Vec<4> {
  typedef double d __attribute__((vector_size(32)));
  typedef long long i __attribute__((vector_size(32)));
};
template <>
struct Vec<8> {
  typedef double d __attribute__((vector_size(64)));
  typedef long long i __attribute__((vector_size(64)));
};

/// The lanes of a vector type.
template <class V>
inline constexpr int kLanesOf = sizeof(V) / sizeof(double);

template <class V>
[[gnu::always_inline]] inline V vload(const double* p) {
  V v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
template <class V>
[[gnu::always_inline]] inline void vstore(double* p, V v) {
  __builtin_memcpy(p, &v, sizeof v);
}

/// x in every lane, bit for bit (signed zeros kept; V{} + x would turn -0.0 into +0.0): x in
/// lane 0, then lane 0 everywhere, which GCC 12 emits as one broadcast (vbroadcastsd). Written
/// as a store into each lane it became, for 8 lanes, eight masked broadcasts in a chain, and in
/// the SPH fused pass (M_0 of a run, kSame) GCC rebuilt that chain inside the loop: ten
/// instructions per vector of particles on the way to the stress rate.
template <class V>
[[gnu::always_inline]] inline V vbroadcast(double x) {
  V v{};
  v[0] = x;
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return __builtin_shufflevector(v, v, (static_cast<int>(I) * 0)...);
  }(std::make_index_sequence<kLanesOf<V>>{});
}

}  // namespace fctlab::simd
