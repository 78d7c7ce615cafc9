// fct_correct_tied: FCT on a chain with tied neighbours (limiters/fct.hpp). Two forms with the
// same bits: the gathered chain (the definition) and the windowed one (the cost of a few dozen
// entries per tie instead of copying the chain).
#include <algorithm>
#include <stdexcept>

#include "limiters/fct.hpp"

namespace fctlab::limiters {

namespace {

/// Window half-width W (entries on each side of a tie, the tied pair counted once) and the
/// part K of it whose results are kept. An entry's FCT result depends on the input within 4
/// entries of it (eq. 11: F^c_k reads Delta_{k-2} .. Delta_{k+2} of V-bar, each V-bar_i reads
/// V^n_{i-1} .. V^n_{i+1}, and entry i takes F^c_{i-1} and F^c_i; Zalesak's R+/- read the
/// neighbours' V-bar, C_k the R of both entries: 3). So a kept entry (within K - 1 of the tie)
/// lies W - K = 8 from the window's cut ends, and an entry the pieces' pass keeps (K or more
/// from the tie) lies K = 8 from the pieces' ends at the tie: both beyond that reach, twice.
constexpr std::size_t kW = 16;
constexpr std::size_t kK = 8;

double mass_at(std::span<const double> mass, std::size_t i) { return mass.empty() ? 1.0 : mass[i]; }

/// The chain with every tied pair as one entry: its mass the sum, its values the mass-weighted
/// means (the pair's momentum), into o, t, m. Entries [i0, i1) of the chain; ties inside.
std::size_t gather(std::span<const double> v_old, std::span<const double> v,
                   std::span<const double> mass, std::span<const std::size_t> ties,
                   std::size_t i0, std::size_t i1, double* o, double* t, double* m) {
  std::size_t n = 0, next = 0;
  while (next < ties.size() && ties[next] < i0) ++next;
  for (std::size_t i = i0; i < i1; ++i, ++n) {
    if (next < ties.size() && ties[next] == i && i + 1 < i1) {
      const double ml = mass_at(mass, i), mr = mass_at(mass, i + 1), msum = ml + mr;
      o[n] = (ml * v_old[i] + mr * v_old[i + 1]) / msum;
      t[n] = (ml * v[i] + mr * v[i + 1]) / msum;
      m[n] = msum;
      ++i;
      ++next;
    } else {
      o[n] = v_old[i];
      t[n] = v[i];
      m[n] = mass_at(mass, i);
    }
  }
  return n;
}

}  // namespace

void FctTiedWorkspace::reserve(std::size_t n, std::size_t ties) {
  const std::size_t size = std::max(n, ties * (2 * kW));
  for (auto* a : {&old_values, &new_values, &masses}) {
    if (a->size() < size) a->resize(size);
  }
}

void fct_correct_tied(std::span<const double> v_old, std::span<double> v,
                      std::span<const double> mass, std::span<const std::size_t> ties,
                      double courant, const FctOptions& options, FctWorkspace& work,
                      FctTiedWorkspace& tied, bool windowed) {
  const std::size_t n = v.size();
  if (v_old.size() != n || (!mass.empty() && mass.size() != n)) {
    throw std::invalid_argument("fct_correct_tied: v_old, v and mass differ in size");
  }
  for (std::size_t t = 0; t < ties.size(); ++t) {
    if (ties[t] + 1 >= n || (t > 0 && ties[t] <= ties[t - 1] + 1)) {
      throw std::invalid_argument(
          "fct_correct_tied: ties must be increasing, apart and inside the chain");
    }
  }
  if (ties.empty()) {
    fct_correct(v_old, v, mass, courant, options, work);
    return;
  }
  tied.reserve(n, ties.size());
  double* o = tied.old_values.data();
  double* t = tied.new_values.data();
  double* m = tied.masses.data();
  // The pieces between ties: piece p is [first(p), last(p)], tie p joins last(p), first(p+1).
  // The windowed form needs every inner piece long enough for its two windows to keep apart.
  for (std::size_t p = 1; windowed && p < ties.size(); ++p) {
    if (ties[p] - ties[p - 1] < 2 * kW) windowed = false;  // the piece's length
  }
  if (!windowed) {
    const std::size_t nm = gather(v_old, v, mass, ties, 0, n, o, t, m);
    fct_correct({o, nm}, {t, nm}, {m, nm}, courant, options, work);
    std::size_t j = 0, next = 0;
    for (std::size_t i = 0; i < n; ++i, ++j) {
      v[i] = t[j];
      if (next < ties.size() && ties[next] == i) {
        v[++i] = t[j];  // the tied pair keeps one value
        ++next;
      }
    }
    return;
  }
  // 1. Each tie's window from the input, before the pieces' pass changes v: entries
  //    [k - W + 1, k + W] (the pair k, k + 1 one entry), cut at the chain's ends.
  const auto window = [&](std::size_t k) {
    return std::pair<std::size_t, std::size_t>{k >= kW - 1 ? k - (kW - 1) : 0,
                                               std::min(n, k + 1 + kW)};
  };
  std::size_t at = 0;
  for (std::size_t k : ties) {
    const auto [w0, w1] = window(k);
    const std::span<const std::size_t> one(&k, 1);
    at += gather(v_old, v, mass, one, w0, w1, o + at, t + at, m + at);
  }
  // 2. Every piece on its own, in place.
  std::size_t first = 0;
  for (std::size_t p = 0; p <= ties.size(); ++p) {
    const std::size_t end = p < ties.size() ? ties[p] + 1 : n;
    const std::size_t len = end - first;
    fct_correct(v_old.subspan(first, len), v.subspan(first, len),
                mass.empty() ? mass : mass.subspan(first, len), courant, options, work);
    first = end;
  }
  // 3. Each window filtered as one chain; its entries within K - 1 of the tie replace the
  //    pieces' values there (the tied pair gets the one value).
  at = 0;
  for (std::size_t k : ties) {
    const auto [w0, w1] = window(k);
    const std::size_t len = w1 - w0 - 1;  // the pair is one entry
    fct_correct({o + at, len}, {t + at, len}, {m + at, len}, courant, options, work);
    const std::size_t tie = k - w0;  // the pair's index in the window
    const std::size_t lo = k >= kK - 1 ? std::max(w0, k - (kK - 1)) : w0;
    const std::size_t hi = std::min(w1, k + 1 + kK);  // one past the last kept entry
    for (std::size_t i = lo; i <= k; ++i) v[i] = t[at + (i - w0)];
    for (std::size_t i = k + 1; i < hi; ++i) v[i] = t[at + tie + (i - k - 1)];
    at += len;
  }
}

}  // namespace fctlab::limiters
