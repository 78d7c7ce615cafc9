#include "core/simd.hpp"

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace fctlab::simd {

namespace {

Isa widest() {
  if (supported(Isa::avx512)) return Isa::avx512;
  if (supported(Isa::avx2)) return Isa::avx2;
  return Isa::baseline;
}

std::atomic<Isa>& chosen() {
  static std::atomic<Isa> isa{widest()};
  return isa;
}

}  // namespace

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::baseline: return "baseline";
    case Isa::avx2: return "avx2";
    case Isa::avx512: return "avx512";
  }
  return "?";
}

bool supported(Isa isa) {
#ifdef FCTLAB_SIMD_X86
  switch (isa) {
    case Isa::baseline: return true;
    case Isa::avx2: return __builtin_cpu_supports("avx2");
    case Isa::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512dq");
  }
  return false;
#else
  return isa == Isa::baseline;
#endif
}

Isa current_isa() { return chosen().load(std::memory_order_relaxed); }

void set_isa(Isa isa) {
  if (!supported(isa)) {
    throw std::invalid_argument(std::string("simd::set_isa: this CPU has no ") + isa_name(isa));
  }
  chosen().store(isa, std::memory_order_relaxed);
}

std::vector<Isa> supported_isas() {
  std::vector<Isa> out;
  for (Isa isa : {Isa::baseline, Isa::avx2, Isa::avx512}) {
    if (supported(isa)) out.push_back(isa);
  }
  return out;
}

namespace {

/// all_finite in the baseline's SSE2: v - v == 0 holds for every finite v and fails for an
/// infinity (inf - inf is NaN) and a NaN, exactly where std::isfinite fails; a quiet
/// comparison, two values at a time in a GCC vector of the SSE2 width (wider generic vectors
/// GCC 12 lowers to scalar compares and branches there), their masks AND-ed.
bool all_finite_sse2(const double* p, std::size_t n) {
  using Lanes = double __attribute__((vector_size(16)));
  using Mask = long long __attribute__((vector_size(16)));
  constexpr std::size_t kLanes = sizeof(Lanes) / sizeof(double);
  Mask ok = Mask{} - 1;  // all lanes true
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    Lanes d;
    std::memcpy(&d, p + i, sizeof d);
    ok &= (Mask)(d - d == 0.0);
  }
  bool all = true;
  for (std::size_t l = 0; l < kLanes; ++l) all = all && ok[l] != 0;
  for (; i < n; ++i) all = all && std::isfinite(p[i]);
  return all;
}

}  // namespace

/// No branch per value (GCC 12 vectorises neither the loop exiting at the first non-finite
/// value nor a scalar AND of floating-point comparisons): with AVX2 or AVX-512 (core/simd.hpp)
/// an OR over the values of "exponent bits all ones" (an infinity or a NaN: IEEE 754 binary64),
/// which GCC vectorises there (it has no 64-bit integer compare in SSE2: all_finite_sse2). The
/// viscous flyer at 20 um (`fctlab run --timers`): the per-step checks had taken 0.8 s of a
/// 4.4 s solve with the exiting loop.
bool all_finite(std::span<const double> y) {
  const double* p = y.data();
  const std::size_t n = y.size();
  if (simd::current_isa() == simd::Isa::baseline) return all_finite_sse2(p, n);
  return simd::dispatch([&]() FCTLAB_SIMD_INLINE {
    constexpr std::uint64_t kExponent = 0x7ff0000000000000ULL;
    std::uint64_t bad = 0;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint64_t u;
      std::memcpy(&u, p + i, sizeof u);
      bad |= (u & kExponent) == kExponent ? 1u : 0u;
    }
    return bad == 0;
  });
}

}  // namespace fctlab::simd
