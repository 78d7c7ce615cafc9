// Tests of the shared FCT module (limiters/fct.hpp): the contracts written in its header
// (conservation, no new extrema, zero fluxes), the reduction to the paper's formulas with
// equal masses, the end rule, Zalesak's limiter on a random pair graph, the names, and the
// classic square-wave advection check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "limiters/fct.hpp"

namespace {

using namespace fctlab::limiters;

// ---- helpers ---------------------------------------------------------------------------

enum class Masses { none, equal, unequal };

std::vector<double> random_values(std::mt19937_64& rng, std::size_t n, double lo, double hi) {
  std::uniform_real_distribution<double> d(lo, hi);
  std::vector<double> v(n);
  for (double& x : v) x = d(rng);
  return v;
}

std::vector<double> make_masses(Masses kind, std::size_t n, std::mt19937_64& rng) {
  switch (kind) {
    case Masses::none:
      return {};
    case Masses::equal:
      return std::vector<double>(n, 3.7);
    case Masses::unequal:
      return random_values(rng, n, 0.2, 5.0);
  }
  return {};
}

double mass_of(const std::vector<double>& m, std::size_t i) { return m.empty() ? 1.0 : m[i]; }

double total(const std::vector<double>& m, const std::vector<double>& v) {
  double s = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) s += mass_of(m, i) * v[i];
  return s;
}

double abs_total(const std::vector<double>& m, const std::vector<double>& v) {
  double s = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) s += std::abs(mass_of(m, i) * v[i]);
  return s;
}

struct Config {
  FctLimiter limiter;
  FctCoefficients coefficients;
  FctForm form;
  bool prelimit;
  bool sign_from_diffused;
  bool open_ends = false;

  FctOptions options() const {
    FctOptions o;
    o.limiter = limiter;
    o.coefficients = coefficients;
    o.form = form;
    o.prelimit = prelimit;
    o.sign_from_diffused = sign_from_diffused;
    o.open_ends = open_ends;
    return o;
  }
  std::string name() const {
    return fct_limiter_name(limiter) + "/" + fct_coefficients_name(coefficients) + "/" +
           fct_form_name(form) + (prelimit ? "/prelimit" : "") +
           (sign_from_diffused ? "/lcpfct_sign" : "") + (open_ends ? "/open_ends" : "");
  }
  /// Contract 2 of fct.hpp: where the bounds are guaranteed.
  bool bounded() const {
    return limiter != FctLimiter::boris_book || prelimit || sign_from_diffused ||
           form == FctForm::explicit_;
  }
};

std::vector<Config> all_configs() {
  std::vector<Config> c;
  for (FctLimiter l : {FctLimiter::boris_book, FctLimiter::widened, FctLimiter::zalesak})
    for (FctCoefficients k :
         {FctCoefficients::constant, FctCoefficients::boris_book, FctCoefficients::lcpfct})
      for (FctForm f : {FctForm::phoenical, FctForm::explicit_})
        for (bool pre : {false, true})
          for (bool sgn : {false, true})
            for (bool open : {false, true}) c.push_back({l, k, f, pre, sgn, open});
  return c;
}

void correct(bool periodic, const std::vector<double>& v_old, std::vector<double>& v,
             const std::vector<double>& m, double courant, const FctOptions& o, FctWorkspace& w) {
  if (periodic)
    fct_correct_periodic(v_old, v, m, courant, o, w);
  else
    fct_correct(v_old, v, m, courant, o, w);
}

/// The diffused field V-bar of a configuration: the same call with antidiffusion 0 (contract 3,
/// itself checked against the paper's eq. 7 in FctZeroFluxes below).
std::vector<double> diffused_field(bool periodic, const std::vector<double>& v_old,
                                   const std::vector<double>& v_tilde, const std::vector<double>& m,
                                   double courant, const FctOptions& o) {
  FctOptions d;
  d.coefficients = FctCoefficients::constant;
  d.diffusion = fct_coefficients(o, courant).diffusion;
  d.antidiffusion = 0.0;
  std::vector<double> v = v_tilde;
  FctWorkspace w;
  correct(periodic, v_old, v, m, courant, d, w);
  return v;
}

/// Largest excursion of v beyond [min, max] of vbar over i-1 .. i+1 (0 if none), over all
/// entries or, with skip_ends, all but the first and the last.
double bound_violation(bool periodic, const std::vector<double>& vbar, const std::vector<double>& v,
                       bool skip_ends = false) {
  const std::size_t n = v.size();
  double worst = 0.0;
  for (std::size_t i = skip_ends ? 1 : 0; i < (skip_ends ? n - 1 : n); ++i) {
    double lo = vbar[i], hi = vbar[i];
    for (int d : {-1, 1}) {
      const auto j = static_cast<std::ptrdiff_t>(i) + d;
      if (!periodic && (j < 0 || j >= static_cast<std::ptrdiff_t>(n))) continue;
      const double x = vbar[static_cast<std::size_t>((j + static_cast<std::ptrdiff_t>(n)) %
                                                     static_cast<std::ptrdiff_t>(n))];
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    worst = std::max({worst, v[i] - hi, lo - v[i]});
  }
  return worst;
}

/// An independent, literal transcription of paper eqs. 6-11 for unit masses, with the end
/// rule of fct.hpp for closed chains (eq. 9 terms: missing Delta = 0; eq. 11 extra terms:
/// left out). Used to check that the module reduces to the paper's formulas.
std::vector<double> paper_fct(bool periodic, const std::vector<double>& vn,
                              const std::vector<double>& vt, double eta1, double eta2,
                              bool widened) {
  const int n = static_cast<int>(vn.size());
  const int nf = periodic ? n : n - 1;
  auto at = [&](const std::vector<double>& a, int i) { return a[((i % n) + n) % n]; };
  std::vector<double> F(n, 0.0), vbar(n), A(n, 0.0), D(n, 0.0), Fc(n, 0.0), out(n);
  for (int i = 0; i < nf; ++i) F[i] = eta1 * (at(vn, i + 1) - vn[i]);  // eq. 6
  auto flux = [&](const std::vector<double>& f, int k) {
    if (periodic) return at(f, k);
    return (k >= 0 && k < nf) ? f[k] : 0.0;
  };
  for (int i = 0; i < n; ++i) vbar[i] = vt[i] + (flux(F, i) - flux(F, i - 1));  // eq. 7
  for (int i = 0; i < nf; ++i) {
    A[i] = eta2 * (at(vt, i + 1) - vt[i]);  // eq. 8
    D[i] = at(vbar, i + 1) - vbar[i];       // Delta_i
  }
  auto has = [&](int k) { return periodic || (k >= 0 && k < nf); };
  auto delta = [&](int k) { return periodic ? at(D, k) : D[k]; };
  for (int i = 0; i < nf; ++i) {
    const double S = A[i] >= 0 ? 1.0 : -1.0;
    double m = std::abs(A[i]);
    m = std::min(m, has(i - 1) ? S * delta(i - 1) : 0.0);  // eq. 9
    m = std::min(m, has(i + 1) ? S * delta(i + 1) : 0.0);
    if (widened) {  // eq. 11
      m = std::min(m, S * D[i]);
      if (has(i - 2)) m = std::min(m, S * delta(i - 2));
      if (has(i + 2)) m = std::min(m, S * delta(i + 2));
    }
    Fc[i] = S * std::max(0.0, m);
  }
  for (int i = 0; i < n; ++i) out[i] = vbar[i] - (flux(Fc, i) - flux(Fc, i - 1));  // eq. 10
  return out;
}

// ---- contract 1: conservation ----------------------------------------------------------

TEST(FctConservation, EveryConfigurationMassesAndEnds) {
  std::mt19937_64 rng(12345);
  for (const Config& c : all_configs()) {
    for (Masses mk : {Masses::none, Masses::equal, Masses::unequal}) {
      for (bool periodic : {false, true}) {
        for (std::size_t n : {1u, 2u, 3u, 4u, 7u, 64u}) {
          for (int trial = 0; trial < 3; ++trial) {
            const auto m = make_masses(mk, n, rng);
            const auto v_old = random_values(rng, n, -1.0, 1.0);
            auto v = random_values(rng, n, -1.0, 1.0);
            const double before = total(m, v), scale = abs_total(m, v) + abs_total(m, v_old);
            FctWorkspace w;
            correct(periodic, v_old, v, m, 0.37, c.options(), w);
            EXPECT_NEAR(total(m, v), before, 1e-13 * scale)
                << c.name() << " masses " << int(mk) << " periodic " << periodic << " n " << n;
            for (double x : v) ASSERT_TRUE(std::isfinite(x)) << c.name();
          }
        }
      }
    }
  }
}

/// Runs body once per instruction-set variant of the streaming kernels this CPU has (they
/// must all give the same bits), restoring the default afterwards.
template <class Body>
void on_every_isa(Body body) {
  const std::string chosen = fct_kernel_isa();
  for (const std::string& isa : fct_kernel_isas()) {
    set_fct_kernel_isa(isa);
    SCOPED_TRACE("instruction set " + isa);
    body();
  }
  set_fct_kernel_isa(chosen);
}

TEST(FctStreaming, KernelIsaChoice) {
  const auto isas = fct_kernel_isas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), "baseline");
  // The widest one by default; with AVX2 but no AVX-512, avx2, or zen1 on a Zen 1.
  const std::string widest = isas.back();
  if (widest == "zen1") {
    EXPECT_EQ(isas, (std::vector<std::string>{"baseline", "avx2", "avx2_reload", "zen1"}));
    EXPECT_TRUE(fct_kernel_isa() == "avx2" || fct_kernel_isa() == "zen1");
  } else {
    EXPECT_EQ(fct_kernel_isa(), widest);
  }
  EXPECT_THROW(set_fct_kernel_isa("sse9"), std::invalid_argument);
}

/// fct_correct (the streaming kernels) against fct_correct_reference on the same input: the
/// same bits in every entry, NaN payloads and signs included.
void expect_bitwise_reference(const Config& c, Masses mk, const std::vector<double>& m,
                              const std::vector<double>& v_old, std::vector<double> v) {
  auto v_ref = v;
  FctWorkspace w1, w2;
  fct_correct(v_old, v, m, 0.41, c.options(), w1);
  fct_correct_reference(v_old, v_ref, m, 0.41, c.options(), w2);
  std::size_t differ = 0, first = v.size();
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (std::memcmp(&v[i], &v_ref[i], sizeof(double)) != 0) {
      ++differ;
      first = std::min(first, i);
    }
  }
  EXPECT_EQ(differ, 0u) << c.name() << " masses " << int(mk) << " n " << v.size()
                        << ": first at " << first;
}

TEST(FctStreaming, BitwiseTheReferenceFormForEveryConfiguration) {
  // fct_correct runs a blocked streaming kernel (blocks of 512 entries with a halo, the
  // transported values of the previous block's end carried over); fct_correct_reference the
  // plain pass-per-equation form. Same operations in the same order: the same bits, for every
  // option set, mass kind and size, from tiny chains to several blocks, and on data with
  // exact zeros and equal neighbours (Delta = 0, F = 0), on every instruction-set variant.
  on_every_isa([] {
    std::mt19937_64 rng(2024);
    for (const Config& c : all_configs()) {
      for (Masses mk : {Masses::none, Masses::unequal}) {
        for (std::size_t n : {2u, 3u, 5u, 6u, 11u, 511u, 512u, 513u, 1030u, 2100u}) {
          const auto m = make_masses(mk, n, rng);
          auto v_old = random_values(rng, n, -1.0, 1.0);
          auto v = random_values(rng, n, -1.0, 1.0);
          for (std::size_t i = 3; i < n; i += 17) v[i] = v[i - 1];  // a flat pair
          for (std::size_t i = 5; i < n; i += 23) v_old[i] = v_old[i - 1] = 0.0;
          expect_bitwise_reference(c, mk, m, v_old, v);
        }
      }
    }
  });
}

TEST(FctTied, WindowedIsBitwiseTheGatheredChainForEveryConfiguration) {
  // fct_correct_tied (limiters/fct_tied.cpp): the pieces between the ties filtered in place
  // and a window of 16 entries each side of each tie filtered again as one chain must give the
  // gathered chain's bits (an entry's result depends on the input within 4 of it). Ties near
  // the chain's ends, several ties, pieces of every length down to the fall-back's 31, on
  // every instruction-set variant; and the gathered chain is fct_correct of the merged entries.
  on_every_isa([] {
    std::mt19937_64 rng(77);
    const std::vector<std::pair<std::size_t, std::vector<std::size_t>>> layouts = {
        {40, {0}},        {40, {38}},       {40, {5}},          {90, {20, 60}},
        {90, {3, 40, 80}}, {200, {31, 63}}, {200, {31, 62}},    {1100, {500, 530, 700}},
        {64, {31}},       {100, {10, 50, 90}}};
    for (const Config& c : all_configs()) {
      for (const auto& [n, ties] : layouts) {
        const auto m = make_masses(Masses::unequal, n, rng);
        auto v_old = random_values(rng, n, -1.0, 1.0);
        auto v = random_values(rng, n, -1.0, 1.0);
        for (std::size_t k : ties) {  // tied pairs moved as one
          v_old[k + 1] = v_old[k];
          v[k + 1] = v[k];
        }
        auto gathered = v, windowed = v;
        FctWorkspace w;
        FctTiedWorkspace tw;
        fct_correct_tied(v_old, gathered, m, ties, 0.41, c.options(), w, tw, false);
        fct_correct_tied(v_old, windowed, m, ties, 0.41, c.options(), w, tw, true);
        std::size_t differ = 0;
        for (std::size_t i = 0; i < n; ++i) {
          differ += std::memcmp(&gathered[i], &windowed[i], sizeof(double)) != 0;
        }
        EXPECT_EQ(differ, 0u) << c.name() << " n " << n << " first tie " << ties[0];
        for (std::size_t k : ties) EXPECT_EQ(windowed[k], windowed[k + 1]) << c.name();
        // The gathered chain by hand: merged masses and mass-weighted values.
        std::vector<double> mo, mv, mm;
        std::size_t t = 0;
        for (std::size_t i = 0; i < n; ++i) {
          if (t < ties.size() && ties[t] == i) {
            const double s = m[i] + m[i + 1];
            mo.push_back((m[i] * v_old[i] + m[i + 1] * v_old[i + 1]) / s);
            mv.push_back((m[i] * v[i] + m[i + 1] * v[i + 1]) / s);
            mm.push_back(s);
            ++i;
            ++t;
          } else {
            mo.push_back(v_old[i]);
            mv.push_back(v[i]);
            mm.push_back(m[i]);
          }
        }
        fct_correct(mo, mv, mm, 0.41, c.options(), w);
        EXPECT_EQ(std::memcmp(&mv[0], &gathered[0], sizeof(double)), 0) << c.name();
        EXPECT_EQ(std::memcmp(&mv.back(), &gathered.back(), sizeof(double)), 0) << c.name();
        // Momentum sum_i m_i v_i is that of the input (the FCT fluxes are antisymmetric).
        double before = 0, after = 0, scale = 0;
        for (std::size_t i = 0; i < n; ++i) {
          before += m[i] * v[i];
          after += m[i] * windowed[i];
          scale += m[i] * (std::abs(v[i]) + std::abs(v_old[i]));
        }
        EXPECT_NEAR(after, before, 1e-13 * scale) << c.name();
      }
    }
  });
  FctWorkspace w;
  FctTiedWorkspace tw;
  std::vector<double> a(10, 0.0), b(10, 0.0);
  const std::vector<std::size_t> adjacent = {3, 4}, outside = {9};
  EXPECT_THROW(fct_correct_tied(a, b, {}, adjacent, 0.4, FctOptions{}, w, tw),
               std::invalid_argument);
  EXPECT_THROW(fct_correct_tied(a, b, {}, outside, 0.4, FctOptions{}, w, tw),
               std::invalid_argument);
}

TEST(FctStreaming, BitwiseTheReferenceFormWithNonFiniteValues) {
  // The vector kernels take S x as a sign flip where the reference multiplies by S = +-1
  // (limiters/fct.cpp, limit_vector): the same bits except for the sign of a NaN, which must
  // never reach a result. NaNs, infinities and negative zeros scattered through V^n and V~
  // must therefore give the reference's bits, NaN payloads and signs included, for every
  // option set, mass kind and variant.
  on_every_isa([] {
    std::mt19937_64 rng(99);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (const Config& c : all_configs()) {
      for (Masses mk : {Masses::none, Masses::unequal}) {
        for (std::size_t n : {40u, 600u, 1100u}) {
          const auto m = make_masses(mk, n, rng);
          auto v_old = random_values(rng, n, -1.0, 1.0);
          auto v = random_values(rng, n, -1.0, 1.0);
          for (std::size_t i = 7; i < n; i += 97) v[i] = nan;
          for (std::size_t i = 13; i < n; i += 89) v_old[i] = -nan;
          for (std::size_t i = 21; i < n; i += 101) v[i] = (i % 2 ? inf : -inf);
          for (std::size_t i = 30; i < n; i += 53) v[i] = v_old[i] = -0.0;
          expect_bitwise_reference(c, mk, m, v_old, v);
        }
      }
    }
  });
}

TEST(FctStreaming, BitwiseTheReferenceFormWithSignedZerosAtFusedLoopStarts) {
  // The fused vector loops take F^c_{k0-1} (and loop A F_{ia0-1}) from a vector broadcast; a
  // broadcast written as V{} + x turned a -0.0 into +0.0, and V^{n+1}_{k0} = V-bar - (F^c_{k0}
  // - F^c_{k0-1}) then came out +0.0 where the reference has -0.0 (V-bar = F^c_{k0} =
  // F^c_{k0-1} = -0.0). Placed at the first fused interface of each block (2, 512, 1024): for
  // the Boris-Book family V^n = (-1, +0, +0, -0, 10), V~ = (0.01, -0, -1) from k0-2 and k0-1
  // (F_{k0} - F_{k0-1} = -0 - +0, both F^c zero with S = -1); for Zalesak V^n = (+0, +0, +0,
  // -0, 1), V~ = (+0, -0, 1) (A_{k0-1} = +0, and A_{k0} < 0 lowers the local minimum k0:
  // R-_{k0} = +0 / P- = -0.0). Each pattern, rest random, every option set, mass kind and
  // instruction-set variant.
  on_every_isa([] {
    std::mt19937_64 rng(4242);
    const double z = -0.0;
    const std::vector<double> vo_bb = {-1.0, 0.0, 0.0, z, 10.0}, v_bb = {0.01, z, -1.0};
    const std::vector<double> vo_za = {0.0, 0.0, 0.0, z, 1.0}, v_za = {0.0, z, 1.0};
    for (const Config& c : all_configs()) {
      for (Masses mk : {Masses::none, Masses::unequal}) {
        for (int pattern = 0; pattern < 2; ++pattern) {
          const std::size_t n = 1100;
          const auto m = make_masses(mk, n, rng);
          auto v_old = random_values(rng, n, -1.0, 1.0);
          auto v = random_values(rng, n, -1.0, 1.0);
          for (std::size_t k0 : {2u, 512u, 1024u}) {
            const auto& po = pattern == 0 ? vo_bb : vo_za;
            const auto& pv = pattern == 0 ? v_bb : v_za;
            for (std::size_t j = 0; j < po.size(); ++j) v_old[k0 - 2 + j] = po[j];
            for (std::size_t j = 0; j < pv.size(); ++j) v[k0 - 1 + j] = pv[j];
          }
          expect_bitwise_reference(c, mk, m, v_old, v);
        }
      }
    }
  });
}

// ---- contract 2: no new extrema --------------------------------------------------------

TEST(FctBounds, NoNewExtremaOnRandomFields) {
  std::mt19937_64 rng(777);
  for (const Config& c : all_configs()) {
    if (!c.bounded()) continue;  // eq. 9 as printed, phoenical: see the zigzag test below
    for (Masses mk : {Masses::none, Masses::equal, Masses::unequal}) {
      for (bool periodic : {false, true}) {
        for (int trial = 0; trial < 20; ++trial) {
          const std::size_t n = trial < 5 ? 3 + static_cast<std::size_t>(trial) : 80;
          const auto m = make_masses(mk, n, rng);
          const auto v_old = random_values(rng, n, -1.0, 1.0);
          // Half the trials: an independent V~ (worst case); half: a nearby, realistic one.
          auto v = v_old;
          const auto noise = random_values(rng, n, -1.0, 1.0);
          for (std::size_t i = 0; i < n; ++i) v[i] = (trial % 2 ? 0.1 * v[i] : 0.0) + noise[i];
          const auto vbar = diffused_field(periodic, v_old, v, m, 0.4, c.options());
          FctWorkspace w;
          correct(periodic, v_old, v, m, 0.4, c.options(), w);
          const bool skip_ends = c.open_ends && !periodic && c.limiter != FctLimiter::zalesak;
          EXPECT_LE(bound_violation(periodic, vbar, v, skip_ends), 1e-13)
              << c.name() << " masses " << int(mk) << " periodic " << periodic << " n " << n;
        }
      }
    }
  }
}

TEST(FctBounds, MinMassRuleKeepsDiffusionConvexWithUnequalMasses) {
  // V~ = V^n = a step in [0, 1], masses varying by 25x, the largest coefficients (LCPFCT at
  // Courant 0.9: eta1 = 0.43). With m_{k+1/2} = min(m_k, m_{k+1}) the diffusion step is a
  // convex combination, so V-bar stays in [0, 1], and so does V after any bounded limiter,
  // filter after filter. (With the arithmetic mean of the masses it would not.)
  std::mt19937_64 rng(99);
  const std::size_t n = 60;
  const auto m = make_masses(Masses::unequal, n, rng);
  for (const Config& c : all_configs()) {
    if (!c.bounded() || c.open_ends) continue;
    std::vector<double> v(n, 0.0);
    for (std::size_t i = 20; i < 40; ++i) v[i] = 1.0;
    FctWorkspace w;
    const double before = total(m, v);
    for (int step = 0; step < 50; ++step) {
      const auto v_old = v;
      fct_correct(v_old, v, m, 0.9, c.options(), w);
      for (double x : v) {
        ASSERT_LE(x, 1.0 + 1e-13) << c.name();
        ASSERT_GE(x, -1e-13) << c.name();
      }
    }
    EXPECT_NEAR(total(m, v), before, 1e-12) << c.name();
  }
}

TEST(FctBounds, PaperEq9CanCreateExtremumOnZigzagPrelimitPrevents) {
  // A zigzag whose transported differences disagree in sign with the diffused ones: V~ =
  // 0,1,0,1,... and V^n a larger, opposite zigzag, so that diffusion flips the pattern. Eq. 9
  // (S = sign F, no check of Delta_i) then lets both fluxes of a peak pull it down, past its
  // neighbours: a new extremum. This is a property of eq. 9 as printed, kept as the default.
  const std::size_t n = 8;
  std::vector<double> vt(n), vn(n);
  for (std::size_t i = 0; i < n; ++i) {
    vt[i] = i % 2 ? 1.0 : 0.0;
    vn[i] = i % 2 ? 2.0 : -1.0;  // deviation 3 times that of V~: diffusion flips the zigzag
  }
  FctOptions o;
  o.limiter = FctLimiter::boris_book;
  o.antidiffusion = 0.5;  // large enough for the fluxes not to be bounded by |F|
  const auto vbar = diffused_field(true, vn, vt, {}, 0.0, o);
  auto v = vt;
  FctWorkspace w;
  fct_correct_periodic(vn, v, {}, 0.0, o, w);
  EXPECT_GT(bound_violation(true, vbar, v), 0.1) << "eq. 9 should overshoot on this zigzag";

  for (int variant = 0; variant < 3; ++variant) {
    FctOptions fixed = o;
    if (variant == 0) fixed.prelimit = true;
    if (variant == 1) fixed.sign_from_diffused = true;
    if (variant == 2) fixed.limiter = FctLimiter::widened;
    auto u = vt;
    fct_correct_periodic(vn, u, {}, 0.0, fixed, w);
    EXPECT_LE(bound_violation(true, vbar, u), 1e-14) << "variant " << variant;
  }
}

// ---- contract 3: zero fluxes -----------------------------------------------------------

TEST(FctZeroFluxes, AntidiffusionZeroGivesPaperDiffusedFieldExactly) {
  std::mt19937_64 rng(5);
  for (bool periodic : {false, true}) {
    for (FctLimiter l : {FctLimiter::boris_book, FctLimiter::widened, FctLimiter::zalesak}) {
      const std::size_t n = 31;
      const auto vn = random_values(rng, n, -2.0, 2.0);
      const auto vt = random_values(rng, n, -2.0, 2.0);
      FctOptions o;
      o.limiter = l;
      o.diffusion = 0.15;
      o.antidiffusion = 0.0;
      auto v = vt;
      FctWorkspace w;
      correct(periodic, vn, v, {}, 0.3, o, w);
      const auto ref = paper_fct(periodic, vn, vt, 0.15, 0.0, false);  // = eq. 7 only
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(v[i], ref[i]) << "entry " << i;
    }
  }
}

TEST(FctZeroFluxes, AntidiffusionZeroWithMassesGivesMassWeightedDiffusion) {
  std::mt19937_64 rng(6);
  const std::size_t n = 17;
  const auto m = make_masses(Masses::unequal, n, rng);
  const auto vn = random_values(rng, n, -1.0, 1.0);
  const auto vt = random_values(rng, n, -1.0, 1.0);
  FctOptions o;
  o.diffusion = 0.2;
  o.antidiffusion = 0.0;
  auto v = vt;
  FctWorkspace w;
  fct_correct(vn, v, m, 0.0, o, w);
  for (std::size_t i = 0; i < n; ++i) {
    // m_i V-bar_i = m_i V~_i + F_i - F_{i-1}, F_k = eta1 min(m_k, m_{k+1}) (V^n_{k+1} - V^n_k)
    double f_right = 0.0, f_left = 0.0;
    if (i + 1 < n) f_right = 0.2 * std::min(m[i], m[i + 1]) * (vn[i + 1] - vn[i]);
    if (i > 0) f_left = 0.2 * std::min(m[i - 1], m[i]) * (vn[i] - vn[i - 1]);
    EXPECT_NEAR(v[i], vt[i] + (f_right - f_left) / m[i], 1e-15);
  }
}

TEST(FctZeroFluxes, NoDiffusionNoAntidiffusionGivesTransportedField) {
  std::mt19937_64 rng(7);
  for (const Config& c : all_configs()) {
    if (c.coefficients != FctCoefficients::constant) continue;
    FctOptions o = c.options();
    o.diffusion = 0.0;
    o.antidiffusion = 0.0;
    const auto vn = random_values(rng, 25, -1.0, 1.0);
    const auto vt = random_values(rng, 25, -1.0, 1.0);
    for (Masses mk : {Masses::none, Masses::unequal}) {
      const auto m = make_masses(mk, 25, rng);
      auto v = vt;
      FctWorkspace w;
      fct_correct(vn, v, m, 0.5, o, w);
      for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(v[i], vt[i]) << c.name();
    }
  }
}

TEST(FctZeroFluxes, SmoothLinearFieldIsUntouchedAwayFromClosedEnds) {
  // A linear field has no curvature: diffusion adds nothing inside, and the antidiffusion of
  // a linear profile is uniform, so every inner entry gains and loses the same: V~ comes
  // back. At a closed end the end interface is diffused but (mirror rule) not antidiffused,
  // so the last two entries are rounded; with open_ends the whole ramp comes back.
  const std::size_t n = 20;
  std::vector<double> v0(n);
  for (std::size_t i = 0; i < n; ++i) v0[i] = 0.5 + 0.1 * static_cast<double>(i);
  for (const Config& c : all_configs()) {
    if (c.limiter == FctLimiter::zalesak) continue;  // Zalesak: see the bounds tests instead
    auto v = v0;
    FctWorkspace w;
    fct_correct(v0, v, {}, 0.25, c.options(), w);
    if (c.coefficients == FctCoefficients::constant && c.form == FctForm::phoenical) {
      for (std::size_t i = 0; i < n; ++i) {
        if (c.open_ends || (i >= 2 && i + 2 < n)) {
          EXPECT_NEAR(v[i], v0[i], 1e-14) << c.name() << " entry " << i;
        }
      }
      if (!c.open_ends) {
        EXPECT_NEAR(v[0], v0[0] + 0.125 * 0.1, 1e-14) << c.name();  // diffused only
        EXPECT_NEAR(v[n - 1], v0[n - 1] - 0.125 * 0.1, 1e-14) << c.name();
      }
    } else {
      for (std::size_t i = 2; i + 2 < n; ++i)  // eta1 != eta2 or explicit: inner entries only
        EXPECT_NEAR(v[i], v0[i], 1e-14) << c.name() << " entry " << i;
    }
  }
}

// ---- equal masses: exactly the paper ---------------------------------------------------

TEST(FctPaperForm, EqualMassesReduceToPaperEquations) {
  std::mt19937_64 rng(11);
  for (bool periodic : {false, true}) {
    for (bool widened : {false, true}) {
      for (int trial = 0; trial < 10; ++trial) {
        const std::size_t n = 40;
        const auto vn = random_values(rng, n, -1.0, 1.0);
        auto vt = vn;
        const auto noise = random_values(rng, n, -0.3, 0.3);
        for (std::size_t i = 0; i < n; ++i) vt[i] += noise[i];
        const auto ref = paper_fct(periodic, vn, vt, 0.125, 0.125, widened);
        FctOptions o;
        o.limiter = widened ? FctLimiter::widened : FctLimiter::boris_book;
        FctWorkspace w;
        auto v = vt;  // no masses: the paper's arithmetic
        correct(periodic, vn, v, {}, 0.2, o, w);
        auto u = vt;  // equal masses 3.7: the same to round-off
        correct(periodic, vn, u, std::vector<double>(n, 3.7), 0.2, o, w);
        for (std::size_t i = 0; i < n; ++i) {
          EXPECT_NEAR(v[i], ref[i], 4e-16) << "periodic " << periodic << " entry " << i;
          EXPECT_NEAR(u[i], ref[i], 1e-14) << "periodic " << periodic << " entry " << i;
        }
      }
    }
  }
}

// ---- ends ------------------------------------------------------------------------------

TEST(FctEnds, NoAntidiffusionAcrossEndInterfacesOfBorisBookFamily) {
  // A step at each end: antidiffusion across interfaces 0 and n-2 is forbidden (a missing
  // Delta counts as 0), so the end entries keep their diffused values.
  const std::size_t n = 12;
  std::vector<double> v0(n, 1.0);
  v0[0] = 0.0;
  v0[n - 1] = 0.0;
  for (FctLimiter l : {FctLimiter::boris_book, FctLimiter::widened}) {
    FctOptions o;
    o.limiter = l;
    const auto vbar = diffused_field(false, v0, v0, {}, 0.0, o);
    auto v = v0;
    FctWorkspace w;
    fct_correct(v0, v, {}, 0.0, o, w);
    EXPECT_EQ(v[0], vbar[0]);
    EXPECT_EQ(v[n - 1], vbar[n - 1]);
    EXPECT_DOUBLE_EQ(vbar[0], 0.125);
  }
}

TEST(FctEnds, WidenedLimiterLeavesOutMissingOuterTerms) {
  // Interface 1 (entries 1, 2) in a rising profile: eq. 11's S Delta_{-1} does not exist and
  // is left out, so the widened limiter antidiffuses there just as eq. 9 does.
  std::vector<double> vn = {0.0, 0.0, 0.1, 0.9, 1.0, 1.0, 1.0, 1.0};
  std::vector<double> vt = {0.0, 0.02, 0.2, 0.8, 0.98, 1.0, 1.0, 1.0};
  FctOptions o;
  o.limiter = FctLimiter::widened;
  const auto ref = paper_fct(false, vn, vt, 0.125, 0.125, true);
  auto v = vt;
  FctWorkspace w;
  fct_correct(vn, v, {}, 0.0, o, w);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], ref[i], 1e-15);
  const auto vbar = diffused_field(false, vn, vt, {}, 0.0, o);
  EXPECT_NE(v[1], vbar[1]) << "interface 1 should carry antidiffusion";
}

TEST(FctEnds, TinyChains) {
  FctWorkspace w;
  for (const Config& c : all_configs()) {
    for (bool periodic : {false, true}) {
      std::vector<double> empty_old, empty;
      correct(periodic, empty_old, empty, {}, 0.5, c.options(), w);
      std::vector<double> one_old = {2.0}, one = {3.0};
      correct(periodic, one_old, one, {}, 0.5, c.options(), w);
      EXPECT_EQ(one[0], 3.0);
      std::vector<double> two_old = {0.0, 1.0}, two = {0.2, 0.9};
      const double before = two[0] + two[1];
      correct(periodic, two_old, two, {}, 0.5, c.options(), w);
      EXPECT_NEAR(two[0] + two[1], before, 1e-15);
    }
  }
}

// ---- coefficients, options, input errors, workspace ------------------------------------

TEST(FctCoefficientSets, Formulas) {
  FctOptions o;
  o.coefficients = FctCoefficients::boris_book;
  for (double eps : {0.0, 0.2, -0.5, 1.0}) {
    const FctEtas e = fct_coefficients(o, eps);
    EXPECT_DOUBLE_EQ(e.diffusion, 1.0 / 6.0 + eps * eps / 3.0);
    EXPECT_DOUBLE_EQ(e.antidiffusion, 1.0 / 6.0 - eps * eps / 6.0);
  }
  o.coefficients = FctCoefficients::lcpfct;
  // eps = 0: s = 0, the Boris-Book values.
  EXPECT_DOUBLE_EQ(fct_coefficients(o, 0.0).diffusion, 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(fct_coefficients(o, 0.0).antidiffusion, 1.0 / 6.0);
  // eps = 0.1 < 1/6: s = eps^2/3 = 1/300.
  {
    const double eps = 0.1, s = eps * eps / 3.0;
    const FctEtas e = fct_coefficients(o, eps);
    EXPECT_NEAR(e.diffusion, 1.0 / 6.0 + (eps * eps - s * s) / 3.0 + s, 1e-15);
    EXPECT_NEAR(e.antidiffusion, 1.0 / 6.0 - (eps * eps - s * s) / 6.0 + s, 1e-15);
  }
  // eps = 0.5 > 1/6: s saturates at (1/6)^2/3 = 1/108.
  {
    const double eps = 0.5, s = 1.0 / 108.0;
    const FctEtas e = fct_coefficients(o, eps);
    EXPECT_NEAR(e.diffusion, 1.0 / 6.0 + (eps * eps - s * s) / 3.0 + s, 1e-15);
    EXPECT_NEAR(e.antidiffusion, 1.0 / 6.0 - (eps * eps - s * s) / 6.0 + s, 1e-15);
    // LCPFCT's own form: MULH = 1/4 - NULH/2 before the s is added to both.
    EXPECT_NEAR(e.antidiffusion - s, 0.25 - 0.5 * (e.diffusion - s), 1e-15);
  }
  o.coefficients = FctCoefficients::constant;
  o.diffusion = 0.1;
  o.antidiffusion = 0.05;
  EXPECT_EQ(fct_coefficients(o, 0.9).diffusion, 0.1);
  EXPECT_EQ(fct_coefficients(o, 0.9).antidiffusion, 0.05);
  o.diffusion = -0.1;
  EXPECT_THROW(fct_coefficients(o, 0.0), std::invalid_argument);
  o.diffusion = std::nan("");
  EXPECT_THROW(fct_coefficients(o, 0.0), std::invalid_argument);
}

TEST(FctOptionsTest, HalfWidth) {
  FctOptions o;
  o.limiter = FctLimiter::boris_book;
  EXPECT_EQ(o.half_width(), 1);
  o.limiter = FctLimiter::widened;
  EXPECT_EQ(o.half_width(), 2);
}

TEST(FctInput, MismatchedSizesThrow) {
  FctWorkspace w;
  FctOptions o;
  std::vector<double> a(5, 0.0), b(4, 0.0), m(3, 1.0);
  EXPECT_THROW(fct_correct(a, b, {}, 0.1, o, w), std::invalid_argument);
  std::vector<double> c(5, 0.0);
  EXPECT_THROW(fct_correct(a, c, m, 0.1, o, w), std::invalid_argument);
  EXPECT_THROW(fct_correct_periodic(a, b, {}, 0.1, o, w), std::invalid_argument);
}

TEST(FctWorkspaceTest, NoReallocationInSteadyState) {
  std::mt19937_64 rng(3);
  for (FctLimiter l : {FctLimiter::boris_book, FctLimiter::widened, FctLimiter::zalesak}) {
    FctOptions o;
    o.limiter = l;
    FctWorkspace w;
    const auto m = make_masses(Masses::unequal, 100, rng);
    auto vn = random_values(rng, 100, 0.0, 1.0);
    auto v = random_values(rng, 100, 0.0, 1.0);
    // Warm-up: one call of each form sizes the workspace (the closed chain and the ring take
    // different Zalesak paths, which size different scratch arrays).
    fct_correct(vn, v, m, 0.3, o, w);
    {
      std::vector<double> vs(v.begin(), v.begin() + 50), vns(vn.begin(), vn.begin() + 50),
          ms(m.begin(), m.begin() + 50);
      fct_correct_periodic(vns, vs, ms, 0.3, o, w);
    }
    auto pointers = [&] {
      return std::vector<const void*>{w.diffused.data(),
                                      w.flux.data(),
                                      w.limited.data(),
                                      w.a.data(),
                                      w.b.data(),
                                      w.pairs.data(),
                                      w.zalesak.p_plus.data(),
                                      w.zalesak.r_minus.data(),
                                      w.zalesak.u_max.data()};
    };
    const auto first = pointers();
    for (int k = 0; k < 10; ++k) {
      fct_correct(vn, v, m, 0.3, o, w);
      std::vector<double> vs(v.begin(), v.begin() + 50), vns(vn.begin(), vn.begin() + 50),
          ms(m.begin(), m.begin() + 50);
      fct_correct_periodic(vns, vs, ms, 0.3, o, w);  // a smaller n reuses the same storage
      EXPECT_EQ(pointers(), first) << fct_limiter_name(l);
    }
  }
}

// ---- names -----------------------------------------------------------------------------

TEST(FctNames, ParseRoundTripAndUnknownNameListsAllowed) {
  for (const auto& n : fct_limiter_names()) EXPECT_EQ(fct_limiter_name(parse_fct_limiter(n)), n);
  for (const auto& n : fct_coefficient_names())
    EXPECT_EQ(fct_coefficients_name(parse_fct_coefficients(n)), n);
  for (const auto& n : fct_form_names()) EXPECT_EQ(fct_form_name(parse_fct_form(n)), n);
  EXPECT_EQ(parse_fct_form("explicit"), FctForm::explicit_);
  for (FctLimiter l : {FctLimiter::boris_book, FctLimiter::widened, FctLimiter::zalesak})
    EXPECT_FALSE(describe_fct_limiter(l).empty());
  for (FctCoefficients c :
       {FctCoefficients::constant, FctCoefficients::boris_book, FctCoefficients::lcpfct})
    EXPECT_FALSE(describe_fct_coefficients(c).empty());
  EXPECT_FALSE(describe_fct_form(FctForm::phoenical).empty());
  try {
    parse_fct_limiter("wide");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'wide'"), std::string::npos) << msg;
    for (const auto& n : fct_limiter_names()) EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
  EXPECT_THROW(parse_fct_coefficients("lcp"), std::invalid_argument);
  EXPECT_THROW(parse_fct_form("implicit"), std::invalid_argument);
}

// ---- Zalesak on a general pair graph ---------------------------------------------------

TEST(Zalesak, RandomPairGraph) {
  std::mt19937_64 rng(2024);
  const std::size_t n = 60;
  std::uniform_int_distribution<std::uint32_t> pick(0, n - 1);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Pair> pairs;
    for (int p = 0; p < 200; ++p)
      pairs.push_back({pick(rng), pick(rng)});  // duplicates, i == j too
    pairs.push_back({3, 3});
    const auto m = make_masses(trial % 2 ? Masses::unequal : Masses::none, n, rng);
    const auto u_low = random_values(rng, n, -1.0, 1.0);
    const auto u_prev = trial % 4 < 2 ? random_values(rng, n, -1.0, 1.0) : std::vector<double>{};
    const auto raw = random_values(rng, pairs.size(), -0.5, 0.5);
    const bool prelimit = trial % 3 == 0;
    auto flux = raw;
    ZalesakWorkspace w;
    zalesak_limit(pairs, u_low, u_prev, m, flux, w, ZalesakOptions{prelimit});
    // C_p in [0, 1]
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      if (raw[p] == 0.0) continue;
      const double c = flux[p] / raw[p];
      EXPECT_GE(c, 0.0);
      EXPECT_LE(c, 1.0);
      if (pairs[p].i == pairs[p].j) {
        EXPECT_EQ(flux[p], 0.0);
      }
      if (prelimit && raw[p] * (u_low[pairs[p].j] - u_low[pairs[p].i]) > 0.0) {
        EXPECT_EQ(flux[p], 0.0);
      }
    }
    // bounds, computed independently
    std::vector<double> hi(n), lo(n);
    for (std::size_t i = 0; i < n; ++i) {
      hi[i] = lo[i] = u_low[i];
      if (!u_prev.empty()) {
        hi[i] = std::max(hi[i], u_prev[i]);
        lo[i] = std::min(lo[i], u_prev[i]);
      }
    }
    auto hi0 = hi, lo0 = lo;
    for (const Pair& p : pairs) {
      hi[p.i] = std::max(hi[p.i], hi0[p.j]);
      hi[p.j] = std::max(hi[p.j], hi0[p.i]);
      lo[p.i] = std::min(lo[p.i], lo0[p.j]);
      lo[p.j] = std::min(lo[p.j], lo0[p.i]);
    }
    auto u = u_low;
    apply_pair_fluxes(pairs, flux, m, u);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_LE(u[i], hi[i] + 1e-14) << "trial " << trial << " entry " << i;
      EXPECT_GE(u[i], lo[i] - 1e-14) << "trial " << trial << " entry " << i;
    }
    EXPECT_NEAR(total(m, u), total(m, u_low), 1e-13 * (abs_total(m, u_low) + 1.0));
    // Something should survive the limiter (the test is not vacuous).
    double kept = 0.0;
    for (double f : flux) kept += std::abs(f);
    EXPECT_GT(kept, 0.0);
  }
}

/// zalesak_limit on the chain (k, k + 1) of n = u_low.size() entries, and on the same pairs
/// plus a self-pair (ignored: flux 0, no contribution), which sends the same problem down the
/// general pair-graph path. Returns the interfaces whose results differ in any bit (and
/// checks that the self-pair's flux came back 0).
std::vector<std::size_t> chain_vs_general(const std::vector<double>& u_low,
                                          const std::vector<double>& u_prev,
                                          const std::vector<double>& m,
                                          const std::vector<double>& raw, ZalesakOptions opt) {
  const std::size_t n = u_low.size();
  std::vector<Pair> chain(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k)
    chain[k] = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k + 1)};
  auto general = chain;
  general.push_back({0, 0});
  auto f_chain = raw;
  auto f_general = raw;
  f_general.push_back(0.25);
  ZalesakWorkspace w1, w2;
  zalesak_limit(chain, u_low, u_prev, m, f_chain, w1, opt);
  zalesak_limit(general, u_low, u_prev, m, f_general, w2, opt);
  EXPECT_EQ(f_general.back(), 0.0);
  std::vector<std::size_t> differ;
  for (std::size_t k = 0; k + 1 < n; ++k)
    if (std::memcmp(&f_chain[k], &f_general[k], sizeof(double)) != 0) differ.push_back(k);
  return differ;
}

TEST(Zalesak, ChainFastPathIsBitwiseTheGeneralPairGraph) {
  // zalesak_limit takes a streaming path when the pairs are a chain (k, k + 1); appending a
  // self-pair (ignored: flux 0, no contribution) sends the same problem down the general
  // pair-graph path. Both must give the same bits, with and without masses, u_prev and
  // prelimiting, including fluxes of exactly zero, on every instruction-set variant.
  on_every_isa([] {
    std::mt19937_64 rng(77);
    // Sizes up to 331, then sizes around the chain kernel's block length (1024 entries) and
    // several blocks, so that the carried flux of the block boundary is exercised.
    const std::size_t big[] = {1023, 1024, 1025, 1026, 2048, 2049, 3000, 5000};
    for (int trial = 0; trial < 56; ++trial) {
      const std::size_t n = trial < 48 ? 2 + static_cast<std::size_t>(trial) * 7 : big[trial - 48];
      const auto m = make_masses(trial % 2 ? Masses::unequal : Masses::none, n, rng);
      const auto u_low = random_values(rng, n, -1.0, 1.0);
      const auto u_prev = trial % 4 < 2 ? random_values(rng, n, -1.0, 1.0) : std::vector<double>{};
      auto raw = random_values(rng, n - 1, -0.5, 0.5);
      if (n > 3) raw[1] = 0.0;
      const auto differ = chain_vs_general(u_low, u_prev, m, raw, ZalesakOptions{trial % 3 == 0});
      EXPECT_TRUE(differ.empty()) << "trial " << trial << " n " << n << ": " << differ.size()
                                  << " interfaces differ, the first " << differ.front();
    }
  });
}

TEST(Zalesak, ChainFastPathIsBitwiseTheGeneralPairGraphWithNonFiniteValues) {
  // The chain kernel drops the general path's tests P > 0, P < 0 (limiters/fct.cpp,
  // zalesak_pp, zalesak_pm, zalesak_r): R = min(1, Q / P), with P+ = +0.0 and P- = -0.0 where
  // nothing enters, is 1 there only because Q / P is then +inf or NaN. It keeps the test A != 0
  // of C A: R- is -0.0 at a local minimum (Q- = +0) that a flux lowers, and a zero flux next to
  // it would otherwise come out -0.0 * +0.0 = -0.0. So: entries with P = 0 (two zero fluxes)
  // and Q != 0, local minima next to a zero flux, fluxes +-0, +-inf and NaN (with payloads),
  // values NaN, +-inf and -0.0 in u_low and u_prev: the general path's bits, NaN payloads and
  // signs included, with and without masses, u_prev and prelimiting, on every variant.
  on_every_isa([] {
    std::mt19937_64 rng(31);
    const double inf = std::numeric_limits<double>::infinity();
    const auto nan_with = [](std::uint64_t bits) {
      double x;
      std::memcpy(&x, &bits, sizeof x);
      return x;
    };
    const double nan1 = nan_with(0x7ff8000000000123ULL), nan2 = nan_with(0xfff8000000000456ULL);
    for (int trial = 0; trial < 24; ++trial) {
      const std::size_t n = trial < 16 ? 3 + static_cast<std::size_t>(trial) * 13
                                       : 1020 + static_cast<std::size_t>(trial - 16) * 3;
      const auto m = make_masses(trial % 2 ? Masses::unequal : Masses::none, n, rng);
      auto u_low = random_values(rng, n, -1.0, 1.0);
      auto u_prev = trial % 4 < 2 ? random_values(rng, n, -1.0, 1.0) : std::vector<double>{};
      auto raw = random_values(rng, n - 1, -0.5, 0.5);
      for (std::size_t k = 2; k + 1 < n; k += 7) raw[k] = raw[k - 1] = 0.0;  // P = 0 at k
      for (std::size_t k = 4; k + 1 < n; k += 11) raw[k] = -0.0;
      for (std::size_t k = 5; k + 1 < n; k += 13) raw[k] = k % 2 ? nan1 : nan2;
      for (std::size_t k = 8; k + 1 < n; k += 17) raw[k] = k % 2 ? inf : -inf;
      for (std::size_t i = 10; i + 1 < n; i += 19) {  // a lowered local minimum, zero flux next
        u_low[i] = -2.0;
        if (!u_prev.empty()) u_prev[i] = -2.0;
        raw[i - 1] = 0.3;
        raw[i] = i % 2 ? 0.0 : -0.0;
      }
      for (std::size_t i = 12; i < n; i += 29) u_low[i] = nan1;
      for (std::size_t i = 15; i < n; i += 31) u_low[i] = i % 2 ? inf : -inf;
      for (std::size_t i = 3; i < n; i += 23) u_low[i] = -0.0;
      if (!u_prev.empty())
        for (std::size_t i = 7; i < n; i += 37) u_prev[i] = i % 2 ? nan2 : -inf;
      const auto differ = chain_vs_general(u_low, u_prev, m, raw, ZalesakOptions{trial % 3 == 0});
      EXPECT_TRUE(differ.empty()) << "trial " << trial << " n " << n << ": " << differ.size()
                                  << " interfaces differ, the first " << differ.front();
    }
  });
}

TEST(Zalesak, ZeroFluxesLeaveLowOrderSolution) {
  std::mt19937_64 rng(8);
  const std::vector<Pair> pairs = {{0, 1}, {1, 2}, {2, 0}};
  const auto u_low = random_values(rng, 3, -1.0, 1.0);
  std::vector<double> flux(3, 0.0);
  ZalesakWorkspace w;
  zalesak_limit(pairs, u_low, {}, {}, flux, w);
  auto u = u_low;
  apply_pair_fluxes(pairs, flux, {}, u);
  EXPECT_EQ(u, u_low);
}

TEST(Zalesak, UnlimitedWhenBoundsAreWide) {
  // Small fluxes between entries whose neighbours give ample room pass unchanged (C = 1).
  // Pair (1, 2): +0.01 raises entry 1 (0.4, bound 0.6) and lowers entry 2 (0.6, bound 0.4).
  const std::vector<Pair> pairs = {{0, 1}, {1, 2}, {2, 3}};
  const std::vector<double> u_low = {0.0, 0.4, 0.6, 1.0};
  std::vector<double> flux = {0.0, 0.01, 0.0};
  ZalesakWorkspace w;
  zalesak_limit(pairs, u_low, {}, {}, flux, w);
  EXPECT_EQ(flux[1], 0.01);
  // ... whereas lowering the minimum entry 0 is forbidden outright (R-_0 = 0).
  std::vector<double> down = {-0.01, 0.0, 0.0};
  zalesak_limit(pairs, u_low, {}, {}, down, w);
  EXPECT_EQ(down[0], 0.0);
}

TEST(Zalesak, InputErrors) {
  ZalesakWorkspace w;
  std::vector<double> u(3, 0.0), f(1, 0.0), f2(2, 0.0);
  const std::vector<Pair> bad = {{0, 3}};
  EXPECT_THROW(zalesak_limit(bad, u, {}, {}, f, w), std::invalid_argument);
  const std::vector<Pair> ok = {{0, 1}};
  EXPECT_THROW(zalesak_limit(ok, u, {}, {}, f2, w), std::invalid_argument);
  std::vector<double> m2(2, 1.0);
  EXPECT_THROW(zalesak_limit(ok, u, {}, m2, f, w), std::invalid_argument);
  EXPECT_THROW(apply_pair_fluxes(bad, f, {}, u), std::invalid_argument);
}

// ---- the classic advection check -------------------------------------------------------
// A 20-cell square wave on a 200-cell periodic grid, Courant 0.2, 800 steps (160 cells of
// travel). Relative L1 = sum |u - exact| / sum |exact|.

constexpr int kCells = 200, kWidth = 20, kSteps = 800;
constexpr double kCourant = 0.2;

std::vector<double> square_wave(int shift) {
  std::vector<double> u(kCells, 0.0);
  for (int i = 0; i < kWidth; ++i) u[static_cast<std::size_t>((30 + i + shift) % kCells)] = 1.0;
  return u;
}

std::size_t wrap(int i) { return static_cast<std::size_t>((i % kCells + kCells) % kCells); }

/// Lax-Wendroff for u_t + u_x = 0.
void lax_wendroff(const std::vector<double>& u, std::vector<double>& out) {
  const double c = kCourant;
  for (int i = 0; i < kCells; ++i) {
    const double l = u[wrap(i - 1)], r = u[wrap(i + 1)], m = u[wrap(i)];
    out[wrap(i)] = m - 0.5 * c * (r - l) + 0.5 * c * c * (r - 2.0 * m + l);
  }
}

/// Forward-Euler centred transport, LCPFCT's own transport (its fluxes are
/// HADUDTH (RHOO(I) + RHOO(I-1)), no eps^2 term): the Boris-Book coefficients carry the
/// eps^2/2 diffusion that makes it stable.
void centred_euler(const std::vector<double>& u, std::vector<double>& out) {
  for (int i = 0; i < kCells; ++i)
    out[wrap(i)] = u[wrap(i)] - 0.5 * kCourant * (u[wrap(i + 1)] - u[wrap(i - 1)]);
}

struct Result {
  double l1, max, min;
};

Result measure(const std::vector<double>& u) {
  const auto exact = square_wave(static_cast<int>(std::lround(kCourant * kSteps)));
  double e = 0.0, s = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    e += std::abs(u[i] - exact[i]);
    s += std::abs(exact[i]);
  }
  return {e / s, *std::max_element(u.begin(), u.end()), *std::min_element(u.begin(), u.end())};
}

void print(const char* name, const Result& r) {
  std::printf("[ measured ] %-58s L1 %.4f  max %.6f  min %.3g\n", name, r.l1, r.max, r.min);
}

template <class Transport>
Result run_filtered(Transport transport, const FctOptions& o) {
  auto u = square_wave(0);
  std::vector<double> next(u.size());
  FctWorkspace w;
  for (int n = 0; n < kSteps; ++n) {
    transport(u, next);
    fct_correct_periodic(u, next, {}, kCourant, o, w);  // post-step filter: V^n = u, V~ = next
    u.swap(next);
  }
  return measure(u);
}

void expect_no_overshoot(const Result& r) {
  EXPECT_LE(r.max, 1.0 + 1e-12);
  EXPECT_GE(r.min, -1e-12);
}

TEST(AdvectionCheck, LaxWendroffAloneOvershoots) {
  auto u = square_wave(0);
  std::vector<double> next(u.size());
  for (int n = 0; n < kSteps; ++n) {
    lax_wendroff(u, next);
    u.swap(next);
  }
  const Result r = measure(u);
  print("Lax-Wendroff alone", r);
  EXPECT_GT(r.max, 1.2) << "the no-overshoot check below must be able to fail";
  EXPECT_GT(r.l1, 0.5);
}

TEST(AdvectionCheck, PaperFormBorisBookLimiter) {
  FctOptions o;  // eta1 = eta2 = 1/8, phoenical (paper eqs. 6-10)
  o.limiter = FctLimiter::boris_book;
  const Result r = run_filtered(lax_wendroff, o);
  print("LW + paper FCT 1/8,1/8, eq. 9 limiter", r);
  EXPECT_LE(r.l1, 0.18);
  expect_no_overshoot(r);
}

TEST(AdvectionCheck, PaperFormWidenedLimiter) {
  // Issue 3's 0.18 bound is for "the paper's form" with eq. 9 (the independent 0.173); eq. 11
  // takes the min over a wider stencil, so it can only antidiffuse less: measured 0.187 here
  // (and by a second transcription of eq. 11). What must hold: no overshoot, and an L1 no
  // smaller than eq. 9's on the same transport (the widened limiter is the more restrictive).
  FctOptions o;
  o.limiter = FctLimiter::widened;
  const Result r = run_filtered(lax_wendroff, o);
  print("LW + paper FCT 1/8,1/8, eq. 11 (widened) limiter", r);
  FctOptions bb;
  bb.limiter = FctLimiter::boris_book;
  const Result b = run_filtered(lax_wendroff, bb);
  EXPECT_GE(r.l1, b.l1);
  EXPECT_LT(r.l1, 0.59);  // still far better than Lax-Wendroff alone (0.590)
  expect_no_overshoot(r);
}

TEST(AdvectionCheck, BorisBookCoefficientsPhoenical) {
  // Boris-Book's coefficients contain the eps^2/2 diffusion that stabilises forward-Euler
  // centred transport, so they belong with that transport (as in LCPFCT). On Lax-Wendroff,
  // which already has it, they double it (measured L1 0.45, printed below for the record).
  FctOptions o;
  o.limiter = FctLimiter::boris_book;
  o.coefficients = FctCoefficients::boris_book;
  const Result r = run_filtered(centred_euler, o);
  print("centred Euler + Boris-Book coefficients, eq. 9, S = sign F", r);
  EXPECT_LE(r.l1, 0.14);
  expect_no_overshoot(r);

  o.sign_from_diffused = true;
  const Result s = run_filtered(centred_euler, o);
  print("centred Euler + Boris-Book coefficients, eq. 9, S = sign Delta", s);
  EXPECT_LE(s.l1, 0.14);
  expect_no_overshoot(s);

  o.sign_from_diffused = false;
  const Result lw = run_filtered(lax_wendroff, o);
  print("LW + Boris-Book coefficients (diffusion counted twice)", lw);
  EXPECT_GT(lw.l1, 0.3);
  expect_no_overshoot(lw);
}

TEST(AdvectionCheck, LcpfctFullCoefficients) {
  // LCPFCT as a whole: its coefficients (with the s term), its transport, its limiter with
  // S = sign of the diffused difference.
  FctOptions o;
  o.limiter = FctLimiter::boris_book;
  o.coefficients = FctCoefficients::lcpfct;
  o.sign_from_diffused = true;
  const Result r = run_filtered(centred_euler, o);
  print("centred Euler + LCPFCT coefficients, eq. 9, S = sign Delta", r);
  EXPECT_LE(r.l1, 0.12);
  expect_no_overshoot(r);

  o.sign_from_diffused = false;  // the paper's S = sign F: for the record
  const Result p = run_filtered(centred_euler, o);
  print("centred Euler + LCPFCT coefficients, eq. 9, S = sign F", p);
  expect_no_overshoot(p);
}

TEST(AdvectionCheck, ZalesakDonorCellAndLaxWendroffOnPairGraph) {
  // Low order: donor cell; high order: Lax-Wendroff; antidiffusive flux of interface k+1/2
  // A = c (1 - c)/2 (u_{k+1} - u_k), carried by pair (k+1, k): +A into k+1, -A out of k.
  const double c = kCourant;
  auto u = square_wave(0);
  std::vector<double> low(u.size()), flux(u.size());
  std::vector<Pair> pairs(u.size());
  for (int k = 0; k < kCells; ++k)
    pairs[wrap(k)] = Pair{static_cast<std::uint32_t>(wrap(k + 1)), static_cast<std::uint32_t>(k)};
  ZalesakWorkspace w;
  for (int n = 0; n < kSteps; ++n) {
    for (int i = 0; i < kCells; ++i) low[wrap(i)] = u[wrap(i)] - c * (u[wrap(i)] - u[wrap(i - 1)]);
    for (int k = 0; k < kCells; ++k)
      flux[wrap(k)] = 0.5 * c * (1.0 - c) * (u[wrap(k + 1)] - u[wrap(k)]);
    zalesak_limit(pairs, low, u, {}, flux, w);  // bounds of u_low and u^n (Zalesak 1979)
    apply_pair_fluxes(pairs, flux, {}, low);
    u.swap(low);
  }
  const Result r = measure(u);
  print("Zalesak: donor cell + Lax-Wendroff fluxes on the pair graph", r);
  EXPECT_LE(r.l1, 0.28);
  expect_no_overshoot(r);
}

}  // namespace
