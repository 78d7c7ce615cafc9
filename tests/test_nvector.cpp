// The serial N_Vector layer of the SUNDIALS adapters (core/nvector_span.hpp,
// core/nvector_fast.cpp): deferred copies must behave exactly as eager ones, and ERKStep must
// give the same bits with them as without, while moving fewer vectors; the compiled operations
// of the implicit adapters must give the packaged operations' bits, op by op and over whole
// implicit, IMEX, multirate and CVODE runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/discretisation.hpp"
#include "core/integrator.hpp"
#include "core/run.hpp"
#include "core/scene.hpp"
#include "core/nvector_span.hpp"
#include "core/simd.hpp"
#include "studies/catalogue.hpp"
#include "test_integrator_problems.hpp"

namespace fs = fctlab::sundials;
namespace simd = fctlab::simd;
using fctlab::Integrator;
using fctlab::StepObserver;
using fctlab::testing::build;
using fctlab::testing::WaveGrid;

namespace {

bool same_bits(std::span<const double> a, std::span<const double> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

fs::Context new_context() {
  SUNContext c = nullptr;
  if (SUNContext_Create(nullptr, &c) != 0) c = nullptr;
  return fs::Context(c);
}

/// A random sequence of the operations ERKStep and its relatives use, run on deferred vectors
/// and on plain serial vectors with the same (fast) operations: after every operation each
/// deferred vector must hold the plain one's values. They are compared through a dot product
/// with a fixed probe (a read that moves nothing, so the pending copies stay pending) and,
/// every few operations, element by element through const_view (which materialises them).
void random_operation_sequences_match_eager_copies() {
  const fs::Context ctx = new_context();
  ASSERT_NE(ctx, nullptr);
  constexpr sunindextype n = 37;
  constexpr int nv = 6;
  fs::Vector proto(fs::new_deferred_vector(n, ctx.get()));
  ASSERT_TRUE(proto && fs::is_deferred(proto.get()));
  fs::Vector plain_proto(N_VNew_Serial(n, ctx.get()));
  N_VEnableFusedOps_Serial(plain_proto.get(), SUNTRUE);
  fs::use_fast_serial_ops(plain_proto.get());
  std::vector<fs::Vector> d, p;
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto fill = [&](N_Vector a, N_Vector b) {
    auto va = fs::view(a);
    auto vb = fs::view(b);
    for (sunindextype i = 0; i < n; ++i) va[i] = vb[i] = u(rng);
  };
  for (int k = 0; k < nv; ++k) {
    d.emplace_back(N_VClone(proto.get()));
    p.emplace_back(N_VClone(plain_proto.get()));
    ASSERT_TRUE(fs::is_deferred(d.back().get()));
    fill(d.back().get(), p.back().get());
  }
  fs::Vector probe(N_VClone(plain_proto.get()));
  for (double& x : fs::view(probe.get())) x = u(rng);
  const auto before = fs::deferred_copy_counts();
  std::uniform_int_distribution<int> pick(0, nv - 1), op(0, 15);
  const auto check = [&](int step, int o) {
    for (int k = 0; k < nv; ++k) {
      const double a = N_VDotProd(d[k].get(), probe.get());
      const double b = N_VDotProd(p[k].get(), probe.get());
      ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "vector " << k << " after step " << step << ", op " << o;
    }
  };
  for (int step = 0; step < 20000; ++step) {
    const int o = op(rng);
    const int x = pick(rng), y = pick(rng), z = pick(rng);
    const double a = u(rng), b = u(rng);
    const auto both = [&](auto f) {
      f(d);
      f(p);
    };
    switch (o) {
      case 0:
      case 1:
      case 2:  // copies, the operation being deferred: three times as likely as the others
        both([&](auto& v) { N_VScale(1.0, v[x].get(), v[z].get()); });
        break;
      case 3:
        both([&](auto& v) { N_VScale(a, v[x].get(), v[z].get()); });
        break;
      case 4: {
        const double bb = step % 3 == 0 ? a : (step % 3 == 1 ? -a : b);  // SUNDIALS' special cases
        both([&](auto& v) { N_VLinearSum(a, v[x].get(), bb, v[y].get(), v[z].get()); });
        break;
      }
      case 5:
        both([&](auto& v) { N_VConst(a, v[z].get()); });
        break;
      case 6: {  // a fused linear combination of 1..6 terms, z possibly among them
        const int m = 1 + step % 6;
        std::vector<int> terms(static_cast<std::size_t>(m));
        for (int& t : terms) t = pick(rng);
        std::vector<double> c(static_cast<std::size_t>(m));
        for (double& ci : c) ci = u(rng);
        if (step % 4 == 0) c[0] = 1.0;  // the z += ... form when z is the first term
        both([&](auto& v) {
          std::vector<N_Vector> X;
          for (int t : terms) X.push_back(v[static_cast<std::size_t>(t)].get());
          N_VLinearCombination(m, c.data(), X.data(), v[z].get());
        });
        break;
      }
      case 7:
        both([&](auto& v) { N_VProd(v[x].get(), v[y].get(), v[z].get()); });
        break;
      case 8: {  // a write through the raw pointer (as a right-hand side or the post-step)
        const auto i = static_cast<std::size_t>(step % n);
        const double w = u(rng);
        both([&](auto& v) { fs::view(v[z].get())[i] = w; });
        break;
      }
      case 9:  // a read through the pointer
        ASSERT_TRUE(same_bits(fs::const_view(d[z].get()), fs::const_view(p[z].get())))
            << "step " << step;
        break;
      case 10: {  // destroyed and replaced by a fresh clone holding a copy of another vector
        if (x == z) break;
        both([&](auto& v) {
          v[z].reset(N_VClone(v[x].get()));
          N_VScale(1.0, v[x].get(), v[z].get());
        });
        break;
      }
      case 11: {
        double ca[2] = {a, b};
        both([&](auto& v) {
          N_Vector Y[2] = {v[y].get(), v[x].get()};
          N_Vector Z[2] = {v[z].get(), v[(z + 1) % nv].get()};
          N_VScaleAddMulti(2, ca, v[x].get(), Y, Z);
        });
        break;
      }
      case 12:
        both([&](auto& v) { N_VAbs(v[x].get(), v[z].get()); });
        break;
      case 13: {
        both([&](auto& v) {
          N_Vector X[2] = {v[x].get(), v[y].get()};
          N_Vector Y[2] = {v[y].get(), v[z].get()};
          N_Vector Z[2] = {v[z].get(), v[x].get()};
          N_VLinearSumVectorArray(2, a, X, b, Y, Z);
        });
        break;
      }
      case 14: {  // every entry replaced through overwrite_view (a right-hand side's output)
        std::vector<double> w(static_cast<std::size_t>(n));
        for (double& wi : w) wi = u(rng);
        const auto out = fs::overwrite_view(d[z].get());
        std::copy(w.begin(), w.end(), out.begin());
        std::copy(w.begin(), w.end(), fs::view(p[z].get()).begin());
        break;
      }
      case 15: {  // weighted norms, the weights often a constant vector (an infinite one too)
        if (step % 2 == 0) {
          const double cw = step % 10 == 0 ? std::numeric_limits<double>::infinity() : a;
          both([&](auto& v) { N_VConst(cw, v[z].get()); });
        }
        if (step % 3 == 0) both([&](auto& v) { N_VScale(1.0, v[z].get(), v[y].get()); });
        const int w = step % 3 == 0 ? y : z;
        const double r[2] = {N_VWrmsNorm(d[x].get(), d[w].get()), N_VWL2Norm(d[x].get(), d[w].get())};
        const double q[2] = {N_VWrmsNorm(p[x].get(), p[w].get()), N_VWL2Norm(p[x].get(), p[w].get())};
        ASSERT_EQ(std::memcmp(r, q, sizeof r), 0) << "step " << step << ": " << r[0] << " " << q[0];
        break;
      }
    }
    check(step, o);
    if (::testing::Test::HasFatalFailure()) return;
    // Keep the values bounded (products and sums would otherwise under- or overflow).
    if (step % 50 == 49) {
      for (int k = 0; k < nv; ++k) fill(d[k].get(), p[k].get());
    }
  }
  for (int k = 0; k < nv; ++k) EXPECT_TRUE(same_bits(fs::const_view(d[k].get()), fs::const_view(p[k].get())));
  const auto after = fs::deferred_copy_counts();
  // The sequence exercised the deferred paths (not only the eager fallbacks).
  EXPECT_GT(after.deferred - before.deferred, 1000);
  EXPECT_GT(after.skipped - before.skipped, 100);
  EXPECT_GT(after.made - before.made, 100);
  EXPECT_GT(after.swapped - before.swapped, 100);
}

TEST(DeferredVector, RandomOperationSequencesMatchEagerCopies) {
  // On every vector width the operations are compiled for (core/simd.hpp).
  simd::for_each_isa([](simd::Isa isa) {
    SCOPED_TRACE(simd::isa_name(isa));
    random_operation_sequences_match_eager_copies();
  });
}

TEST(DeferredVector, CopiesMoveDataOnlyWhenTheSourceChanges) {
  const fs::Context ctx = new_context();
  ASSERT_NE(ctx, nullptr);
  fs::Vector x(fs::new_deferred_vector(4, ctx.get()));
  fs::Vector z(N_VClone(x.get()));
  N_VConst(2.0, x.get());
  N_VConst(-1.0, z.get());
  const auto c0 = fs::deferred_copy_counts();
  N_VScale(1.0, x.get(), z.get());  // z <- x: deferred
  auto c = fs::deferred_copy_counts();
  EXPECT_EQ(c.deferred - c0.deferred, 1);
  EXPECT_EQ(c.made - c0.made, 0);
  EXPECT_EQ(N_VMaxNorm(z.get()), 2.0);  // read through x
  N_VScale(1.0, z.get(), x.get());      // x <- z: x holds those values already
  c = fs::deferred_copy_counts();
  EXPECT_EQ(c.skipped - c0.skipped, 1);
  EXPECT_EQ(c.made - c0.made, 0);
  N_VConst(3.0, x.get());  // x changes: z takes its copy first
  c = fs::deferred_copy_counts();
  EXPECT_EQ(c.made - c0.made, 1);
  for (double v : fs::const_view(z.get())) EXPECT_EQ(v, 2.0);
  for (double v : fs::const_view(x.get())) EXPECT_EQ(v, 3.0);
  N_VScale(1.0, x.get(), z.get());
  N_VConst(5.0, z.get());  // z overwritten: x's copy is simply dropped
  c = fs::deferred_copy_counts();
  EXPECT_EQ(c.made - c0.made, 1);
  for (double v : fs::const_view(x.get())) EXPECT_EQ(v, 3.0);
  for (double v : fs::const_view(z.get())) EXPECT_EQ(v, 5.0);
  // Destroying a source hands its values to its dependents.
  N_VScale(1.0, x.get(), z.get());
  x.reset();
  for (double v : fs::const_view(z.get())) EXPECT_EQ(v, 3.0);
}

/// Every state the observer sees and the final one, for integrator `name` on the wave grid
/// (with a post-step that changes the state when `hook`, as FCT does).
std::vector<double> trajectory(const std::string& name, const std::string& yaml, bool hook,
                               bool deferred, long* copies_made = nullptr, long* swapped = nullptr,
                               long* steps = nullptr) {
  fs::set_deferred_copies(deferred);
  WaveGrid grid(40, 1.0, 0.0, false);
  if (hook) {
    grid.hook = [](double, double, std::span<const double> y_old, std::span<double> y_new) {
      for (std::size_t i = 0; i < y_new.size(); ++i) y_new[i] = 0.999 * y_new[i] + 0.001 * y_old[i];
    };
  }
  std::vector<double> y0(grid.size());
  grid.initial_state(y0);
  struct Record final : StepObserver {
    std::vector<double> all;
    void on_step(double t, double dt, long, std::span<const double> y) override {
      all.push_back(t);
      all.push_back(dt);
      all.insert(all.end(), y.begin(), y.end());
    }
  } rec;
  auto integ = build(name, 0.5, yaml);
  integ->init(grid, 0.0, y0);
  integ->advance_to(0.05, &rec);  // warm-up (the solver's first step, its clones)
  const auto c0 = fs::deferred_copy_counts();
  const long s0 = integ->stats().steps;
  integ->advance_to(0.3, &rec);
  integ->advance_to(0.5, &rec);
  if (copies_made) *copies_made = fs::deferred_copy_counts().made - c0.made;
  if (swapped) *swapped = fs::deferred_copy_counts().swapped - c0.swapped;
  if (steps) *steps = integ->stats().steps - s0;
  const auto y = integ->state();
  rec.all.insert(rec.all.end(), y.begin(), y.end());
  fs::set_deferred_copies(true);
  return rec.all;
}

// The fixed-step adapter's norm: zero constant weights on a deferred vector take a finiteness
// check instead of the sum (nvector_fast.cpp, wsqrsum); the norms must be the bits of the
// same operations on a plain vector with those weights stored, for finite entries (+0) and
// with an infinity or a NaN anywhere (the sum then runs: NaN, its payload included).
TEST(DeferredVector, ZeroWeightNormsGiveTheSumsBits) {
  const fs::Context ctx = new_context();
  ASSERT_NE(ctx, nullptr);
  const double nan_payload = std::bit_cast<double>(0x7ff8000000000123ULL);
  for (const sunindextype n : {1, 7, 37, 1000}) {
    fs::Vector x(fs::new_deferred_vector(n, ctx.get())), w(N_VClone(x.get()));
    fs::Vector px(N_VNew_Serial(n, ctx.get()));
    fs::use_fast_serial_ops(px.get());
    fs::Vector pw(N_VClone(px.get()));
    for (const double zero : {0.0, -0.0}) {
      for (const double odd : {0.0, std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity(), nan_payload}) {
        for (const sunindextype at : {sunindextype{0}, n / 2, n - 1}) {
          {
            const auto xv = fs::overwrite_view(x.get());
            const auto pv = fs::view(px.get());
            for (sunindextype i = 0; i < n; ++i) {
              xv[static_cast<std::size_t>(i)] = pv[static_cast<std::size_t>(i)] =
                  (i == at && odd != 0.0) ? odd : 1e3 * std::sin(0.7 * static_cast<double>(i));
            }
          }
          N_VConst(zero, w.get());
          for (double& v : fs::view(pw.get())) v = zero;
          const double got[2] = {N_VWrmsNorm(x.get(), w.get()), N_VWL2Norm(x.get(), w.get())};
          const double want[2] = {N_VWrmsNorm(px.get(), pw.get()), N_VWL2Norm(px.get(), pw.get())};
          EXPECT_EQ(std::memcmp(got, want, sizeof got), 0)
              << "n " << n << ", weight " << zero << ", entry " << at << " = " << odd << ": "
              << got[0] << " against " << want[0];
          EXPECT_EQ(std::isnan(got[0]), odd != 0.0);
        }
      }
    }
  }
}

TEST(DeferredVector, ErkRunsAreBitwiseTheSameWithAndWithout) {
  struct Case {
    const char* name;
    const char* yaml;
  };
  for (const Case c : {Case{"ssprk3_sundials", "{}"}, Case{"ARKODE_HEUN_EULER_2_1_2", "{adaptive: false}"},
                       Case{"ARKODE_BOGACKI_SHAMPINE_4_2_3", "{}"},
                       Case{"ARKODE_VERNER_8_5_6", "{rtol: 1e-8}"}}) {
    for (const bool hook : {false, true}) {
      SCOPED_TRACE(std::string(c.name) + (hook ? " with a post-step" : ""));
      const auto on = trajectory(c.name, c.yaml, hook, true);
      const auto off = trajectory(c.name, c.yaml, hook, false);
      ASSERT_GT(on.size(), 200u);
      EXPECT_TRUE(same_bits(on, off));
    }
  }
}

TEST(DeferredVector, AFixedErkStepMovesNoStateCopy) {
  // SUNDIALS 6.4.1's ERKStep copies the state four times per step (core/nvector_fast.cpp);
  // deferred, none is made: the copy of f(y_{n+1}) into ark_mem->fn becomes a buffer exchange
  // when the next right-hand side overwrites its source. With the post-step too.
  for (const bool hook : {false, true}) {
    long made = 0, swapped = 0, steps = 0;
    trajectory("ssprk3_sundials", "{}", hook, true, &made, &swapped, &steps);
    ASSERT_GT(steps, 20);
    EXPECT_EQ(made, 0) << "copies made in " << steps << " steps" << (hook ? " (post-step)" : "");
    EXPECT_EQ(swapped, steps);
  }
}

}  // namespace

// ---- the precondition of overwrite_view: Discretisation::rhs writes every entry -----------

namespace {

TEST(RhsContract, EveryDiscretisationWritesEveryEntryOfDydt) {
  // The ERK adapter hands the right-hand side a buffer whose contents are stale
  // (sundials::overwrite_view): an entry that rhs leaves unwritten would keep another vector's
  // values. So: dydt filled with NaN before the call, every entry finite after it, for every
  // discretisation, end condition, interface and stabilisation, at rest and in motion.
  fctlab::register_everything();
  const std::string base = R"(scene: contract
materials: {steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9},
            al: {model: linear_elastic, density: 2700, bulk_modulus: 76e9, shear_modulus: 26e9}}
bodies:
  - {name: flyer, material: al, from: -0.01, to: 0.0, velocity: 50}
  - {name: target, material: steel, from: 0.0, to: 0.03}
end_time: 1e-6
method: {spacing: 1e-3}
)";
  int cases = 0;
  for (const std::string disc : {"fd", "sph", "fv"}) {
    for (const std::string ends : {"{left: free, right: free}", "{left: fixed, right: {velocity: -3}}"}) {
      for (const std::string iface : {"bonded", "separable"}) {
        for (const std::string stab : {"none", "viscosity", "fct", "[viscosity, fct]"}) {
          if (disc == "fv" && (stab == "viscosity" || stab == "[viscosity, fct]")) continue;
          std::vector<std::string> sets = {"method.discretisation=" + disc, "boundaries=" + ends,
                                           "interfaces=" + iface, "method.stabilisation=" + stab};
          if (disc == "fv") {
            sets.push_back("method.fv.time=semi_discrete");
            sets.push_back("method.integrator.name=ssprk3");
          }
          SCOPED_TRACE(disc + " " + ends + " " + iface + " " + stab);
          std::optional<fctlab::Simulation> sim;
          try {
            sim.emplace(fctlab::build_simulation(
                fctlab::read_scene(fctlab::load_scene_string(base, "contract.yaml", sets))));
          } catch (const std::exception& e) {
            ADD_FAILURE() << e.what();
            continue;
          }
          auto& d = *sim->discretisation;
          std::vector<double> y(d.size()), f(d.size(), std::numeric_limits<double>::quiet_NaN());
          d.initial_state(y);
          d.rhs(0.0, y, f);
          std::size_t unwritten = 0;
          for (double x : f) unwritten += std::isfinite(x) ? 0 : 1;
          EXPECT_EQ(unwritten, 0u) << "of " << f.size() << " entries";
          // Again from a state in motion (a stage of a step).
          for (std::size_t i = 0; i < y.size(); ++i) y[i] += 1e-9 * f[i];
          std::fill(f.begin(), f.end(), std::numeric_limits<double>::quiet_NaN());
          d.rhs(1e-9, y, f);
          unwritten = 0;
          for (double x : f) unwritten += std::isfinite(x) ? 0 : 1;
          EXPECT_EQ(unwritten, 0u) << "of " << f.size() << " entries (second call)";
          ++cases;
        }
      }
    }
  }
  EXPECT_EQ(cases, 40);  // 3 x 2 x 2 x 4 combinations, less FV's 8 with viscosity
  // Every registered discretisation is among those above (a new one must be added here).
  for (const std::string& name : fctlab::discretisations().names())
    EXPECT_TRUE(name == "fd" || name == "sph" || name == "fv") << name << " is not checked";
}

}  // namespace

// ---- compiled operations with SUNDIALS' own sums: the packaged bits --------------------------

namespace {

/// Bit for bit, except that any two NaNs match: which NaN an operation with two NaN operands
/// returns depends on their order, which the compiler may swap (a * b for b * a), so the sign
/// and payload of a NaN are not part of the contract. Signed zeros and infinities are.
bool same_value_bits(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_value_bits(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same_value_bits(a[i], b[i])) return false;
  return true;
}

/// Every operation of use_exact_serial_ops against the packaged serial one on the same data,
/// in random sequences with aliasing, zeros, infinities and NaNs (divisions by zero) and
/// SUNDIALS' special cases: vectors and scalar results must agree bit for bit after every
/// operation (same_value_bits).
void every_operation_gives_the_packaged_bits() {
  const fs::Context ctx = new_context();
  ASSERT_NE(ctx, nullptr);
  constexpr sunindextype n = 53;
  constexpr int nv = 7;
  fs::Vector packed_proto(N_VNew_Serial(n, ctx.get()));
  fs::Vector exact_proto(N_VNew_Serial(n, ctx.get()));
  N_VEnableFusedOps_Serial(packed_proto.get(), SUNTRUE);
  N_VEnableFusedOps_Serial(exact_proto.get(), SUNTRUE);
  fs::use_exact_serial_ops(exact_proto.get());
  ASSERT_NE(exact_proto->ops->nvdotprod, packed_proto->ops->nvdotprod);
  std::vector<fs::Vector> p, e;
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto fill = [&](int k) {
    auto a = fs::view(p[k].get());
    auto b = fs::view(e[k].get());
    for (sunindextype i = 0; i < n; ++i) a[i] = b[i] = (i % 11 == 0 ? 0.0 : u(rng));
  };
  for (int k = 0; k < nv; ++k) {
    p.emplace_back(N_VClone(packed_proto.get()));
    e.emplace_back(N_VClone(exact_proto.get()));
    fill(k);
  }
  std::uniform_int_distribution<int> pick(0, nv - 1), op(0, 17);
  int scalars = 0;
  for (int step = 0; step < 20000; ++step) {
    const int o = op(rng);
    const int x = pick(rng), y = pick(rng), z = pick(rng), w = pick(rng);
    const double a = u(rng), b = u(rng);
    const auto both = [&](auto f) {
      f(p);
      f(e);
    };
    const auto scalar = [&](auto f) {
      const double sp = f(p), se = f(e);
      ++scalars;
      ASSERT_TRUE(same_value_bits(sp, se)) << "op " << o << " step " << step << ": " << sp << " " << se;
    };
    switch (o) {
      case 0: {
        const double bb = step % 4 == 0 ? a : (step % 4 == 1 ? -a : (step % 4 == 2 ? 1.0 : b));
        const double aa = step % 5 == 0 ? 1.0 : (step % 5 == 1 ? -1.0 : a);
        both([&](auto& v) { N_VLinearSum(aa, v[x].get(), bb, v[y].get(), v[z].get()); });
        break;
      }
      case 1:
        both([&](auto& v) { N_VScale(step % 3 == 0 ? 1.0 : (step % 3 == 1 ? -1.0 : a), v[x].get(), v[z].get()); });
        break;
      case 2:
        both([&](auto& v) { N_VConst(a, v[z].get()); });
        break;
      case 3:
        both([&](auto& v) { N_VProd(v[x].get(), v[y].get(), v[z].get()); });
        break;
      case 4:  // (a zero divisor gives the same infinity or NaN in both)
        both([&](auto& v) { N_VDiv(v[x].get(), v[y].get(), v[z].get()); });
        break;
      case 5:
        both([&](auto& v) { N_VAbs(v[x].get(), v[z].get()); });
        break;
      case 6:
        both([&](auto& v) { N_VInv(v[x].get(), v[z].get()); });
        break;
      case 7:
        both([&](auto& v) { N_VAddConst(v[x].get(), a, v[z].get()); });
        break;
      case 8:
        both([&](auto& v) { N_VCompare(std::abs(a), v[x].get(), v[z].get()); });
        break;
      case 9:
        scalar([&](auto& v) { return N_VDotProd(v[x].get(), v[y].get()); });
        break;
      case 10:
        scalar([&](auto& v) { return N_VWrmsNorm(v[x].get(), v[y].get()); });
        scalar([&](auto& v) { return N_VWL2Norm(v[x].get(), v[y].get()); });
        break;
      case 11:
        scalar([&](auto& v) { return N_VWrmsNormMask(v[x].get(), v[y].get(), v[w].get()); });
        scalar([&](auto& v) { return N_VWSqrSumMaskLocal(v[x].get(), v[y].get(), v[w].get()); });
        break;
      case 12:
        scalar([&](auto& v) { return N_VL1Norm(v[x].get()); });
        scalar([&](auto& v) { return N_VMaxNorm(v[x].get()); });
        scalar([&](auto& v) { return N_VMin(v[x].get()); });
        break;
      case 13: {  // linear combinations of 1..10 terms, z possibly among them (first or not)
        const int m = 1 + step % 10;
        std::vector<int> terms(static_cast<std::size_t>(m));
        for (int& t : terms) t = pick(rng);
        if (step % 3 == 0) terms[0] = z;
        std::vector<double> c(static_cast<std::size_t>(m));
        for (double& ci : c) ci = u(rng);
        if (step % 2 == 0) c[0] = 1.0;
        both([&](auto& v) {
          std::vector<N_Vector> X;
          for (int t : terms) X.push_back(v[static_cast<std::size_t>(t)].get());
          N_VLinearCombination(m, c.data(), X.data(), v[z].get());
        });
        break;
      }
      case 14: {  // Z_i = a_i x + Y_i, Z_i sometimes Y_i
        const int m = 1 + step % 3;
        std::vector<double> c(static_cast<std::size_t>(m));
        for (double& ci : c) ci = u(rng);
        both([&](auto& v) {
          std::vector<N_Vector> Y, Z;
          for (int i = 0; i < m; ++i) {
            Y.push_back(v[(y + i) % nv].get());
            Z.push_back(step % 2 == 0 ? Y.back() : v[(z + i) % nv].get());
          }
          N_VScaleAddMulti(m, c.data(), v[x].get(), Y.data(), Z.data());
        });
        break;
      }
      case 15: {  // several dot products at once (classical Gram-Schmidt)
        const int m = 1 + step % 4;
        std::vector<double> dp(static_cast<std::size_t>(m)), de(dp.size());
        std::vector<N_Vector> Yp, Ye;
        for (int i = 0; i < m; ++i) {
          Yp.push_back(p[(y + i) % nv].get());
          Ye.push_back(e[(y + i) % nv].get());
        }
        N_VDotProdMulti(m, p[x].get(), Yp.data(), dp.data());
        N_VDotProdMulti(m, e[x].get(), Ye.data(), de.data());
        ASSERT_TRUE(same_value_bits(dp, de)) << "step " << step;
        break;
      }
      case 16:
        scalar([&](auto& v) { return N_VWSqrSumLocal(v[x].get(), v[y].get()); });
        break;
      case 17:
        fill(z);
        break;
    }
    if (::testing::Test::HasFatalFailure()) return;
    for (int k = 0; k < nv; ++k)
      ASSERT_TRUE(same_value_bits(fs::view(p[k].get()), fs::view(e[k].get()))) << "vector " << k << " after op " << o << ", step " << step;
    if (step % 40 == 39) {  // keep the values bounded
      for (int k = 0; k < nv; ++k) fill(k);
    }
  }
  EXPECT_GT(scalars, 5000);
}

TEST(ExactOps, EveryOperationGivesThePackagedBits) {
  // On every vector width the operations are compiled for (core/simd.hpp).
  simd::for_each_isa([](simd::Isa isa) {
    SCOPED_TRACE(simd::isa_name(isa));
    every_operation_gives_the_packaged_bits();
  });
}

/// The final state of a small FD flyer run (its whole state vector) with `integrator`.
std::vector<double> implicit_run(const std::string& integrator, const std::string& stabilisation,
                                 const std::string& interfaces, bool exact_ops,
                                 long* linear_iterations) {
  fctlab::register_everything();
  fs::set_compiled_exact_ops(exact_ops);
  const std::string scene = R"(scene: exact_ops
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: flyer,  material: steel, from: -0.02, to: 0.0, velocity: 50}
  - {name: target, material: steel, from: 0.0,   to: 0.05}
output: {times: [8e-6]}
method: {discretisation: fd, spacing: 1e-3}
)";
  fctlab::Simulation sim = fctlab::build_simulation(fctlab::read_scene(fctlab::load_scene_string(
      scene, "exact_ops.yaml",
      {"method.integrator.name=" + integrator, "method.stabilisation=" + stabilisation,
       "interfaces=" + interfaces})));
  const fctlab::RunResult r = fctlab::run_simulation(sim, fctlab::RunOptions{"", true});
  fs::set_compiled_exact_ops(true);
  EXPECT_EQ(r.status, "completed") << r.message;
  *linear_iterations = r.stats.linear_iterations;
  const auto y = sim.integrator->state();
  return {y.begin(), y.end()};
}

/// Whole implicit, IMEX, multirate and CVODE runs on the FD impact, where the Newton-Krylov
/// solves are near the edge of convergence: bitwise the same with the compiled operations as
/// with the packaged ones (the reason the adapters may use them at all).
TEST(ExactOps, ImplicitRunsAreBitwiseThoseOfThePackagedOperations) {
  struct Case {
    const char* integrator;
    const char* stabilisation;
    const char* interfaces;  // CVODE has no post-step hook, so no separable contact
  };
  for (const Case c : {Case{"ARKODE_SDIRK_2_1_2", "none", "separable"},
                       Case{"ARKODE_KVAERNO_4_2_3", "fct", "separable"},
                       Case{"ark_imex", "viscosity", "separable"}, Case{"mri", "viscosity", "separable"},
                       Case{"cvode_bdf", "viscosity", "bonded"}, Case{"cvode_adams", "none", "bonded"}}) {
    SCOPED_TRACE(std::string(c.integrator) + " " + c.stabilisation);
    long lin_compiled = 0, lin_packaged = 0;
    const auto compiled = implicit_run(c.integrator, c.stabilisation, c.interfaces, true, &lin_compiled);
    const auto packaged = implicit_run(c.integrator, c.stabilisation, c.interfaces, false, &lin_packaged);
    ASSERT_GT(compiled.size(), 100u);
    EXPECT_TRUE(same_bits(compiled, packaged));
    EXPECT_EQ(lin_compiled, lin_packaged);
  }
}

}  // namespace
