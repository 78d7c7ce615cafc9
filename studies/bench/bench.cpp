// fctlab_bench: Google Benchmark kernels of issue 6, each over N = 1e3 .. 1e6 (to 1e7: the
// full-step scaling benchmarks BM_StepFd, BM_StepSph and BM_SphNeighbourBuild, and the FCT
// kernels with their references BM_Stream and BM_Divide, so that every machine shows them with
// arrays beyond its caches as well as inside them), reporting items
// per second (one item = one value / cell / particle). BM_Stream (b = s a over N doubles) is
// the bandwidth reference of the same run.
//
// Counters the study script (studies/bench/run_bench_study.py) reads:
//   bytes_per_item  the bytes a kernel must read and write per item, stated below from its
//                   arrays (a lower bound on its memory traffic: scratch arrays that stay in
//                   cache are not counted); bytes/s = bytes_per_item * items/s;
//   copy_bytes_per_item  bytes per item of a restoring copy inside the timed loop (FCT and
//                   Zalesak: their input must be restored before each call); the study
//                   subtracts the BM_Stream time of the same N, which moves the same 16 bytes;
//   bytes_per_point (BM_Memory*)  heap bytes allocated by construction, init and the first
//                   step, per cell or particle (operator new, counted in this executable).
// Run:  build/fctlab_bench  [--benchmark_filter=Fct] [--fct_isa=avx2]   or the study: see
//       studies/bench/RESULTS.md
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "core/aligned_heap.hpp"
#include "core/nvector_span.hpp"
#include "core/run.hpp"
#include "core/simd.hpp"
#include "limiters/fct.hpp"
#include "sph/neighbours.hpp"
#include "studies/catalogue.hpp"

// ---- heap accounting for BM_Memory* (replaceable global operator new; its blocks aligned as
// the fctlab executable's, core/aligned_heap.hpp) ------------------------------------------
// Live bytes are counted with malloc_usable_size (what the allocator really reserves), so
// sized and unsized deletes agree. Two relaxed atomics per allocation: nothing in a timed loop
// allocates (tests/test_no_alloc.cpp), so the benchmarks do not see them.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<long> g_live_bytes{0}, g_peak_bytes{0};
void count_alloc(void* p) {
  const long now = g_live_bytes += static_cast<long>(malloc_usable_size(p));
  long peak = g_peak_bytes.load(std::memory_order_relaxed);
  while (now > peak && !g_peak_bytes.compare_exchange_weak(peak, now)) {
  }
}
}  // namespace
void* operator new(std::size_t n) {
  void* p = fctlab::heap_allocate(n);  // large blocks 64-byte aligned, as in fctlab
  count_alloc(p);
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept {
  if (p) g_live_bytes -= static_cast<long>(malloc_usable_size(p));
  std::free(p);
}
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }

namespace {

using namespace fctlab;

void sizes(benchmark::internal::Benchmark* b) {
  for (long n : {1000L, 10000L, 100000L, 1000000L}) b->Arg(n);
}
/// The scaling range of the study: 1e3 .. 1e7 (a 1e7-particle SPH state is 320 MB; the FCT
/// benchmarks' arrays at 1e7, 240-320 MB, exceed every cache).
void sizes_to_1e7(benchmark::internal::Benchmark* b) {
  for (long n : {1000L, 10000L, 100000L, 1000000L, 10000000L}) b->Arg(n);
}

/// A one-body steel bar of N cells / particles at rest with a smooth velocity field (so that
/// every code path, viscosity aside, does real work), built through the normal scene path.
Simulation bar(long n, const std::string& discretisation, const std::vector<std::string>& extra = {}) {
  register_everything();
  const double length = 0.1, spacing = length / static_cast<double>(n);
  std::vector<Override> sets = {"method.discretisation=" + discretisation,
                                "method.spacing=" + format_number(spacing)};
  sets.insert(sets.end(), extra.begin(), extra.end());
  const std::string scene = R"(scene: bench
materials: {steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}}
bodies: [{name: bar, material: steel, from: 0.0, to: 0.1, velocity: 10}]
boundaries: {left: free, right: free}
end_time: 1e-3
method: {spacing: 1e-3}
)";
  return build_simulation(read_scene(load_scene_string(scene, "bench.yaml", sets)));
}

std::vector<double> random_field(long n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (auto& x : v) x = u(rng);
  return v;
}

void BM_Stream(benchmark::State& state) {
  const auto a = random_field(state.range(0), 1);
  std::vector<double> b(a.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < a.size(); ++i) b[i] = 1.0001 * a[i];
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetBytesProcessed(state.iterations() * state.range(0) * 16);  // read a, write b
  state.counters["bytes_per_item"] = 16;
}
BENCHMARK(BM_Stream)->Apply(sizes_to_1e7);

// ---- BM_Divide: the division floor of Zalesak's limiter ---------------------------------
// b = a / c over N doubles, in vectors of the width the FCT kernels use in this run
// (fct_kernel_isa: 2, 4 or 8 lanes; GCC vector extensions, one vector division per vector).
// Zalesak's R+ = min(1, Q+/P+) and R- = min(1, Q-/P-) are two divisions per entry that no
// exact rewrite removes, so twice this time per item (at N = 1e3, where a, b, c sit in L1 and
// the division unit is the limit) is a floor under BM_ZalesakStep and BM_FctStepZalesak that
// the study sets against the streaming time.
template <int kW>
[[gnu::always_inline]] inline void divide_body(const double* a, const double* c, double* b,
                                               std::size_t n) {
  typedef double V __attribute__((vector_size(8 * kW)));
  std::size_t i = 0;
  for (; i + kW <= n; i += kW) {
    V x, y;
    __builtin_memcpy(&x, a + i, sizeof x);
    __builtin_memcpy(&y, c + i, sizeof y);
    const V q = x / y;
    __builtin_memcpy(b + i, &q, sizeof q);
  }
  for (; i < n; ++i) b[i] = a[i] / c[i];
}
void divide2(const double* a, const double* c, double* b, std::size_t n) {
  divide_body<2>(a, c, b, n);
}
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
[[gnu::target("avx2")]] void divide4(const double* a, const double* c, double* b, std::size_t n) {
  divide_body<4>(a, c, b, n);
}
[[gnu::target("avx512f,avx512vl,avx512dq")]] void divide8(const double* a, const double* c,
                                                          double* b, std::size_t n) {
  divide_body<8>(a, c, b, n);
}
#endif
void BM_Divide(benchmark::State& state) {
  const auto a = random_field(state.range(0), 6);
  auto c = random_field(state.range(0), 7);
  for (auto& x : c) x = 1.5 + 0.5 * x;  // in [1, 2]: no zero, no subnormal quotient
  std::vector<double> b(a.size());
  auto divide = divide2;
  const std::string isa = limiters::fct_kernel_isa();
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  // (zen1 runs Zalesak's limiter, the kernels with divisions, in AVX2)
  if (isa == "avx2" || isa == "avx2_reload" || isa == "zen1") divide = divide4;
  if (isa == "avx512") divide = divide8;
#endif
  for (auto _ : state) {
    divide(a.data(), c.data(), b.data(), b.size());
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["bytes_per_item"] = 24;  // read a and c, write b
  state.counters["divisions_per_item"] = 1;
}
BENCHMARK(BM_Divide)->Apply(sizes_to_1e7);

void fct_step(benchmark::State& state, limiters::FctLimiter limiter) {
  const auto v_old = random_field(state.range(0), 2);
  auto v = random_field(state.range(0), 3);
  const auto v0 = v;
  limiters::FctOptions o;
  o.limiter = limiter;
  limiters::FctWorkspace work;
  limiters::fct_correct(v_old, v, {}, 0.5, o, work);  // warm-up: sizes the workspace
  for (auto _ : state) {
    // Restoring the transported field is part of the timed loop (16 bytes per item, a
    // streaming copy): pausing the timer costs more than the copy at small N.
    std::copy(v0.begin(), v0.end(), v.begin());
    limiters::fct_correct(v_old, v, {}, 0.5, o, work);
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  // The arrays it must read and write: v_old (read, 8 B), v (read + write, 16 B); the
  // restoring copy (16 B) is timed with it and reported apart.
  state.SetBytesProcessed(state.iterations() * state.range(0) * 40);
  state.counters["bytes_per_item"] = 24;
  state.counters["copy_bytes_per_item"] = 16;
}
void BM_FctStep(benchmark::State& s) { fct_step(s, limiters::FctLimiter::boris_book); }
void BM_FctStepWidened(benchmark::State& s) { fct_step(s, limiters::FctLimiter::widened); }
// The whole FCT correction (eqs. 6-8, 10) with Zalesak's limiter, as the FD, FV and SPH
// solvers call it (BM_ZalesakStep below times the limiter alone).
void BM_FctStepZalesak(benchmark::State& s) { fct_step(s, limiters::FctLimiter::zalesak); }
BENCHMARK(BM_FctStep)->Apply(sizes_to_1e7);
BENCHMARK(BM_FctStepWidened)->Apply(sizes_to_1e7);
BENCHMARK(BM_FctStepZalesak)->Apply(sizes_to_1e7);

void BM_ZalesakStep(benchmark::State& state) {
  const long n = state.range(0);
  const auto u_low = random_field(n, 4);
  const auto flux0 = random_field(n - 1, 5);
  std::vector<limiters::Pair> pairs(static_cast<std::size_t>(n - 1));
  for (std::size_t k = 0; k < pairs.size(); ++k)
    pairs[k] = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k + 1)};
  auto flux = flux0;
  limiters::ZalesakWorkspace work;
  limiters::zalesak_limit(pairs, u_low, {}, {}, flux, work);  // warm-up: sizes the workspace
  for (auto _ : state) {
    std::copy(flux0.begin(), flux0.end(), flux.begin());  // timed, as in fct_step
    limiters::zalesak_limit(pairs, u_low, {}, {}, flux, work);
    benchmark::DoNotOptimize(flux.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
  // Per item (one entry and about one pair): u_low read (8 B), the pair (i, j) read (8 B), its
  // flux read + written (16 B); the restoring copy of the fluxes (16 B) is timed with it.
  state.counters["bytes_per_item"] = 32;
  state.counters["copy_bytes_per_item"] = 16;
}
BENCHMARK(BM_ZalesakStep)->Apply(sizes_to_1e7);

void rhs(benchmark::State& state, const std::string& disc) {  // items = cells / particles
  Simulation sim = bar(state.range(0), disc);
  Discretisation& d = *sim.discretisation;
  std::vector<double> f(d.size());
  // Two states that differ in their positions (the second shifted by a hundredth of a cell),
  // used in turn: every call sees new positions, as every stage of a Runge-Kutta step does.
  // (SPH reuses its pair geometry when the positions are bitwise those of the last call, which
  // a loop over one state would measure instead of the right-hand side.)
  std::vector<double> y[2] = {std::vector<double>(d.size()), std::vector<double>(d.size())};
  d.initial_state(y[0]);
  y[1] = y[0];
  const double shift = 0.01 * 0.1 / static_cast<double>(state.range(0));  // m
  for (std::size_t i = 0; i < d.fields().front().size; ++i) y[1][i] += shift;  // positions
  std::size_t k = 0;
  for (auto _ : state) {
    d.rhs(0.0, y[k], f);
    k ^= 1;
    benchmark::DoNotOptimize(f.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  // FD, per cell (and its node): v and sigma read (16 B), dx/dt, dv/dt, dsigma/dt written
  // (24 B): 40 B. (The node's 1/m and the cell's M/dX are one value per run of a body,
  // StaggeredFd::NodeRun::coef, since the tenth session; 56 B where they were read per node
  // and cell. Node indices not counted.)
  // SPH, per particle: x, v, sigma, rho read (32 B), four derivatives written (32 B), m read
  // (8 B), two pairs (i, j) and their dW/dr read (2 x 8 B): 88 B. (The bar is one material
  // and one spacing: its uniform runs read rho0, M and h_ij once, UniformRun::same_material
  // and same_h; 120 B where they are read per particle and pair.)
  state.counters["bytes_per_item"] = disc == "fd" ? 40 : 88;
}
void BM_FdRhs(benchmark::State& s) { rhs(s, "fd"); }
void BM_SphRhs(benchmark::State& s) { rhs(s, "sph"); }  // cubic spline, h = 1.2 dx (defaults)
BENCHMARK(BM_FdRhs)->Apply(sizes);
BENCHMARK(BM_SphRhs)->Apply(sizes);

/// The bar's simulation started for stepping: initialised, its step dt (Courant 0.5 of the
/// stable step, s), and one warm-up step taken (workspaces, first touch of the stage vectors).
struct Stepping {
  Simulation sim;
  double dt = 0;
};
Stepping start_stepping(long n, const std::string& disc, const std::vector<std::string>& sets) {
  Stepping s{bar(n, disc, sets), 0.0};
  Discretisation& d = *s.sim.discretisation;
  std::vector<double> y0(d.size());
  d.initial_state(y0);
  s.sim.integrator->init(d, 0.0, y0);
  s.dt = 0.5 * d.max_stable_dt(y0);
  s.sim.integrator->advance_to(s.dt, nullptr);
  return s;
}

/// Times one step of the bar's simulation at a time, after start_stepping's warm-up step;
/// items = cells or particles.
void time_steps(benchmark::State& state, const std::string& disc, const std::vector<std::string>& sets) {
  Stepping s = start_stepping(state.range(0), disc, sets);
  Integrator& integ = *s.sim.integrator;
  for (auto _ : state) integ.advance_to(integ.time() + s.dt, nullptr);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

/// One full step of a named integrator on the FD bar (items = cells).
void step(benchmark::State& state, const std::string& integrator) {
  time_steps(state, "fd", {"method.integrator.name=" + integrator});
}
void BM_StepBuiltinSsprk3(benchmark::State& s) { step(s, "ssprk3"); }
void BM_StepSundialsSsprk3(benchmark::State& s) { step(s, "ssprk3_sundials"); }  // ARKODE ERKStep
/// The same with eager copies (the packaged serial vector's behaviour): what the deferred
/// copies of the ERK adapter's vectors save (core/nvector_fast.cpp).
void BM_StepSundialsSsprk3EagerCopies(benchmark::State& s) {
  fctlab::sundials::set_deferred_copies(false);
  step(s, "ssprk3_sundials");
  fctlab::sundials::set_deferred_copies(true);
}
BENCHMARK(BM_StepBuiltinSsprk3)->Apply(sizes);
BENCHMARK(BM_StepSundialsSsprk3)->Apply(sizes);
BENCHMARK(BM_StepSundialsSsprk3EagerCopies)->Apply(sizes);

/// The ARKODE target's ratio measured within one process, in interleaved blocks: the built-in
/// and the ARKODE ssprk3 step of the same bar, each in its own Simulation, alternate in blocks
/// of about 25 ms (the first of each pair alternating; one untimed step opens each block, so
/// that every timed step runs on its own working set, as in BM_StepBuiltinSsprk3 and
/// BM_StepSundialsSsprk3). Adjacent blocks see the same phase of a shared machine, whose speed
/// drifts over seconds (up to 2x on the Zen 1 of 2026-12-17), so the ratio of a pair of blocks
/// is far steadier than the ratio of two benchmarks run one after the other. Counters: the
/// medians of the two steps (ns per point), and the median and quartiles over the pairs of
/// ARKODE / built-in. Items = cells of the built-in's steps.
void BM_StepPairSsprk3(benchmark::State& state) {
  const long n = state.range(0);
  struct Side {
    Stepping run;
    std::vector<double> ns;  // ns per point per step, one per block
  };
  const auto make = [&](const std::string& integrator) {
    return Side{start_stepping(n, "fd", {"method.integrator.name=" + integrator}), {}};
  };
  Side sides[2] = {make("ssprk3"), make("ssprk3_sundials")};
  // Steps per block: about 25 ms at 40 ns per point and step, at least 2.
  const long steps = std::max(2L, std::lround(25e6 / (40.0 * static_cast<double>(n))));
  const auto block = [&](Side& s) {
    Integrator& integ = *s.run.sim.integrator;
    const double dt = s.run.dt;
    integ.advance_to(integ.time() + dt, nullptr);  // untimed: brings its data back
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < steps; ++k) integ.advance_to(integ.time() + dt, nullptr);
    const std::chrono::duration<double, std::nano> el = std::chrono::steady_clock::now() - t0;
    s.ns.push_back(el.count() / static_cast<double>(steps * n));
  };
  long pairs = 0;
  for (auto _ : state) {
    const int first = static_cast<int>(pairs % 2);
    block(sides[first]);
    block(sides[1 - first]);
    ++pairs;
  }
  std::vector<double> ratio(sides[0].ns.size());
  for (std::size_t i = 0; i < ratio.size(); ++i) ratio[i] = sides[1].ns[i] / sides[0].ns[i];
  const auto quantile = [](std::vector<double> v, double q) {  // linear between order stats
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(pos);
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  state.SetItemsProcessed(pairs * steps * n);
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["steps_per_block"] = static_cast<double>(steps);
  state.counters["builtin_ns_per_point"] = quantile(sides[0].ns, 0.5);
  state.counters["sundials_ns_per_point"] = quantile(sides[1].ns, 0.5);
  state.counters["ratio_median"] = quantile(ratio, 0.5);
  state.counters["ratio_q25"] = quantile(ratio, 0.25);
  state.counters["ratio_q75"] = quantile(ratio, 0.75);
}
BENCHMARK(BM_StepPairSsprk3)->Apply(sizes)->Iterations(40)->Unit(benchmark::kMillisecond);

/// SUNDIALS' packaged serial N_Vector operations against the compiled replacements that the
/// ERK adapter installs (sundials::use_fast_serial_ops, core/nvector_span.hpp), on the two
/// operations of every ERK step: the fused linear combination of a stage (z = sum of 4 terms,
/// 40 B per item) and the weighted RMS norm (16 B per item).
void nvector_ops(benchmark::State& state, bool fast, bool norm) {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) {
    state.SkipWithError("SUNContext_Create failed");
    return;
  }
  {
    const auto n = static_cast<sunindextype>(state.range(0));
    namespace fs = fctlab::sundials;  // (SUNDIALS has a ::sundials namespace of its own)
    fs::Vector z(N_VNew_Serial(n, ctx));
    N_VEnableFusedOps_Serial(z.get(), SUNTRUE);
    if (fast) fs::use_fast_serial_ops(z.get());
    fs::Vector x[4] = {fs::Vector(N_VClone(z.get())), fs::Vector(N_VClone(z.get())),
                       fs::Vector(N_VClone(z.get())), fs::Vector(N_VClone(z.get()))};
    for (int k = 0; k < 4; ++k) {
      const auto r = random_field(state.range(0), 10 + static_cast<unsigned>(k));
      std::copy(r.begin(), r.end(), fs::view(x[k].get()).begin());
    }
    N_Vector xs[4] = {x[0].get(), x[1].get(), x[2].get(), x[3].get()};
    double c[4] = {1.0, 0.1, 0.2, 0.3};
    double sink = 0;
    for (auto _ : state) {
      if (norm) {
        sink += N_VWrmsNorm(xs[0], xs[1]);
      } else {
        N_VLinearCombination(4, c, xs, z.get());
      }
      benchmark::DoNotOptimize(sink);
      benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
    state.counters["bytes_per_item"] = norm ? 16 : 40;
  }
  SUNContext_Free(&ctx);
}
void BM_NVLinearCombinationPackaged(benchmark::State& s) { nvector_ops(s, false, false); }
void BM_NVLinearCombinationFast(benchmark::State& s) { nvector_ops(s, true, false); }
void BM_NVWrmsNormPackaged(benchmark::State& s) { nvector_ops(s, false, true); }
void BM_NVWrmsNormFast(benchmark::State& s) { nvector_ops(s, true, true); }
BENCHMARK(BM_NVLinearCombinationPackaged)->Arg(100000)->Arg(1000000);
BENCHMARK(BM_NVLinearCombinationFast)->Arg(100000)->Arg(1000000);
BENCHMARK(BM_NVWrmsNormPackaged)->Arg(100000)->Arg(1000000);
BENCHMARK(BM_NVWrmsNormFast)->Arg(100000)->Arg(1000000);

/// One full time step of the paper's method on the bar (leapfrog + widened FCT, Courant 0.5):
/// FD (items = cells) or SPH (items = particles: both right-hand-side halves, the neighbour
/// list's validity check every half, ghost particles and the FCT post-step), 1e3 .. 1e7.
void full_step(benchmark::State& state, const std::string& disc) {
  time_steps(state, disc, {"method.stabilisation=fct"});
}
void BM_StepFd(benchmark::State& s) { full_step(s, "fd"); }
void BM_StepSph(benchmark::State& s) { full_step(s, "sph"); }
BENCHMARK(BM_StepFd)->Apply(sizes_to_1e7)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepSph)->Apply(sizes_to_1e7)->Unit(benchmark::kMicrosecond);

/// A full rebuild of the SPH neighbour list (sliding window over the sorted positions) on a
/// lattice at h = 1.2 dx with the solver's reach 2h + skin = 2.9 dx: O(N), the part of the
/// neighbour search that BM_StepSph only pays when the list goes stale.
void BM_SphNeighbourBuild(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const double dx = 0.1 / static_cast<double>(n);
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = (static_cast<double>(i) + 0.5) * dx;
  sph::NeighbourList list;
  list.init(n, 2.9 * dx, 4 * n);
  for (auto _ : state) {
    list.build(x);
    benchmark::DoNotOptimize(list.pairs().data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["pairs_per_item"] =
      static_cast<double>(list.pairs().size()) / static_cast<double>(n);
}
BENCHMARK(BM_SphNeighbourBuild)->Apply(sizes_to_1e7);

/// Heap bytes per cell / particle: the peak of live operator-new bytes over construction,
/// init and one step with FCT (leapfrog for fd and sph, fv's default forward Euler), less the
/// live bytes before (fd, sph, fv at the given N).
void memory(benchmark::State& state, const std::string& disc) {
  for (auto _ : state) {
    const long before = g_live_bytes.load();
    g_peak_bytes = before;
    {
      Simulation sim = bar(state.range(0), disc, {"method.stabilisation=fct"});
      Discretisation& d = *sim.discretisation;
      std::vector<double> y0(d.size());
      d.initial_state(y0);
      sim.integrator->init(d, 0.0, y0);
      sim.integrator->advance_to(0.5 * d.max_stable_dt(y0), nullptr);
      benchmark::DoNotOptimize(sim.integrator->state().data());
    }
    state.counters["bytes_per_point"] =
        static_cast<double>(g_peak_bytes.load() - before) / static_cast<double>(state.range(0));
  }
}
void BM_MemoryFd(benchmark::State& s) { memory(s, "fd"); }
void BM_MemorySph(benchmark::State& s) { memory(s, "sph"); }
void BM_MemoryFv(benchmark::State& s) { memory(s, "fv"); }
BENCHMARK(BM_MemoryFd)->Arg(1000000)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MemorySph)->Arg(1000000)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MemoryFv)->Arg(1000000)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

// Google Benchmark's main, plus --fct_isa=baseline|avx2|avx2_reload|zen1|avx512 to time one
// instruction-set variant of the FCT kernels (default: fct_kernel_isa's, fct.hpp; all give
// the same bits), and the variants used in the JSON context (fct_kernel_isa; simd_isa, the
// widest of core/simd.hpp's dispatched loops), which the study reports.
int main(int argc, char** argv) {
  std::vector<char*> args;
  const std::string flag = "--fct_isa=";
  for (int k = 0; k < argc; ++k) {
    const std::string a = argv[k];
    if (a.rfind(flag, 0) == 0) {
      try {
        limiters::set_fct_kernel_isa(a.substr(flag.size()));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "fctlab_bench: %s\n", e.what());
        return 2;
      }
    } else {
      args.push_back(argv[k]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::AddCustomContext("fct_kernel_isa", limiters::fct_kernel_isa());
  benchmark::AddCustomContext("simd_isa", simd::isa_name(simd::current_isa()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
