// core/simd.hpp: the run-time choice of vector width for the solvers' hot loops.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "core/simd.hpp"

namespace fctlab {
namespace {

TEST(Simd, ChoosesTheWidestAndCanBeForcedToEverySupportedOne) {
  const std::vector<simd::Isa> isas = simd::supported_isas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), simd::Isa::baseline);  // narrowest first, baseline always there
  const simd::Isa initial = simd::current_isa();
  EXPECT_EQ(initial, isas.back());  // the default: the widest
  for (const simd::Isa isa : isas) {
    EXPECT_TRUE(simd::supported(isa));
    simd::set_isa(isa);
    EXPECT_EQ(simd::current_isa(), isa) << simd::isa_name(isa);
  }
  for (const simd::Isa isa : {simd::Isa::baseline, simd::Isa::avx2, simd::Isa::avx512}) {
    if (!simd::supported(isa)) {
      EXPECT_THROW(simd::set_isa(isa), std::invalid_argument) << simd::isa_name(isa);
    }
  }
  simd::set_isa(initial);
}

TEST(Simd, ForEachIsaVisitsEverySupportedOneAndRestoresTheChoice) {
  const simd::Isa initial = simd::current_isa();
  std::vector<simd::Isa> seen;
  simd::for_each_isa([&](simd::Isa isa) {
    EXPECT_EQ(simd::current_isa(), isa);
    seen.push_back(isa);
  });
  EXPECT_EQ(seen, simd::supported_isas());
  EXPECT_EQ(simd::current_isa(), initial);
  EXPECT_THROW(simd::for_each_isa([](simd::Isa) { throw std::runtime_error("stop"); }),
               std::runtime_error);
  EXPECT_EQ(simd::current_isa(), initial);  // restored when f throws
}

TEST(Simd, DispatchedLoopsGiveTheBaselineBitsAndReturnTheirValue) {
  // A division, a square root, products and sums in a dispatched loop: bitwise the baseline's
  // on every variant (no contraction into fused multiply-adds: -ffp-contract=off), for
  // lengths around every vector width; and dispatch passes the lambda's value through, also
  // under a cap (kMax).
  const simd::Isa initial = simd::current_isa();
  for (std::size_t n : {std::size_t{1}, std::size_t{7}, std::size_t{33}, std::size_t{1000}}) {
    std::vector<double> a(n), b(n), ref(n), out(n);
    for (std::size_t i = 0; i < n; ++i) {
      a[i] = 1.0 + 0.37 * static_cast<double>(i);
      b[i] = 3.0 - 0.011 * static_cast<double>(i * i % 17);
    }
    const auto loop = [&](std::vector<double>& o) {
      const double* __restrict pa = a.data();
      const double* __restrict pb = b.data();
      double* __restrict po = o.data();
      return simd::dispatch([&]() FCTLAB_SIMD_INLINE {
        for (std::size_t i = 0; i < n; ++i) {
          po[i] = pa[i] * pb[i] + pa[i] / pb[i] + __builtin_sqrt(pa[i] * pa[i] + pb[i]);
        }
        return n;
      });
    };
    simd::set_isa(simd::Isa::baseline);
    EXPECT_EQ(loop(ref), n);
    for (const simd::Isa isa : simd::supported_isas()) {
      simd::set_isa(isa);
      std::fill(out.begin(), out.end(), 0.0);
      EXPECT_EQ(loop(out), n);
      EXPECT_EQ(std::memcmp(out.data(), ref.data(), n * sizeof(double)), 0)
          << simd::isa_name(isa) << ", n = " << n;
      EXPECT_EQ(simd::dispatch<simd::Isa::avx2>([&]() FCTLAB_SIMD_INLINE { return 2 * n; }), 2 * n);
    }
  }
  simd::set_isa(initial);
}

}  // namespace
}  // namespace fctlab
