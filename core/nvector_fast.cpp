// Serial N_Vector operations for the SUNDIALS adapters (core/nvector_span.hpp): compiled
// replacements of SUNDIALS' packaged ones, with four partial sums for the explicit adapter
// (use_fast_serial_ops) or SUNDIALS' own sequential sums for the others (use_exact_serial_ops,
// bitwise the packaged results), and serial vectors whose copies are deferred
// (new_deferred_vector).
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/nvector_span.hpp"
#include "core/simd.hpp"

namespace fctlab::sundials {
namespace {

using idx = sunindextype;

// ---- deferred copies ------------------------------------------------------------------------
//
// A deferred vector is a serial N_Vector (same ID, same content prefix, so NV_DATA_S and
// SUNDIALS' serial functions see an ordinary serial vector) with a little bookkeeping after
// the serial content. A copy z <- x (N_VScale(1, x, z)) between two of them records z as a
// *dependent* of x (z.source = x) instead of moving data: z's values are x's current values,
// z's own buffer is stale. Every operation then keeps that meaning:
//   - reading z reads x's buffer (rd);
//   - before anything writes x, its dependents receive the copy after all (wr: release);
//   - before anything writes z, z leaves x (and first takes the copy if the write also reads
//     z's old values, as an in-place update does);
//   - a copy z <- x with z already holding x's values (x a dependent of z, or both
//     dependents of the same vector) moves nothing;
//   - raw pointers: N_VGetArrayPointer (and view) prepares a write; read_pointer (and
//     const_view) materialises a pending copy, so that a pointer kept by the caller stays
//     valid whatever copies follow; overwrite_view (a caller that replaces every value) hands
//     the buffer to a dependent instead of copying, so the vector's data pointer changes: it
//     is used only for the right-hand side's output (ARKODE's stage vectors, whose pointers
//     nobody keeps).
// Sources are never dependents themselves (a copy of a dependent depends on its source), so
// one step of indirection resolves every read.
//
// Why: ERKStep in SUNDIALS 6.4.1 (the version Debian 12 packages) copies the whole state
// four times per step whatever the options: the new solution into the interpolation history
// (arkInterpUpdate), f(y_{n+1}) into ark_mem->fn (erkStep_FullRHS), ycur into yn
// (arkCompleteStep), and yn back into yout in ONE_STEP mode, although yout is ycur. Fixed
// steps read neither the history nor fn, and the last copy moves values onto themselves.
// Deferred, none happens: the history and yn are overwritten by the next step's copies before
// their source changes; yn -> yout is the no-op case; and fn's source, F[0], is next
// overwritten by a right-hand side, which writes every entry (Discretisation::rhs) through
// overwrite_view: fn takes F[0]'s buffer, F[0] fn's stale one. Measured in studies/bench
// (BM_StepSundialsSsprk3 against BM_StepBuiltinSsprk3). The copies are exact, so results are
// bitwise those of eager copies (tests/test_nvector.cpp compares random operation sequences
// and whole ERK runs with deferral on and off).
constexpr int kMaxDependents = 6;  // more dependents of one vector: the copy is made at once

void destroy_deferred(N_Vector v);  // its address identifies deferred vectors

struct Deferred {
  _N_VectorContent_Serial serial;  // first: SUNDIALS reads the content as its own
  N_Vector source = nullptr;       // non-null: this vector's values are source's
  bool constant = false;           // every entry is `value` (set by N_VConst, until a write)
  double value = 0.0;
  int n_dependents = 0;
  std::array<N_Vector, kMaxDependents> dependents{};
};

thread_local DeferredCopyCounts g_counts;

Deferred* deferred(N_Vector v) {
  return v->ops->nvdestroy == destroy_deferred ? static_cast<Deferred*>(v->content) : nullptr;
}

inline idx len(N_Vector v) { return NV_LENGTH_S(v); }

void unlink(N_Vector z, Deferred& dz) {
  Deferred& ds = *deferred(dz.source);
  auto* end = ds.dependents.begin() + ds.n_dependents;
  auto* it = std::find(ds.dependents.begin(), end, z);
  *it = *(end - 1);
  --ds.n_dependents;
  dz.source = nullptr;
}

/// z takes the copy of its source's values now.
void materialise(N_Vector z, Deferred& dz) {
  const double* s = NV_DATA_S(dz.source);
  std::copy(s, s + len(z), NV_DATA_S(z));
  ++g_counts.made;
  unlink(z, dz);
}

/// The dependents of x take the copies of x's values now (x is about to change).
void release(N_Vector x, Deferred& dx) {
  const double* s = NV_DATA_S(x);
  for (int k = 0; k < dx.n_dependents; ++k) {
    N_Vector z = dx.dependents[k];
    std::copy(s, s + len(x), NV_DATA_S(z));
    deferred(z)->source = nullptr;
    ++g_counts.made;
  }
  dx.n_dependents = 0;
}

/// The data an operation reads for x.
inline const double* rd(N_Vector x) {
  const Deferred* d = deferred(x);
  return d && d->source ? NV_DATA_S(d->source) : NV_DATA_S(x);
}

/// The data an operation writes for z, after z's dependents have their copies and z has left
/// its source (taking the copy first if the operation also reads z: reads_z). Call before
/// rd() of the inputs (an input may be a dependent of z).
inline double* wr(N_Vector z, bool reads_z) {
  if (Deferred* d = deferred(z)) {
    d->constant = false;
    if (d->n_dependents > 0) release(z, *d);
    if (d->source) {
      if (reads_z) {
        materialise(z, *d);
      } else {
        unlink(z, *d);
      }
    }
  }
  return NV_DATA_S(z);
}

/// z <- x.
void copy(N_Vector x, N_Vector z) {
  if (x == z) return;
  Deferred* dz = deferred(z);
  Deferred* dx = deferred(x);
  if (dz && dx) {
    const N_Vector root = dx->source ? dx->source : x;
    if (root == z || dz->source == root) {  // z holds x's values already
      ++g_counts.skipped;
      return;
    }
    wr(z, false);
    Deferred& dr = *deferred(root);
    if (dr.n_dependents < kMaxDependents) {
      dz->source = root;
      dr.dependents[dr.n_dependents++] = z;
      ++g_counts.deferred;
      return;
    }
  }
  double* zd = wr(z, false);
  const double* xd = rd(x);
  std::copy(xd, xd + len(z), zd);
  if (dz) ++g_counts.made;
}

// ---- the operations ---------------------------------------------------------------------------
// Element-wise operations reproduce SUNDIALS' arithmetic exactly: its cases in its order, each
// with its formula, so that signed zeros and infinities come out as the packaged ones do
// (tests/test_nvector.cpp, ExactOps; a NaN stays a NaN, its sign may differ).

/// N_VLinearSum_Serial's cases in its order, each with its formula and operand order (which
/// decide the sign of a zero result and which NaN propagates): the in-place axpy forms, x + y,
/// the differences, c v1 +- v2 with the unit term unscaled, a (x + y), a (x - y), a x + b y.
void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const idx n = len(z);
  double* zd = wr(z, z == x || z == y);
  const double* xd = rd(x);
  const double* yd = rd(y);
  simd::dispatch([&]() FCTLAB_SIMD_INLINE {  // the widest vectors (core/simd.hpp)
    // y <- a x + y, x <- b y + x (Vaxpy_Serial: its unit factors unscaled): z = w + c v, z is w.
    const auto axpy = [&](double c, const double* v, const double* w) FCTLAB_SIMD_INLINE {
      if (c == 1.0) {
        for (idx i = 0; i < n; ++i) zd[i] = w[i] + v[i];
      } else if (c == -1.0) {
        for (idx i = 0; i < n; ++i) zd[i] = w[i] - v[i];
      } else {
        for (idx i = 0; i < n; ++i) zd[i] = w[i] + c * v[i];
      }
    };
    if (b == 1.0 && z == y) return axpy(a, xd, yd);
    if (a == 1.0 && z == x) return axpy(b, yd, xd);
    if (a == 1.0 && b == 1.0) {
      for (idx i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    } else if (a == 1.0 && b == -1.0) {
      for (idx i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
    } else if (a == -1.0 && b == 1.0) {
      for (idx i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
    } else if (a == 1.0) {
      for (idx i = 0; i < n; ++i) zd[i] = b * yd[i] + xd[i];
    } else if (b == 1.0) {
      for (idx i = 0; i < n; ++i) zd[i] = a * xd[i] + yd[i];
    } else if (a == -1.0) {
      for (idx i = 0; i < n; ++i) zd[i] = b * yd[i] - xd[i];
    } else if (b == -1.0) {
      for (idx i = 0; i < n; ++i) zd[i] = a * xd[i] - yd[i];
    } else if (a == b) {
      for (idx i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    } else if (a == -b) {
      for (idx i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    } else {
      for (idx i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
    }
  });
}

void constant(double c, N_Vector z) {
  double* zd = wr(z, false);
  for (idx i = 0, n = len(z); i < n; ++i) zd[i] = c;
  if (Deferred* d = deferred(z)) {
    d->constant = true;
    d->value = c;
  }
}

/// The entry value of w when w (or the vector whose values it holds) is known to be constant.
const double* constant_of(N_Vector w) {
  const Deferred* d = deferred(w);
  if (d && d->source) d = deferred(d->source);
  return d && d->constant ? &d->value : nullptr;
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  double* zd = wr(z, z == x || z == y);
  const double* xd = rd(x);
  const double* yd = rd(y);
  for (idx i = 0, n = len(z); i < n; ++i) zd[i] = xd[i] * yd[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  double* zd = wr(z, z == x || z == y);
  const double* xd = rd(x);
  const double* yd = rd(y);
  for (idx i = 0, n = len(z); i < n; ++i) zd[i] = xd[i] / yd[i];
}

/// N_VScale_Serial's cases: in place x <- x c, a copy for c = 1, a negation for c = -1 (which
/// flips the sign of a NaN, as c x would not), c x otherwise.
void scale(double c, N_Vector x, N_Vector z) {
  if (c == 1.0) {  // a copy (N_VScale(ONE, x, z)): the most frequent call of all
    if (z != x) copy(x, z);
    return;
  }
  double* zd = wr(z, z == x);
  const double* xd = rd(x);
  const idx n = len(z);
  if (z == x) {
    for (idx i = 0; i < n; ++i) zd[i] = xd[i] * c;
  } else if (c == -1.0) {
    for (idx i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (idx i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

void abs_(N_Vector x, N_Vector z) {
  double* zd = wr(z, z == x);
  const double* xd = rd(x);
  for (idx i = 0, n = len(z); i < n; ++i) zd[i] = std::abs(xd[i]);
}

void inv(N_Vector x, N_Vector z) {
  double* zd = wr(z, z == x);
  const double* xd = rd(x);
  for (idx i = 0, n = len(z); i < n; ++i) zd[i] = 1.0 / xd[i];
}

void add_const(N_Vector x, double b, N_Vector z) {
  double* zd = wr(z, z == x);
  const double* xd = rd(x);
  for (idx i = 0, n = len(z); i < n; ++i) zd[i] = xd[i] + b;
}

/// How the reductions sum: four partial sums (independent dependency chains; the explicit
/// adapter), or one sequential sum from i = 0, SUNDIALS' own order, so that the results are
/// bitwise those of the packaged operations (use_exact_serial_ops; the implicit adapters).
enum class Sums { four_partial, sequential };

/// sum_i f(i) in the order kSums says.
template <Sums kSums, class F>
double sum_of(idx n, F f) {
  if constexpr (kSums == Sums::sequential) {
    double s = 0;
    for (idx i = 0; i < n; ++i) s += f(i);
    return s;
  } else {
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    idx i = 0;
    for (; i + 4 <= n; i += 4) {
      s0 += f(i);
      s1 += f(i + 1);
      s2 += f(i + 2);
      s3 += f(i + 3);
    }
    for (; i < n; ++i) s0 += f(i);
    return (s0 + s1) + (s2 + s3);
  }
}

template <Sums kSums>
double dot(N_Vector x, N_Vector y) {
  const double* xd = rd(x);
  const double* yd = rd(y);
  return sum_of<kSums>(len(x), [&](idx i) { return xd[i] * yd[i]; });
}

double max_norm(N_Vector x) {
  const double* xd = rd(x);
  double m = 0;
  for (idx i = 0, n = len(x); i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}

template <Sums kSums>
double wsqrsum(N_Vector x, N_Vector w) {
  const double* xd = rd(x);
  if (const double* c = constant_of(w)) {
    // The same operations with every w_i read as the constant it is (bitwise the same sum,
    // NaN and infinite x_i included), one stream instead of two: the fixed-step ERK adapter's
    // weights are constant (ErkIntegrator::fixed_step_weights), and ERKStep takes this norm
    // of yn every step.
    const double cw = *c;
    // Zero weights (the fixed-step adapter's): every (x_i 0)^2 is +0 for a finite x_i, so
    // the sum is +0, in any order, unless some x_i is infinite or NaN; that check is an OR
    // of independent lanes, which vectorises, where the sum's dependency chain bound the
    // norm (perf, BM_StepSundialsSsprk3 at N = 1e5 on the Zen 5: 6.9 % of the step in
    // this loop). A non-finite x_i takes the sum below: the same bits (NaN included).
    if (cw == 0.0 && simd::all_finite({xd, static_cast<std::size_t>(len(x))})) return 0.0;
    return sum_of<kSums>(len(x), [&](idx i) {
      const double p = xd[i] * cw;
      return p * p;
    });
  }
  const double* wd = rd(w);
  return sum_of<kSums>(len(x), [&](idx i) {
    const double p = xd[i] * wd[i];
    return p * p;
  });
}

/// SUNDIALS adds only the entries with id_i > 0; adding 0.0 for the others gives the same
/// bits (the sum of squares starts at +0 and never becomes -0).
template <Sums kSums>
double wsqrsum_mask(N_Vector x, N_Vector w, N_Vector id) {
  const double* xd = rd(x);
  const double* wd = rd(w);
  const double* md = rd(id);
  return sum_of<kSums>(len(x), [&](idx i) {
    const double p = xd[i] * wd[i];
    return md[i] > 0.0 ? p * p : 0.0;
  });
}

template <Sums kSums>
double wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(wsqrsum<kSums>(x, w) / static_cast<double>(len(x)));
}

template <Sums kSums>
double wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(wsqrsum_mask<kSums>(x, w, id) / static_cast<double>(len(x)));
}

template <Sums kSums>
double wl2_norm(N_Vector x, N_Vector w) {
  return std::sqrt(wsqrsum<kSums>(x, w));
}

template <Sums kSums>
double l1_norm(N_Vector x) {
  const double* xd = rd(x);
  return sum_of<kSums>(len(x), [&](idx i) { return std::abs(xd[i]); });
}

double min_(N_Vector x) {
  const double* xd = rd(x);
  const idx n = len(x);
  double m = n > 0 ? xd[0] : 0.0;
  for (idx i = 1; i < n; ++i) m = xd[i] < m ? xd[i] : m;
  return m;
}

void compare(double c, N_Vector x, N_Vector z) {
  double* zd = wr(z, z == x);
  const double* xd = rd(x);
  for (idx i = 0, n = len(z); i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0;
}

/// N_VLinearCombination_Serial's arithmetic, element by element in one pass:
/// z = c0 x0 + c1 x1 + ... (left to right), with its special cases for z == x0.
int linear_combination(int nvec, double* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    linear_sum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const idx n = len(z);
  bool aliased = false;
  for (int i = 0; i < nvec; ++i) aliased = aliased || X[i] == z;
  double* zd = wr(z, aliased);
  if (nvec > 8) {  // not in this project's tables (at most 13 stages): SUNDIALS' loop order
    if (X[0] == z) {
      if (c[0] != 1.0)
        for (idx j = 0; j < n; ++j) zd[j] *= c[0];
    } else {
      const double* x0 = rd(X[0]);
      for (idx j = 0; j < n; ++j) zd[j] = c[0] * x0[j];
    }
    for (int i = 1; i < nvec; ++i) {
      const double* xi = rd(X[i]);
      for (idx j = 0; j < n; ++j) zd[j] += c[i] * xi[j];
    }
    return 0;
  }
  const double* x[8];
  for (int i = 0; i < nvec; ++i) x[i] = rd(X[i]);
  const bool in_place = X[0] == z;
  const bool unit = in_place && c[0] == 1.0;
  // The usual case (no aliasing, up to five terms, as in every explicit stage and solution
  // update of the tables up to five stages): one pass, the same left-to-right sum.
  if (!aliased && nvec <= 5) {
    const double c0 = c[0], c1 = c[1], c2 = c[2];
    const double* x0 = x[0];
    const double* x1 = x[1];
    const double* x2 = x[2];
    simd::dispatch([&]() FCTLAB_SIMD_INLINE {  // the widest vectors (core/simd.hpp)
      if (nvec == 3) {
        for (idx j = 0; j < n; ++j) zd[j] = c0 * x0[j] + c1 * x1[j] + c2 * x2[j];
      } else if (nvec == 4) {
        const double c3 = c[3];
        const double* x3 = x[3];
        for (idx j = 0; j < n; ++j) zd[j] = c0 * x0[j] + c1 * x1[j] + c2 * x2[j] + c3 * x3[j];
      } else {
        const double c3 = c[3], c4 = c[4];
        const double* x3 = x[3];
        const double* x4 = x[4];
        for (idx j = 0; j < n; ++j)
          zd[j] = c0 * x0[j] + c1 * x1[j] + c2 * x2[j] + c3 * x3[j] + c4 * x4[j];
      }
    });
    return 0;
  }
  constexpr idx kBlock = 256;  // keeps the partial sums of a block in L1
  for (idx j0 = 0; j0 < n; j0 += kBlock) {
    const idx j1 = std::min(n, j0 + kBlock);
    if (unit) {
      // z += sum_{i >= 1} c_i x_i: z itself is the first term
    } else if (in_place) {
      for (idx j = j0; j < j1; ++j) zd[j] *= c[0];
    } else {
      for (idx j = j0; j < j1; ++j) zd[j] = c[0] * x[0][j];
    }
    for (int i = 1; i < nvec; ++i) {
      const double ci = c[i];
      const double* xi = x[i];
      for (idx j = j0; j < j1; ++j) zd[j] += ci * xi[j];
    }
  }
  return 0;
}

int scale_add_multi(int nvec, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    linear_sum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  const idx n = len(x);
  // N_VScaleAddMulti_Serial: with the same array for Y and Z, Z_i += a_i x (operand order
  // z + a x); otherwise Z_i = a_i x + Y_i.
  const bool in_place = Y == Z;
  for (int i = 0; i < nvec; ++i) {
    double* zd = wr(Z[i], Z[i] == x || Z[i] == Y[i]);
    const double* xd = rd(x);
    const double* yd = rd(Y[i]);
    const double ai = a[i];
    if (in_place) {
      for (idx j = 0; j < n; ++j) zd[j] = yd[j] + ai * xd[j];
    } else {
      for (idx j = 0; j < n; ++j) zd[j] = ai * xd[j] + yd[j];
    }
  }
  return 0;
}

template <Sums kSums>
int dot_multi(int nvec, N_Vector x, N_Vector* Y, double* d) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) d[i] = dot<kSums>(x, Y[i]);
  return 0;
}

// ---- the rest of a deferred vector's operations ---------------------------------------------

/// Before SUNDIALS' own serial function runs on deferred vectors: the inputs hold their own
/// values (materialised), the outputs are ready to be written.
void own_values(N_Vector x) {
  if (Deferred* d = deferred(x); d && d->source) materialise(x, *d);
}
void own_values(int n, N_Vector* X) {
  for (int i = 0; i < n; ++i) own_values(X[i]);
}
void for_write(int n, N_Vector* Z) {
  for (int i = 0; i < n; ++i) wr(Z[i], true);
}

N_Vector new_with_data(SUNContext ctx, idx n, N_Vector ops_from);

N_Vector clone_deferred(N_Vector w) { return new_with_data(w->sunctx, len(w), w); }

/// A vector without content, with w's operations.
N_Vector empty_like(N_Vector w) {
  N_Vector v = N_VNewEmpty(w->sunctx);
  if (v && N_VCopyOps(w, v) != 0) {
    N_VFreeEmpty(v);
    return nullptr;
  }
  return v;
}

N_Vector clone_empty_deferred(N_Vector w) {
  N_Vector v = empty_like(w);
  if (!v) return nullptr;
  auto* d = new Deferred{};
  d->serial.length = len(w);
  d->serial.own_data = SUNFALSE;
  d->serial.data = nullptr;
  v->content = d;
  return v;
}

void destroy_deferred(N_Vector v) {
  if (!v) return;
  if (auto* d = static_cast<Deferred*>(v->content)) {
    if (d->n_dependents > 0) release(v, *d);
    if (d->source) unlink(v, *d);
    if (d->serial.own_data) delete[] d->serial.data;
    delete d;
    v->content = nullptr;
  }
  N_VFreeEmpty(v);
}

double* array_pointer(N_Vector v) { return wr(v, true); }

void set_array_pointer(double* p, N_Vector v) {
  wr(v, false);
  auto& s = static_cast<Deferred*>(v->content)->serial;
  if (s.own_data) delete[] s.data;
  s.data = p;
  s.own_data = SUNFALSE;
}

booleantype inv_test(N_Vector x, N_Vector z) {
  wr(z, z == x);
  own_values(x);
  return N_VInvTest_Serial(x, z);
}
booleantype constr_mask(N_Vector c, N_Vector x, N_Vector m) {
  wr(m, m == c || m == x);
  own_values(c);
  own_values(x);
  return N_VConstrMask_Serial(c, x, m);
}
double min_quotient(N_Vector num, N_Vector denom) {
  own_values(num);
  own_values(denom);
  return N_VMinQuotient_Serial(num, denom);
}
// The vector-array operations, as SUNDIALS' serial ones (every vector involved owns its
// values first; writes may alias inputs, so outputs take their copies too).
int linear_sum_array(int n, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
  for_write(n, Z);
  own_values(n, X);
  own_values(n, Y);
  return N_VLinearSumVectorArray_Serial(n, a, X, b, Y, Z);
}
int scale_array(int n, double* c, N_Vector* X, N_Vector* Z) {
  for_write(n, Z);
  own_values(n, X);
  return N_VScaleVectorArray_Serial(n, c, X, Z);
}
int const_array(int n, double c, N_Vector* Z) {
  for (int i = 0; i < n; ++i) wr(Z[i], false);
  return N_VConstVectorArray_Serial(n, c, Z);
}
int wrms_norm_array(int n, N_Vector* X, N_Vector* W, double* nrm) {
  own_values(n, X);
  own_values(n, W);
  return N_VWrmsNormVectorArray_Serial(n, X, W, nrm);
}
int wrms_norm_mask_array(int n, N_Vector* X, N_Vector* W, N_Vector id, double* nrm) {
  own_values(n, X);
  own_values(n, W);
  own_values(id);
  return N_VWrmsNormMaskVectorArray_Serial(n, X, W, id, nrm);
}
int scale_add_multi_array(int nvec, int nsum, double* a, N_Vector* X, N_Vector** Y,
                          N_Vector** Z) {
  for (int j = 0; j < nsum; ++j) for_write(nvec, Z[j]);
  own_values(nvec, X);
  for (int j = 0; j < nsum; ++j) own_values(nvec, Y[j]);
  return N_VScaleAddMultiVectorArray_Serial(nvec, nsum, a, X, Y, Z);
}
int linear_combination_array(int nvec, int nsum, double* c, N_Vector** X, N_Vector* Z) {
  for_write(nvec, Z);
  for (int j = 0; j < nsum; ++j) own_values(nvec, X[j]);
  return N_VLinearCombinationVectorArray_Serial(nvec, nsum, c, X, Z);
}
void print(N_Vector v) {
  own_values(v);
  N_VPrint_Serial(v);
}
void print_file(N_Vector v, FILE* f) {
  own_values(v);
  N_VPrintFile_Serial(v, f);
}

template <Sums kSums>
void set_fast_ops(N_Vector_Ops o) {
  o->nvlinearsum = linear_sum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = abs_;
  o->nvinv = inv;
  o->nvaddconst = add_const;
  o->nvdotprod = dot<kSums>;
  o->nvmaxnorm = max_norm;
  o->nvwrmsnorm = wrms_norm<kSums>;
  o->nvwrmsnormmask = wrms_norm_mask<kSums>;
  o->nvmin = min_;
  o->nvwl2norm = wl2_norm<kSums>;
  o->nvl1norm = l1_norm<kSums>;
  o->nvcompare = compare;
  o->nvlinearcombination = linear_combination;
  o->nvscaleaddmulti = scale_add_multi;
  o->nvdotprodmulti = dot_multi<kSums>;
  o->nvdotprodlocal = dot<kSums>;
  o->nvmaxnormlocal = max_norm;
  o->nvminlocal = min_;
  o->nvl1normlocal = l1_norm<kSums>;
  o->nvwsqrsumlocal = wsqrsum<kSums>;
  o->nvwsqrsummasklocal = wsqrsum_mask<kSums>;
}

/// A deferred vector of n entries (own, uninitialised data) with the operations of ops_from
/// (nullptr: build them).
N_Vector new_with_data(SUNContext ctx, idx n, N_Vector ops_from) {
  N_Vector v = nullptr;
  if (ops_from) {
    v = empty_like(ops_from);  // (in ops_from's context, which is ctx)
    if (!v) return nullptr;
  } else {
    // The serial vector's operations, then every one that touches data replaced.
    v = N_VNewEmpty_Serial(n, ctx);
    if (!v) return nullptr;
    std::free(v->content);  // N_VNewEmpty_Serial's content (malloc'd): replaced below
    v->content = nullptr;
    N_Vector_Ops o = v->ops;
    set_fast_ops<Sums::four_partial>(o);
    o->nvclone = clone_deferred;
    o->nvcloneempty = clone_empty_deferred;
    o->nvdestroy = destroy_deferred;
    o->nvgetarraypointer = array_pointer;
    o->nvsetarraypointer = set_array_pointer;
    o->nvinvtest = inv_test;
    o->nvinvtestlocal = inv_test;
    o->nvconstrmask = constr_mask;
    o->nvconstrmasklocal = constr_mask;
    o->nvminquotient = min_quotient;
    o->nvminquotientlocal = min_quotient;
    o->nvlinearsumvectorarray = linear_sum_array;
    o->nvscalevectorarray = scale_array;
    o->nvconstvectorarray = const_array;
    o->nvwrmsnormvectorarray = wrms_norm_array;
    o->nvwrmsnormmaskvectorarray = wrms_norm_mask_array;
    o->nvscaleaddmultivectorarray = scale_add_multi_array;
    o->nvlinearcombinationvectorarray = linear_combination_array;
    o->nvdotprodmultilocal = dot_multi<Sums::four_partial>;
    o->nvdotprodmultiallreduce = nullptr;  // serial: no communication
    o->nvbufsize = nullptr;                // (packing for MPI transfers: not for these)
    o->nvbufpack = nullptr;
    o->nvbufunpack = nullptr;
    o->nvprint = print;
    o->nvprintfile = print_file;
  }
  auto* d = new Deferred{};
  d->serial.length = n;
  d->serial.own_data = SUNTRUE;
  d->serial.data = new double[static_cast<std::size_t>(n)];
  v->content = d;
  return v;
}

}  // namespace

namespace {
template <Sums kSums>
void install_on_plain(N_Vector v, const char* who) {
  if (N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL || deferred(v))
    throw std::logic_error(std::string(who) + ": not a plain serial N_Vector");
  set_fast_ops<kSums>(v->ops);
}
}  // namespace

void use_fast_serial_ops(N_Vector v) {
  install_on_plain<Sums::four_partial>(v, "use_fast_serial_ops");
}

void use_exact_serial_ops(N_Vector v) {
  install_on_plain<Sums::sequential>(v, "use_exact_serial_ops");
}

namespace {
std::atomic<bool> g_compiled_exact_ops{true};
}
void set_compiled_exact_ops(bool on) { g_compiled_exact_ops = on; }
bool compiled_exact_ops() { return g_compiled_exact_ops; }

N_Vector new_deferred_vector(sunindextype n, SUNContext ctx) {
  if (n < 0) throw std::invalid_argument("new_deferred_vector: negative length");
  return new_with_data(ctx, n, nullptr);
}

bool is_deferred(N_Vector v) { return deferred(v) != nullptr; }

namespace {
std::atomic<bool> g_deferred_copies{true};
}
void set_deferred_copies(bool on) { g_deferred_copies = on; }
bool deferred_copies() { return g_deferred_copies; }

std::span<double> overwrite_view(N_Vector v) {
  Deferred* d = deferred(v);
  if (!d || !d->serial.own_data) return view(v);
  d->constant = false;
  if (d->source) unlink(v, *d);  // its values are about to be replaced: no copy
  if (d->n_dependents > 0) {
    // The first dependent takes v's buffer, which holds the values it depends on, in exchange
    // for its own (stale, and about to be overwritten); the others now depend on it.
    N_Vector first = d->dependents[0];
    Deferred& df = *deferred(first);
    if (df.serial.own_data) {
      std::swap(df.serial.data, d->serial.data);
      df.source = nullptr;
      for (int k = 1; k < d->n_dependents; ++k) {
        N_Vector z = d->dependents[k];
        deferred(z)->source = first;
        df.dependents[df.n_dependents++] = z;
      }
      d->n_dependents = 0;
      ++g_counts.swapped;
    } else {
      release(v, *d);
    }
  }
  return {NV_DATA_S(v), static_cast<std::size_t>(len(v))};
}

const double* read_pointer(N_Vector v) {
  if (!deferred(v)) return N_VGetArrayPointer(v);  // (NULL for a non-serial vector)
  own_values(v);
  return NV_DATA_S(v);
}

DeferredCopyCounts deferred_copy_counts() { return g_counts; }

}  // namespace fctlab::sundials
