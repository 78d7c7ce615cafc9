#include "sph/sph.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include "core/errors.hpp"
#include "core/simd.hpp"
#include "core/simd_vec.hpp"
#include "limiters/fct_params.hpp"

namespace fctlab::sph {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Verlet skin of the neighbour list, in units of the smallest spacing: pairs up to
/// 2 h_max + skin apart are listed, so a rebuild is needed only after relative displacements
/// of about half a particle spacing (never in the seed problem's compressive wave, strain
/// 0.4 %; the staleness test of NeighbourList::stale checks it exactly whenever the pair
/// geometry is computed, so the skin sets the cost, never the result). Half a spacing, not
/// one: at h = 1.2 dx the reach 2.4 dx + skin then lists 2 pairs per particle instead of 3,
/// and the third (r = 3 dx, outside the support, dW = 0) was a third of the work of every
/// pair loop, for nothing. Dropping those zero terms changes no sum (x + 0 = x) other than the
/// sign of an exact zero.
constexpr double kSkin = 0.5;
/// Monaghan's eta = 0.1 h keeps mu_ij finite for close pairs (Monaghan 1992).
constexpr double kEtaOverH = 0.1;
/// Uniform runs of rebuild_active: the shortest listed, the widest band with a fast loop.
constexpr std::size_t kMinRun = 16;
constexpr std::size_t kMaxUniformWidth = 4;
/// Particles per block of the fused pass (its volumes in an L1 scratch).
constexpr std::size_t kFuseBlock = 256;
/// The widest vectors of the fused pass (doubles): its first block takes up to kMaxLanes - 1
/// particles more.
constexpr std::size_t kMaxLanes = 8;
}  // namespace

// ------------------------------------------------------------------------------------------
// Options

SphOptions SphOptions::read(const Scene& scene, Params& method) {
  SphOptions o;
  Params sp = method.child("sph", "SPH options: kernel, h_over_dx, form, gradient_correction");
  o.kernel = sp.get_choice("kernel", o.kernel, kernels().names(), "smoothing kernel");
  o.h_over_dx = sp.get<double>("h_over_dx", o.h_over_dx,
                                "smoothing length h over the particle spacing dx_b, in (0.5, 4]");
  if (!(o.h_over_dx > 0.5 && o.h_over_dx <= 4.0)) {
    sp.fail("h_over_dx", fmt::format("value {} is outside (0.5, 4]: the kernel support 2h must "
                                     "reach the neighbours at distance dx",
                                     format_number(o.h_over_dx)));
  }
  if (o.h_over_dx > 1.2 && scene.method.discretisation == "sph") {
    // More neighbour pairs per particle than the scene's guard assumed (core/scene.hpp).
    check_memory_fits(scene, method,
                      kBytesPerPointExplicit + kBytesPerPointPerSphH * (o.h_over_dx - 1.2),
                      fmt::format("an SPH run at h_over_dx {}", format_number(o.h_over_dx)));
  }
  const std::string form =
      sp.get_choice("form", "difference", {"difference", "symmetric"},
                    "momentum equation: difference = paper eq. 3, (1/rho_i) sum_j V_j (sigma_j "
                    "- sigma_i) dW_ij; symmetric = sum_j m_j (sigma_i/rho_i^2 + "
                    "sigma_j/rho_j^2) dW_ij (conserves momentum)");
  o.form = form == "symmetric" ? Form::symmetric : Form::difference;
  if (o.form == Form::symmetric) {
    // The symmetric form's pair term m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2) is not zero-order
    // consistent where the density jumps: for uniform stress sigma its sum is sigma/rho_i^2
    // times the smoothed density gradient, a spurious force on the light side of every
    // material interface (the reason multiphase SPH uses volume-based forms, e.g. Hu & Adams
    // 2006, J. Comput. Phys. 213). Measured (fuzzing of 2026-12-17, leapfrog at Courant 0.1 to
    // 0.5): aluminium on steel (density ratio 2.9) stops with status 3 within 64 steps,
    // ratios 1.6-2.0 gain 11-16 % energy with status 0; the difference form (paper eq. 3),
    // zero-order consistent, runs them cleanly up to ratios of about 60. Neighbouring bodies that
    // touch or close in at t = 0 with densities more than 1.25x apart get this warning.
    for (std::size_t b = 0; b + 1 < scene.bodies.size(); ++b) {
      const Body& l = scene.bodies[b];
      const Body& r = scene.bodies[b + 1];
      if (l.to != r.from && !(l.velocity > r.velocity)) continue;  // apart and not closing
      const double rl = scene.material_of(l).density(), rr = scene.material_of(r).density();
      const double ratio = std::max(rl, rr) / std::min(rl, rr);
      if (ratio <= 1.25) continue;
      method.context()->warnings.push_back(fmt::format(
          "{}: form symmetric at the interface of '{}' and '{}' (density ratio {:.3g}): this "
          "form is not consistent across a density jump and was measured unstable at ratios "
          "from about 1.6 (status 3 at 2.9); the difference form (the default) runs such "
          "interfaces",
          sp.where("form"), l.name, r.name, ratio));
    }
  }
  o.gradient_correction = sp.get<bool>(
      "gradient_correction", false,
      "normalise the SPH gradient by sum_j V_j (x_j - x_i) dW_ij (exact for linear fields)");
  if (sp.has("jitter")) {  // a study's disordered particles; absent = a regular lattice
    Params jp = sp.child("jitter", "random disorder of the particle positions (sph/particles.hpp)");
    o.jitter.fraction = jp.get_number("fraction", 0.0, 0.0, 0.45,
                                      "largest displacement over the spacing dx_b (0 to 0.45)");
    const int seed = jp.get<int>("seed", 1, "random generator seed (same seed, same particles)");
    if (seed < 0) jp.fail("seed", "must be a non-negative integer");
    o.jitter.seed = static_cast<std::uint64_t>(seed);
  }

  const Stabilisation& st = scene.method.stabilisation;
  o.viscosity = st.viscosity;
  if (st.viscosity) {
    Params vp = method.child("viscosity", "Monaghan artificial viscosity: alpha, beta");
    o.alpha = vp.get_number("alpha", 1.0, 0.0, kInf, "linear (bulk) coefficient alpha");
    o.beta = vp.get_number("beta", 2.0, 0.0, kInf, "quadratic (von Neumann-Richtmyer) coefficient beta");
  }
  o.fct = st.fct;
  if (st.fct) o.fct_options = limiters::read_fct_options(method);  // shared with fd/, fv
  return o;
}

// ------------------------------------------------------------------------------------------
// Construction

SphDiscretisation::SphDiscretisation(const Scene& scene, const SphOptions& options)
    : options_(options),
      p_(Particles::from_scene(scene, options.h_over_dx, options.jitter)),
      n_(p_.size()),
      bonded_(scene.interfaces == InterfaceKind::bonded),
      kernel_(make_kernel(options.kernel, "method.sph.kernel")) {
  const bool sym = options_.form == SphOptions::Form::symmetric;
  const bool cor = options_.gradient_correction;
  const bool vis = options_.viscosity;
  // The code path is chosen once: no per-pair branching on disabled features.
  static const Evaluator table[2][2][2] = {
      {{&SphDiscretisation::evaluate<false, false, false>,
        &SphDiscretisation::evaluate<false, false, true>},
       {&SphDiscretisation::evaluate<false, true, false>,
        &SphDiscretisation::evaluate<false, true, true>}},
      {{&SphDiscretisation::evaluate<true, false, false>,
        &SphDiscretisation::evaluate<true, false, true>},
       {&SphDiscretisation::evaluate<true, true, false>,
        &SphDiscretisation::evaluate<true, true, true>}}};
  evaluate_ = table[sym][cor][vis];
  evaluate_elastic_ = table[sym][cor][false];
  velocity_scale_ = scene.velocity_scale();
  store_pair_r_ = options_.gradient_correction || options_.viscosity;

  for (auto* a : {&L_, &norm_, &grad_, &grad_v_, &acc_visc_, &vol_, &geometry_x_}) {
    a->assign(n_, 0.0);
  }
  if (sym) sym_.assign(n_, 0.0);
  active_start_.assign(n_ + 1, 0);
  in_first_.assign(n_, 0);
  fused_volumes_.assign(kFuseBlock + kMaxLanes + 2 * kMaxUniformWidth, 0.0);
  std::fill(L_.begin(), L_.end(), 1.0);

  // Neighbour list on the reference positions; capacity for twice the reference pair count.
  support_radius_ = Kernel::support * p_.h_max();
  const double reach = support_radius_ + kSkin * p_.dx_min();
  const auto per_particle = static_cast<std::size_t>(std::ceil(reach / p_.dx_min())) + 1;
  list_.init(n_, reach, 2 * n_ * per_particle);
  list_.build(p_.X);
  active_.reserve(2 * n_ * per_particle);
  for (auto* a : {&active_h_, &active_inv_h_, &pair_r_, &pair_dw_}) {
    a->resize(2 * n_ * per_particle);
  }

  // Ghost sets: outer ends always (free, fixed or velocity-driven); both faces of every
  // separable interface (active while it is open). Bonded interfaces need none.
  auto rule_of = [](const Boundary& b) {
    return b.kind == Boundary::Kind::free ? GhostSet::Rule::free_surface
                                          : GhostSet::Rule::prescribed_velocity;
  };
  const int nb = static_cast<int>(p_.bodies.size());
  ghosts_.reserve(2 * static_cast<std::size_t>(nb));
  ghosts_.emplace_back(GhostSet::Side::left, rule_of(scene.left), p_.bodies.front(), 0, -1,
                       scene.bodies.front().from, scene.left.prescribed_velocity());
  if (!bonded_) {
    for (int k = 0; k + 1 < nb; ++k) {
      ghosts_.emplace_back(GhostSet::Side::right, GhostSet::Rule::free_surface,
                           p_.bodies[static_cast<std::size_t>(k)], k, k);
      ghosts_.emplace_back(GhostSet::Side::left, GhostSet::Rule::free_surface,
                           p_.bodies[static_cast<std::size_t>(k) + 1], k + 1, k);
    }
  }
  ghosts_.emplace_back(GhostSet::Side::right, rule_of(scene.right), p_.bodies.back(), nb - 1, -1,
                       scene.bodies.back().to, scene.right.prescribed_velocity());
  active_ghosts_.reserve(ghosts_.size());
  // Runs are kMinRun long, apart: at most this many, and two more pieces per ghost set.
  uniform_runs_.reserve(n_ / kMinRun + 2 + 2 * ghosts_.size());

  // Contact state from the initial positions.
  if (!bonded_ && nb > 1) {
    contact_.init(p_, p_.X, p_.rho0);
  }
  rebuild_active();

  // Step limits at Courant number 1.
  dt_wave_ = kInf;
  for (const auto& b : p_.bodies) dt_wave_ = std::min(dt_wave_, b.dx / b.c);
  if (options_.viscosity) {
    // S_b over the reference lattice of body b (an interior particle), 1/m.
    for (const auto& b : p_.bodies) {
      double s = 0;
      const double eta2 = kEtaOverH * kEtaOverH * b.h * b.h;
      for (int j = 1; j * b.dx < Kernel::support * b.h; ++j) {
        const double r = j * b.dx;
        s += 2.0 * b.rho0 * b.dx * b.h * r * std::abs(kernel_->dW(r, b.h)) /
             (b.rho0 * (r * r + eta2));
      }
      visc_S_.push_back(s);
    }
  }

  // FCT chains and lumped weights.
  if (options_.fct) {
    fct_weight_v_ = p_.mass;  // momentum sum_i m_i v_i is conserved
    fct_weight_s_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      // reference volume / M: sum_i w_i sigma_i is the total strain (conserved)
      fct_weight_s_[i] = p_.mass[i] / (p_.rho0[i] * p_.modulus[i]);
    }
    if (bonded_) {
      Chain c{0, n_, 0};
      for (const auto& b : p_.bodies) c.c_over_dx = std::max(c.c_over_dx, b.c / b.dx);
      chains_.push_back(c);
    } else {
      for (const auto& b : p_.bodies) chains_.push_back({b.first, b.count, b.c / b.dx});
    }
    // fct_work_ sizes its block scratch on the first correction (limiters/fct.hpp), as the FD
    // solver's does: a few KB, whatever the chain length.
  }
}

void SphDiscretisation::rebuild_active() {
  geometry_valid_ = false;  // new pairs: their geometry is computed at the next evaluation
  active_.clear();
  for (const NeighbourPair& q : list_.pairs()) {
    const int bi = p_.body[q.i], bj = p_.body[q.j];
    // Within a body or a bonded chain always; across separable interfaces only while every
    // interface between the two particles is closed.
    bool on = true;
    if (!bonded_) {
      for (int k = bi; on && k < bj; ++k) on = contact_.closed(static_cast<std::size_t>(k));
    }
    if (on) active_.push_back(q);
  }
  if (active_h_.size() < active_.size()) {  // only after an unusual rebuild
    for (auto* a : {&active_h_, &active_inv_h_, &pair_r_, &pair_dw_}) a->resize(active_.size());
  }
  for (std::size_t k = 0; k < active_.size(); ++k) {
    active_h_[k] = 0.5 * (p_.h[active_[k].i] + p_.h[active_[k].j]);  // m
    active_inv_h_[k] = 1.0 / active_h_[k];                             // 1/m, for dW_batch
  }
  // Offsets of each particle's pairs (the pair loops of evaluate() run particle by particle).
  std::fill(active_start_.begin(), active_start_.end(), 0u);
  for (std::size_t k = 0; k < active_.size(); ++k) {
    if (k > 0 && active_[k].i < active_[k - 1].i)
      throw std::logic_error("sph: neighbour pairs not grouped by their first particle");
    ++active_start_[active_[k].i + 1];
  }
  for (std::size_t i = 0; i < n_; ++i) active_start_[i + 1] += active_start_[i];
  // The pairs of particle i are a band: (i, i + 1), (i, i + 2), ... without gaps (the list's
  // window is contiguous, and an open interface cuts it after its last particle), and the
  // particles k that pair with i (k < i) are in_first_[i] .. i - 1 (the windows' ends never
  // decrease, nor do the interface cuts). evaluate() relies on both (its gather loops find
  // the pairs by index), so they are checked here, once per rebuild.
  for (std::size_t i = 0; i < n_; ++i) in_first_[i] = static_cast<std::uint32_t>(i);
  for (std::size_t k = 0; k < active_.size(); ++k) {
    const std::size_t i = active_[k].i, j = active_[k].j;
    if (j != i + 1 + (k - active_start_[i]))
      throw std::logic_error("sph: the pairs of a particle are not a band (i, i + 1), ...");
    in_first_[j] = std::min(in_first_[j], static_cast<std::uint32_t>(i));
  }
  for (std::size_t i = 0; i < n_; ++i) {
    for (std::size_t k = in_first_[i]; k < i; ++k) {
      if (active_start_[k + 1] - active_start_[k] < i - k)
        throw std::logic_error("sph: the particles paired with a particle are not a band");
    }
  }
  // Uniform runs: particles i whose pairs are exactly (i - B, i) .. (i - 1, i), (i, i + 1) ..
  // (i, i + B), whose B predecessors have B pairs each (so that the pair (i - d, i) is at
  // active_start_[i] - (B - 1) d - 1), and whose list window ends at i + B + 1 < n (the
  // particle the staleness test looks at, at a fixed offset): the interior of a body, all of it
  // but the last B + 1 or so particles before a face. There the gathered pair sums have a fixed
  // shape and vectorise (pair_sums_uniform). Only runs of kMinRun particles or more, of band
  // widths 1 .. 4 (h up to 2 dx), within the capacity reserved at construction (no allocation;
  // a run not listed takes the general loop, which gives the same numbers).
  //
  // A run is cut where the sources of the active ghosts are (the real particles a ghost set
  // mirrors, which get the ghosts' terms after the pair sums): the pieces without such a
  // particle are `fused` (evaluate's fused pass), the others not.
  active_ghosts_.clear();
  for (GhostSet& g : ghosts_) {
    if (g.interface() < 0 || !contact_.closed(static_cast<std::size_t>(g.interface()))) {
      active_ghosts_.push_back(&g);
    }
  }
  max_band_ = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    max_band_ = std::max<std::size_t>(max_band_, active_start_[i + 1] - active_start_[i]);
  }
  uniform_runs_.clear();
  auto push_run = [&](std::size_t begin, std::size_t end, std::size_t width, bool fused) {
    if (uniform_runs_.size() < uniform_runs_.capacity()) {  // else: the general loop
      uniform_runs_.push_back({static_cast<std::uint32_t>(begin),
                               static_cast<std::uint32_t>(end),
                               static_cast<std::uint32_t>(width), fused});
    }
  };
  // The ghost sources in [pos, end): the first one's index, and the end of the contiguous
  // stretch of ghost sources from there (end, end if none).
  auto next_sources = [&](std::size_t pos, std::size_t end) {
    std::size_t lo = end, hi = end;
    for (const GhostSet* g : active_ghosts_) {
      const std::size_t a = std::min(g->source(0), g->source(g->count() - 1));
      const std::size_t b = std::max(g->source(0), g->source(g->count() - 1)) + 1;
      if (b > pos && a < end && std::max(a, pos) < lo) lo = std::max(a, pos), hi = b;
    }
    for (bool grew = lo < end; grew;) {  // merge touching or overlapping source ranges
      grew = false;
      for (const GhostSet* g : active_ghosts_) {
        const std::size_t a = std::min(g->source(0), g->source(g->count() - 1));
        const std::size_t b = std::max(g->source(0), g->source(g->count() - 1)) + 1;
        if (a <= hi && b > hi) hi = b, grew = true;
      }
    }
    return std::pair{lo, std::min(hi, end)};
  };
  std::size_t run_begin = 0, run_width = 0;
  auto close_run = [&](std::size_t end) {
    if (!(uniform_runs_on_ && run_width >= 1 && run_width <= kMaxUniformWidth &&
          end - run_begin >= kMinRun)) {
      return;
    }
    for (std::size_t pos = run_begin; pos < end;) {
      const auto [lo, hi] = next_sources(pos, end);
      if (lo > pos) push_run(pos, lo, run_width, true);
      if (lo < end) push_run(lo, hi, run_width, false);
      pos = hi;
    }
  };
  const std::span<const std::uint32_t> ends = list_.window_ends();
  for (std::size_t i = 0; i < n_; ++i) {
    const std::size_t b = active_start_[i + 1] - active_start_[i];
    bool uniform = b > 0 && i - in_first_[i] == b && ends[i] == i + b + 1 && i + b + 1 < n_;
    for (std::size_t d = 1; uniform && d <= b; ++d) {
      uniform = active_start_[i - d + 1] - active_start_[i - d] == b;
    }
    const std::size_t width = uniform ? b : 0;
    if (width != run_width) {
      close_run(i);
      run_begin = i;
      run_width = width;
    }
  }
  close_run(n_);
  // Per run: is 1/h one value over its pairs, are M and rho0 one value over its particles?
  // (Within a body of one material and spacing, yes: the geometry then reads 16 B and the
  // fused pass 16 B per particle less at h = 1.2 dx; the same numbers either way. The masses
  // rho0 (hi - lo) of the Voronoi cells differ in their last bits: read per particle.)
  const auto same = [](const std::vector<double>& a, std::size_t lo, std::size_t hi) {
    return std::all_of(a.begin() + static_cast<std::ptrdiff_t>(lo),
                       a.begin() + static_cast<std::ptrdiff_t>(hi),
                       [v = a[lo]](double x) { return x == v; });
  };
  for (UniformRun& run : uniform_runs_) {
    run.same_h = same(active_inv_h_, active_start_[run.begin], active_start_[run.end]);
    run.same_material = same(p_.modulus, run.begin, run.end) && same(p_.rho0, run.begin, run.end);
  }
}

std::size_t SphDiscretisation::fused_particle_count() const {
  std::size_t count = 0;
  for (const UniformRun& run : uniform_runs_) count += run.fused ? run.end - run.begin : 0;
  return count;
}

void SphDiscretisation::set_uniform_runs(bool on) {
  uniform_runs_on_ = on;
  rebuild_active();  // the runs (and the pair geometry, recomputed at the next evaluation)
}

std::vector<FieldRange> SphDiscretisation::fields() const {
  return {{"position", 0, n_}, {"velocity", n_, n_}, {"stress", 2 * n_, n_}, {"density", 3 * n_, n_}};
}

std::vector<FieldRange> SphDiscretisation::post_step_reads_old() const {
  if (!options_.fct) return {};
  return fields_named({"velocity", "stress"});
}

void SphDiscretisation::initial_state(std::span<double> y) const {
  for (std::size_t i = 0; i < n_; ++i) {
    y[i] = p_.X[i];
    y[n_ + i] = p_.bodies[static_cast<std::size_t>(p_.body[i])].velocity;
    y[2 * n_ + i] = 0.0;
    y[3 * n_ + i] = p_.rho0[i];
  }
}

// ------------------------------------------------------------------------------------------
// The SPH operator. Pair convention: i < j, so x_i < x_j, r = x_j - x_i > 0, and with
// w = dW/dr(r, h_ij) <= 0 the kernel gradients are G_ij = dW/dx_i = -w and G_ji = +w. For a
// ghost g of a face, G_ig = w sign(x_i - x_g).
//
// The loops over all particles are free functions with __restrict parameters: as lambdas over
// the operator's members GCC could not prove that their stores leave the captured pointers
// alone, and ran them scalar (the derivative pass, 2 divisions per particle, was a fifth of
// the right-hand side at N = 1e5, measured with perf). Those that vectorise (the volumes, the
// pair sums of uniform runs and their fused pass, the derivatives; the runs' geometry is the
// kernel's, Kernel::uniform_geometry) are compiled for the x86-64 baseline and for AVX2
// (4-wide, divisions too), chosen at run time (core/simd.hpp: the same rounding on every
// variant, bitwise the same numbers; tests/test_sph.cpp compares them).
// Memory: in_first_, grad_v_ and the runs add about 13 B per particle (BM_MemorySph 639 ->
// 652 B per particle at N = 1e6); the symmetric form's sym_ 8 B more.

namespace {

/// The loops below run in AVX2 where the CPU has it (core/simd.hpp), and no wider: in
/// AVX-512 the fused pass measured slower at N >= 1e5 on the Zen 5 of 2026-12-17 (BM_SphRhs
/// 3.2 -> 4.5-5.3 ns per particle at 1e5; also with every array on a 64-byte line, so not
/// for split loads: studies/bench/notes.md), faster only at 1e3 (3.2 -> 2.5-3.0). The fused
/// pass and the pair sums in explicit vectors (bands 1, 2) are the exception:
/// kFusedWideMaxParticles.
constexpr simd::Isa kSphIsa = simd::Isa::avx2;
/// The loops in explicit vectors of bands B = 1, 2 (the fused pass fused_uniform_vec_body,
/// pair_sums_uniform_vec_body, correction_sums_vec_body) run in AVX-512 where the CPU has it
/// for operators of up to this many particles, above in AVX2. Measured for the fused pass
/// (the other two follow the same rule, not timed apart) on the Zen 5 of 2026-12-17, the
/// two widths alternating within one process
/// (BM_SphRhs, bar, h = 1.2 dx; ratio of AVX-512 to AVX2, median of 30 block pairs): 0.82 /
/// 0.79 / 0.81 / 0.80 / 0.83 / 0.87 at N = 5e3 / 1e4 / 2e4 / 3e4 / 5e4 / 7e4, 1.07 at 1e5 and
/// 1.17 at 1e6 (in another phase of the shared host 0.96 and 0.93: from memory the two are
/// close, and which wins moves with the host). Both widths give the same bits.
constexpr std::size_t kFusedWideMaxParticles = 65536;

/// One pass over particles [i0, i1): the staleness test of NeighbourList::stale on the same
/// numbers (when kCheck: is some i's first particle past its window, ends[i] < n, closer than
/// radius?), the copy gx of the positions, and the pair distances r = x_j - x_i, the pairs of
/// i being j = i + 1, i + 2, ... at start[i] ... The test is branch-free (an OR over the
/// particles; x[n - 1] stands in for the missing particle of ends[i] = n, its test masked).
template <bool kCheck>
int geometry_general(std::size_t i0, std::size_t i1, std::size_t n, const double* __restrict x,
                     const std::uint32_t* __restrict ends, double radius,
                     const std::uint32_t* __restrict start, double* __restrict gx,
                     double* __restrict r) {
  int stale = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    const double xi = x[i];
    if constexpr (kCheck) {
      const std::size_t e = ends[i];
      stale |= static_cast<int>(e < n) & static_cast<int>(x[e < n ? e : n - 1] - xi < radius);
    }
    gx[i] = xi;
    std::size_t j = i + 1;
    for (std::size_t q = start[i]; q < start[i + 1]; ++q, ++j) r[q] = x[j] - xi;
  }
  (void)n, (void)ends, (void)radius;
  return stale;
}
/// V_i = m_i / rho_i (m).
[[gnu::always_inline]] inline void volumes_body(std::size_t n, const double* __restrict m,
                                                const double* __restrict rho,
                                                double* __restrict vol) {
  for (std::size_t i = 0; i < n; ++i) vol[i] = m[i] / rho[i];
}
void volumes(std::size_t n, const double* m, const double* rho, double* vol) {
  simd::dispatch<kSphIsa>([&]() FCTLAB_SIMD_INLINE { volumes_body(n, m, rho, vol); });
}

/// Inputs and outputs of the pair sums (pointers into the operator's arrays).
struct PairSums {
  std::size_t n = 0;
  const std::uint32_t* start = nullptr;  // active_start_
  const std::uint32_t* first = nullptr;  // in_first_
  const double *r = nullptr, *w = nullptr, *h = nullptr;  // per pair: r, dW/dr, h_ij
  const double *vol = nullptr, *s = nullptr, *v = nullptr, *rho = nullptr, *m = nullptr,
               *c = nullptr, *sr2 = nullptr, *L = nullptr;  // per particle
  double alpha = 0, beta = 0;
  double *grad = nullptr, *grad_v = nullptr, *acc_visc = nullptr;
};

/// The pair sums of the kick (grad: sum_j V_j (sigma_j - sigma_i) G_ij in the difference form,
/// the symmetric form's acceleration; acc_visc: the viscous acceleration) and of the drift
/// (grad_v: sum_j V_j (v_j - v_i) G_ij), gathered particle by particle: the sum of particle i
/// takes the terms of its pairs (k, i), k = first[i] .. i - 1 (pair index start[k] + i - k - 1),
/// then those of its own pairs (i, j), j = i + 1 .. (pair index start[i] + j - i - 1), in a
/// register, stored once. That is the order in which the former scatter loops (over the pairs,
/// adding each pair's term to both ends, from zero-filled arrays) gave every sum its terms,
/// and a pair's term is the same expression of the same numbers at both ends, so every sum is
/// bitwise what it was; but no sum goes through memory between its terms (the scatter's
/// store-to-load chains, and the zero fill before each loop, are gone). With kKick and kDrift
/// both (the full right-hand side) one loop serves both: w, V_j and the indices are loaded once.
/// (Viscous kick: Pi_ij is computed at both ends, two divisions more per pair; still faster
/// than the scatter, flyer scene at N = 1e5 with viscosity 14.3 -> 12.0 ns per particle per
/// right-hand side. Keeping each pair's term for its second end gained under 2 %, within the
/// noise, for 8 B per pair: not done.)
/// Returns max |mu_ij| of the pairs (viscous kick), else 0.
template <bool kSymmetric, bool kCorrected, bool kViscous, bool kKick, bool kDrift>
double pair_sums_body(std::size_t i0, std::size_t i1, const std::uint32_t* __restrict start,
                      const std::uint32_t* __restrict first, const double* __restrict pr,
                      const double* __restrict pw, const double* __restrict ph,
                      const double* __restrict vol, const double* __restrict sp,
                      const double* __restrict vp, const double* __restrict rh,
                      const double* __restrict mp, const double* __restrict cp,
                      const double* __restrict sr2, const double* __restrict L, double alpha,
                      double beta, double* __restrict gr, double* __restrict gv,
                      double* __restrict av) {
  auto Lof = [L](std::size_t i) {
    if constexpr (kCorrected) {
      return L[i];
    } else {
      (void)L, (void)i;
      return 1.0;
    }
  };
  // Monaghan's Pi_ab of pair (a, b), a < b, pair index q, when the pair approaches
  // (v_ab x_ab < 0; false otherwise): both ends' terms use this one expression.
  auto viscous_Pi = [&](std::size_t a, std::size_t b, std::size_t q, double& Pi, double& mu) {
    const double r = pr[q];
    const double vx = -(vp[a] - vp[b]) * r;  // v_ab x_ab, x_ab = x_a - x_b = -r
    if (!(vx < 0)) return false;
    const double h = ph[q];
    mu = h * vx / (r * r + kEtaOverH * kEtaOverH * h * h);  // m/s
    const double cbar = 0.5 * (cp[a] + cp[b]);
    Pi = (-alpha * cbar * mu + beta * mu * mu) / (0.5 * (rh[a] + rh[b]));
    return true;
  };
  (void)pr, (void)ph, (void)cp, (void)sr2, (void)alpha, (void)beta, (void)viscous_Pi;
  double mu_max = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    double gi = 0.0, ai = 0.0, di = 0.0;
    // pairs (k, i), k < i: i is the second particle (G_ik = +w)
    for (std::size_t k = first[i]; k < i; ++k) {
      const std::size_t q = start[k] + (i - k - 1);
      const double w = pw[q];
      if constexpr (kKick) {
        if constexpr (kSymmetric) {
          const double f = -(sr2[k] + sr2[i]) * w * 0.5 * (Lof(k) + Lof(i));
          gi -= mp[k] * f;  // antisymmetric pair force: -m_k f on the second particle
        } else {
          const double d = -(sp[i] - sp[k]) * w;  // paper eqs. 1, 3: both ends get this d
          gi += vol[k] * d;
        }
        if constexpr (kViscous) {
          double Pi = 0, mu = 0;
          if (viscous_Pi(k, i, q, Pi, mu)) ai -= mp[k] * Pi * w;  // -m_k Pi G_ik
        }
      }
      if constexpr (kDrift) {
        const double d = -(vp[i] - vp[k]) * w;  // paper eq. 1
        di += vol[k] * d;
      }
    }
    // pairs (i, j), j > i: G_ij = -w
    std::size_t j = i + 1;
    for (std::size_t q = start[i]; q < start[i + 1]; ++q, ++j) {
      const double w = pw[q];
      if constexpr (kKick) {
        if constexpr (kSymmetric) {
          // sum_j m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2) L_ij G_ij, G_ij = -w, G_ji = w
          const double f = -(sr2[i] + sr2[j]) * w * 0.5 * (Lof(i) + Lof(j));
          gi += mp[j] * f;
        } else {
          // paper eqs. 1, 3: sum_j V_j (sigma_j - sigma_i) G_ij; both ends get +(s_j - s_i)(-w)
          const double d = -(sp[j] - sp[i]) * w;
          gi += vol[j] * d;
        }
        if constexpr (kViscous) {
          double Pi = 0, mu = 0;
          if (viscous_Pi(i, j, q, Pi, mu)) {
            ai += mp[j] * Pi * w;  // -m_j Pi G_ij
            mu_max = std::max(mu_max, -mu);
          }
        }
      }
      if constexpr (kDrift) {
        const double d = -(vp[j] - vp[i]) * w;  // paper eq. 1
        di += vol[j] * d;
      }
    }
    if constexpr (kKick) {
      gr[i] = gi;
      if constexpr (kViscous) av[i] = ai;
    }
    if constexpr (kDrift) gv[i] = di;
    (void)gi, (void)ai, (void)di;
  }
  (void)gr, (void)gv, (void)av;
  return mu_max;
}

/// The two sums of particle i on a uniform run of band width B, pairs of i from pair index S =
/// start[i]; the volume of particle k is vol[k - shift] (shift: the offset of a block scratch).
/// The per-particle helpers take plain pointers: inlined into loops whose parameters are
/// __restrict, their accesses then belong to those; with __restrict of their own, GCC 12 saw
/// two unrelated sets of restricted pointers and no longer vectorised the fused loop.
template <std::size_t B, bool kKick, bool kDrift>
[[gnu::always_inline]] inline void uniform_sums_at(std::size_t i, std::size_t S,
                                                   const double* pw,
                                                   const double* vol,
                                                   std::size_t shift,
                                                   const double* sp,
                                                   const double* vp, double& gi,
                                                   double& di) {
  gi = 0.0, di = 0.0;
#pragma GCC unroll 4
  for (std::size_t d = B; d >= 1; --d) {  // pairs (k, i), k = i - d ascending
    const std::size_t k = i - d;
    const double w = pw[S - (B - 1) * d - 1];
    if constexpr (kKick) gi += vol[k - shift] * (-(sp[i] - sp[k]) * w);  // paper eqs. 1, 3
    if constexpr (kDrift) di += vol[k - shift] * (-(vp[i] - vp[k]) * w);  // paper eq. 1
  }
#pragma GCC unroll 4
  for (std::size_t d = 1; d <= B; ++d) {  // pairs (i, j), j = i + d
    const std::size_t j = i + d;
    const double w = pw[S + d - 1];
    if constexpr (kKick) gi += vol[j - shift] * (-(sp[j] - sp[i]) * w);
    if constexpr (kDrift) di += vol[j - shift] * (-(vp[j] - vp[i]) * w);
  }
  (void)sp, (void)vp;
}

/// The difference form's pair sums (no viscosity) on a uniform run [i0, i1) of band width B
/// (rebuild_active): the terms and their order of pair_sums_body, at fixed offsets, so that
/// the loop over i vectorises (the pair (i - d, i) at start[i] - (B - 1) d - 1, (i, i + d) at
/// start[i] + d - 1, start[i] = start[i0] + B (i - i0)). BM_SphRhs (bar, h = 1.2 dx, B = 2),
/// min of 5, back to back on the bench machine, N = 1e5: the whole right-hand side took
/// 12.9-15 ns per particle with the former scatter loops, about 13 with the general gather
/// loop alone, 7.6-8.1 with this loop, 4.6-5.9 with update_geometry by runs as well.
template <std::size_t B, bool kKick, bool kDrift>
[[gnu::always_inline]] inline void pair_sums_uniform_body(
    std::size_t i0, std::size_t i1, std::size_t s0, const double* __restrict pw,
    const double* __restrict vol, const double* __restrict sp, const double* __restrict vp,
    double* __restrict gr, double* __restrict gv) {
  for (std::size_t i = i0; i < i1; ++i) {
    double gi, di;
    uniform_sums_at<B, kKick, kDrift>(i, s0 + B * (i - i0), pw, vol, 0, sp, vp, gi, di);
    if constexpr (kKick) gr[i] = gi;
    if constexpr (kDrift) gv[i] = di;
    (void)gi, (void)di;
  }
  (void)gr, (void)gv;
}

/// Inputs and outputs of the derivative pass (over particle ranges: derivatives(d, i0, i1)).
struct Derivatives {
  const double *grad = nullptr, *grad_v = nullptr, *acc_visc = nullptr, *L = nullptr;
  const double *v = nullptr, *rho = nullptr, *M = nullptr, *rho0 = nullptr;
  double *dx = nullptr, *dv = nullptr, *ds = nullptr, *drho = nullptr;
};

/// The derivatives from the pair sums (with the ghosts' terms), one pass over the particles:
///   kick   dv/dt = L grad / rho (difference form, paper eq. 3) or grad (symmetric), + the
///          viscous acceleration;
///   drift  dx/dt = v, dsigma/dt = M (rho0/rho) dv/dx, drho/dt = -rho dv/dx, dv/dx = L grad_v.
/// Mi and r0i are particle i's modulus (Pa) and reference density (kg/m^3).
template <bool kSymmetric, bool kCorrected, bool kViscous, bool kKick, bool kDrift>
[[gnu::always_inline]] inline void derivatives_at(
    std::size_t i, double gri, double gvi, const double* av,
    const double* L, const double* vp, const double* rh,
    double Mi, double r0i, double* dx,
    double* dv, double* ds, double* dr) {
  const double Li = kCorrected ? L[i] : 1.0;
  // 1 / rho_i (m^3/kg), one division for both uses (two were an eighth of the right-hand
  // side at N = 1e3 on a Zen 1, perf).
  const double inv_rho = (kKick && !kSymmetric) || kDrift ? 1.0 / rh[i] : 0.0;
  if constexpr (kKick) {
    double acc = kSymmetric ? gri : Li * gri * inv_rho;  // m/s^2
    if constexpr (kViscous) acc += av[i];
    dv[i] = acc;
  }
  if constexpr (kDrift) {
    const double dvdx = Li * gvi;              // 1/s
    dx[i] = vp[i];                             // m/s
    ds[i] = Mi * (r0i * inv_rho) * dvdx;       // Pa/s
    dr[i] = -rh[i] * dvdx;                     // kg/(m^3 s)
  }
  (void)gri, (void)gvi, (void)av, (void)L, (void)vp, (void)Mi, (void)r0i;
  (void)dx, (void)dv, (void)ds, (void)dr;
}
/// Particles [i0, i1).
template <bool kSymmetric, bool kCorrected, bool kViscous, bool kKick, bool kDrift>
[[gnu::always_inline]] inline void derivatives_body(
    std::size_t i0, std::size_t i1, const double* __restrict gr, const double* __restrict gv,
    const double* __restrict av, const double* __restrict L, const double* __restrict vp,
    const double* __restrict rh, const double* __restrict M, const double* __restrict r0,
    double* __restrict dx, double* __restrict dv, double* __restrict ds,
    double* __restrict dr) {
  for (std::size_t i = i0; i < i1; ++i) {
    derivatives_at<kSymmetric, kCorrected, kViscous, kKick, kDrift>(
        i, kKick ? gr[i] : 0.0, kDrift ? gv[i] : 0.0, av, L, vp, rh, kDrift ? M[i] : 0.0,
        kDrift ? r0[i] : 0.0, dx, dv, ds, dr);
  }
}
template <bool kSymmetric, bool kCorrected, bool kViscous, bool kKick, bool kDrift>
void derivatives(const Derivatives& d, std::size_t i0, std::size_t i1) {
  simd::dispatch<kSphIsa>([&]() FCTLAB_SIMD_INLINE {
    derivatives_body<kSymmetric, kCorrected, kViscous, kKick, kDrift>(
        i0, i1, d.grad, d.grad_v, d.acc_visc, d.L, d.v, d.rho, d.M, d.rho0, d.dx, d.dv, d.ds,
        d.drho);
  });
}

/// The fused pass of a uniform run [i0, i1) of band width B whose particles are no ghost's
/// source (rebuild_active), difference form without viscosity or correction: by blocks of
/// kFuseBlock particles, the volumes V_k = m_k / rho_k of the block and its B neighbours on
/// either side into an L1 scratch, then per particle its two pair sums (uniform_sums_at) and
/// its derivatives (derivatives_at) from registers. The same expressions in the same order as
/// the three passes volumes, pair_sums_uniform and derivatives: bitwise the same numbers
/// (tests/test_sph.cpp compares them), without V, grad and grad_v going through memory (at
/// N = 1e5 the arrays of those passes outgrow the 8 MiB L3 of the Zen 1 bench machine).
/// kSame (UniformRun::same_material): M and rho0 are read once, as M[i0] and r0[i0], the
/// values they have at every particle of the run (the same numbers). Bands B >= 3 (h above
/// about 1.25 dx); B = 1, 2 take fused_uniform_vec_body, the same numbers in fewer operations.
template <std::size_t B, bool kKick, bool kDrift, bool kSame>
[[gnu::always_inline]] inline void fused_uniform_body(
    std::size_t i0, std::size_t i1, std::size_t s0, const double* __restrict pw,
    const double* __restrict m, const double* __restrict rh, const double* __restrict sp,
    const double* __restrict vp, const double* __restrict M, const double* __restrict r0,
    double* __restrict dx, double* __restrict dv, double* __restrict ds, double* __restrict dr,
    double* __restrict scratch) {
  const double M0 = M[i0], r00 = r0[i0];  // Pa, kg/m^3 (kSame)
  for (std::size_t b0 = i0; b0 < i1; b0 += kFuseBlock) {
    const std::size_t b1 = std::min(b0 + kFuseBlock, i1), shift = b0 - B;
    for (std::size_t k = shift; k < b1 + B; ++k) scratch[k - shift] = m[k] / rh[k];  // m
    for (std::size_t i = b0; i < b1; ++i) {
      double gi, di;
      uniform_sums_at<B, kKick, kDrift>(i, s0 + B * (i - i0), pw, scratch, shift, sp, vp, gi,
                                        di);
      derivatives_at<false, false, false, kKick, kDrift>(
          i, gi, di, nullptr, nullptr, vp, rh, kSame ? M0 : M[i], kSame ? r00 : r0[i], dx, dv,
          ds, dr);
    }
  }
  (void)M0, (void)r00;
}
// Explicit vectors (core/simd_vec.hpp) for the pair sums of bands 1 and 2 below.
using simd::kLanesOf;
using simd::vbroadcast;
using simd::vload;
using simd::vstore;
/// The lanes of the particles c before those of cur, from prev (the vector before cur).
template <int c, class V>
[[gnu::always_inline]] inline V lanes_before(V prev, V cur) {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return __builtin_shufflevector(prev, cur, (kLanesOf<V> - c + static_cast<int>(I))...);
  }(std::make_index_sequence<kLanesOf<V>>{});
}
/// The even and the odd entries of the 2 kW values a, b (in this order): for band 2, the
/// pairs (i, i + 1) and (i, i + 2) of kW particles, which lie interleaved.
template <class V>
[[gnu::always_inline]] inline void deinterleave(V a, V b, V& even, V& odd) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    even = __builtin_shufflevector(a, b, (2 * static_cast<int>(I))...);
    odd = __builtin_shufflevector(a, b, (2 * static_cast<int>(I) + 1)...);
  }(std::make_index_sequence<kLanesOf<V>>{});
}
/// The pair values q[S + B l + d - 1] of the pairs (i + l, i + l + d) of a vector of
/// particles i .. i + kW - 1 whose first pair is at S, for d = 1 .. B (B = 1, 2): out[d - 1].
template <std::size_t B, class V>
[[gnu::always_inline]] inline void pair_vectors(const double* q, std::size_t S, V (&out)[B]) {
  if constexpr (B == 1) {
    out[0] = vload<V>(q + S);
  } else {
    deinterleave(vload<V>(q + S), vload<V>(q + S + kLanesOf<V>), out[0], out[1]);
  }
}

/// The difference form's pair sums grad_i = sum_j V_j (sigma_j - sigma_i) G_ij and grad_v_i =
/// sum_j V_j (v_j - v_i) G_ij (paper eqs. 1, 3) over a uniform run of band B = 1, 2, vector
/// by vector of kW particles (V), the numbers of uniform_sums_at bit for bit: a pair's term
/// D = -(x_j - x_i) dW_ij (x = sigma or v) is the same expression of the same numbers at its
/// two ends, so it is formed once, for the pairs (i, i + d) of the vector's particles, and the
/// particle i + d takes it from the lanes d before (lanes_before, with the previous vector's
/// terms carried here) instead of forming it again; dW is loaded once per pair (pair_vectors)
/// where the scalar form gathers it at both ends. Each sum takes its terms in the scalar order
/// (0 + the pairs (k, i), k = i - B .. i - 1, then (i, j), j = i + 1 .. i + B).
/// Terms: D is formed as (x_i - x_j) dW, without the negation (one vector operation less per
/// field and band, and one step less on the way to the sum). The two differ only where
/// x_i = x_j, in the sign of a zero D (and of a zero product V_j D), and every sum starts
/// from +0: +0 + (+-0) = +0 and s + (+-0) = s for s != 0, so every sum, and every derivative,
/// is bitwise what the scalar form gives (for finite states; a NaN sum may differ in its sign
/// bit, and a NaN state stops the run in either case). In one process, the two forms in
/// alternating blocks (BM_SphRhs, 30 pairs, median ratio, Zen 5, 2026-12-18): 0.99 / 0.99 /
/// 0.96 / 1.01 at N = 1e3 / 1e4 / 1e5 / 1e6.
template <class V, std::size_t B, bool kKick, bool kDrift>
struct DifferenceSums {
  static constexpr std::size_t W = kLanesOf<V>;
  static_assert((B == 1 || B == 2) && W >= B);
  V Ps[B], Pv[B];  // the terms of the pairs (k, k + d) of the vector before
  /// Before the vector of particles ia .. ia + kW - 1 of the run from i0 (first pair at s0):
  /// the terms of particles ia - B .. ia - 1 (pairs at fixed offsets, as in uniform_sums_at;
  /// particles from i0 - B on have them), zero in the other lanes (never read: a term is read
  /// at most B lanes back).
  [[gnu::always_inline]] DifferenceSums(std::size_t i0, std::size_t ia, std::size_t s0,
                                        const double* pw, const double* sp, const double* vp) {
    for (std::size_t d = 1; d <= B; ++d) Ps[d - 1] = V{}, Pv[d - 1] = V{};
    for (std::size_t l = W - B; l < W; ++l) {
      const std::size_t k = ia - (W - l);
      for (std::size_t d = 1; d <= B; ++d) {
        const double w = pw[s0 + B * (k - i0) + d - 1];  // k < i0 too: unsigned, wraps exactly
        Ps[d - 1][l] = (sp[k] - sp[k + d]) * w;  // paper eqs. 1, 3 (Terms, above)
        Pv[d - 1][l] = (vp[k] - vp[k + d]) * w;  // paper eq. 1
      }
    }
  }
  /// The sums g (kKick) and e (kDrift) of particles i .. i + kW - 1, whose first pair is at S,
  /// V_k = vol[k - lo]; then the vector before the next one is this one.
  [[gnu::always_inline]] void next(std::size_t i, std::size_t S, const double* pw,
                                   const double* sp, const double* vp, const double* vol,
                                   std::size_t lo, V& g, V& e) {
    V w[B];  // dW of the pairs (i, i + d)
    pair_vectors<B>(pw, S, w);
    V Ds[B], Dv[B];
    const V si = vload<V>(sp + i), vi = vload<V>(vp + i);
    for (std::size_t d = 1; d <= B; ++d) {
      // -(x_j - x_i) dW as (x_i - x_j) dW (Terms, above)
      if constexpr (kKick) Ds[d - 1] = (si - vload<V>(sp + i + d)) * w[d - 1];  // eqs. 1, 3
      if constexpr (kDrift) Dv[d - 1] = (vi - vload<V>(vp + i + d)) * w[d - 1];  // eq. 1
    }
    g = V{}, e = V{};  // 0 + terms, as in uniform_sums_at
    if constexpr (B == 2) {
      const V vk = vload<V>(vol + (i - 2 - lo));  // V_k, k = i - 2
      if constexpr (kKick) g = g + vk * lanes_before<2>(Ps[1], Ds[1]);
      if constexpr (kDrift) e = e + vk * lanes_before<2>(Pv[1], Dv[1]);
    }
    {
      const V vk = vload<V>(vol + (i - 1 - lo));
      if constexpr (kKick) g = g + vk * lanes_before<1>(Ps[0], Ds[0]);
      if constexpr (kDrift) e = e + vk * lanes_before<1>(Pv[0], Dv[0]);
    }
    for (std::size_t d = 1; d <= B; ++d) {
      const V vj = vload<V>(vol + (i + d - lo));
      if constexpr (kKick) g = g + vj * Ds[d - 1];
      if constexpr (kDrift) e = e + vj * Dv[d - 1];
    }
    for (std::size_t d = 0; d < B; ++d) {
      if constexpr (kKick) Ps[d] = Ds[d];
      if constexpr (kDrift) Pv[d] = Dv[d];
    }
  }
};

/// Where a loop over [i0, i1) in vectors of kW starts so that out + i lies on a kW-double
/// boundary (no split stores; the particles before it one by one).
template <int kW>
[[gnu::always_inline]] inline std::size_t aligned_start(std::size_t i0, std::size_t i1,
                                                        const double* out) {
  const auto off = (reinterpret_cast<std::uintptr_t>(out + i0) / sizeof(double)) % kW;
  return std::min(i1, i0 + (kW - off) % kW);
}

/// fused_uniform_body for bands B = 1, 2 in explicit vectors of kW lanes (kW >= B), the same
/// numbers bit for bit: the pair sums by DifferenceSums, then the derivatives of
/// derivatives_at on the vector; from the first particle whose outputs (dx + i, and the
/// state's fields when n is a multiple of kW) lie on a vector boundary, the particles before
/// and the run's last ones (fewer than a vector) one by one.
template <int kW, std::size_t B, bool kKick, bool kDrift, bool kSame>
[[gnu::always_inline]] inline void fused_uniform_vec_body(
    std::size_t i0, std::size_t i1, std::size_t s0, const double* __restrict pw,
    const double* __restrict m, const double* __restrict rh, const double* __restrict sp,
    const double* __restrict vp, const double* __restrict M, const double* __restrict r0,
    double* __restrict dx, double* __restrict dv, double* __restrict ds, double* __restrict dr,
    double* __restrict scratch) {
  static_assert(kFuseBlock % kW == 0);
  using V = typename simd::Vec<kW>::d;
  constexpr std::size_t W = kW;
  const double M0 = M[i0], r00 = r0[i0];  // Pa, kg/m^3 (kSame)
  const auto one = [&](std::size_t i, std::size_t lo) FCTLAB_SIMD_INLINE {  // scalar form
    double gi, di;
    uniform_sums_at<B, kKick, kDrift>(i, s0 + B * (i - i0), pw, scratch, lo, sp, vp, gi, di);
    derivatives_at<false, false, false, kKick, kDrift>(i, gi, di, nullptr, nullptr, vp, rh,
                                                       kSame ? M0 : M[i], kSame ? r00 : r0[i],
                                                       dx, dv, ds, dr);
  };
  const std::size_t ia = aligned_start<kW>(i0, i1, dx);
  const std::size_t iv = ia + (i1 - ia) / W * W;  // vectors in [ia, iv)
  DifferenceSums<V, B, kKick, kDrift> sums(i0, ia, s0, pw, sp, vp);
  // Blocks of kFuseBlock particles from ia (the first block also takes [i0, ia)), their
  // volumes V_k = m_k / rho_k in the scratch, k from the block's first particle - B.
  for (std::size_t b0 = i0; b0 < i1;) {
    const std::size_t b1 = std::min((b0 == i0 ? ia : b0) + kFuseBlock, i1), lo = b0 - B;
    for (std::size_t k = lo; k < b1 + B; ++k) scratch[k - lo] = m[k] / rh[k];  // m
    std::size_t i = b0;
    for (; i < std::min(b1, ia); ++i) one(i, lo);
    for (; i < std::min(b1, iv); i += W) {
      V g, e;
      sums.next(i, s0 + B * (i - i0), pw, sp, vp, scratch, lo, g, e);
      // derivatives_at (difference form, L = 1): one 1/rho for both uses
      const V rhi = vload<V>(rh + i);
      const V inv_rho = vbroadcast<V>(1.0) / rhi;                   // m^3/kg
      if constexpr (kKick) vstore<V>(dv + i, g * inv_rho);  // m/s^2, paper eq. 3
      if constexpr (kDrift) {
        vstore<V>(dx + i, vload<V>(vp + i));  // m/s
        const V Mi = kSame ? vbroadcast<V>(M0) : vload<V>(M + i);
        const V r0i = kSame ? vbroadcast<V>(r00) : vload<V>(r0 + i);
        vstore<V>(ds + i, Mi * (r0i * inv_rho) * e);  // Pa/s
        vstore<V>(dr + i, -rhi * e);                  // kg/(m^3 s)
      }
      (void)g, (void)e;
    }
    for (; i < b1; ++i) one(i, lo);
    b0 = b1;
  }
  (void)M0, (void)r00;
}

/// pair_sums_uniform_body for bands B = 1, 2 in explicit vectors of kW lanes (the corrected
/// difference form, and runs among ghost sources): the sums of DifferenceSums, stored.
template <int kW, std::size_t B, bool kKick, bool kDrift>
[[gnu::always_inline]] inline void pair_sums_uniform_vec_body(
    std::size_t i0, std::size_t i1, std::size_t s0, const double* __restrict pw,
    const double* __restrict vol, const double* __restrict sp, const double* __restrict vp,
    double* __restrict gr, double* __restrict gv) {
  using V = typename simd::Vec<kW>::d;
  constexpr std::size_t W = kW;
  const auto one = [&](std::size_t i) FCTLAB_SIMD_INLINE {  // scalar form
    double gi, di;
    uniform_sums_at<B, kKick, kDrift>(i, s0 + B * (i - i0), pw, vol, 0, sp, vp, gi, di);
    if constexpr (kKick) gr[i] = gi;
    if constexpr (kDrift) gv[i] = di;
    (void)gi, (void)di;
  };
  const std::size_t ia = aligned_start<kW>(i0, i1, kKick ? gr : gv);
  const std::size_t iv = ia + (i1 - ia) / W * W;
  DifferenceSums<V, B, kKick, kDrift> sums(i0, ia, s0, pw, sp, vp);
  std::size_t i = i0;
  for (; i < ia; ++i) one(i);
  for (; i < iv; i += W) {
    V g, e;
    sums.next(i, s0 + B * (i - i0), pw, sp, vp, vol, 0, g, e);
    if constexpr (kKick) vstore<V>(gr + i, g);
    if constexpr (kDrift) vstore<V>(gv + i, e);
    (void)g, (void)e;
  }
  for (; i < i1; ++i) one(i);
}

/// The gradient correction's sums n_i = sum_j V_j (x_j - x_i) G_ij = sum_j V_j (-r_ij dW_ij)
/// (evaluate, step 2) over a uniform run [i0, i1) of band B = 1, 2 in vectors of kW lanes, the
/// same numbers bit for bit: as in fused_uniform_vec_body, each pair's term -r dW (the same
/// number at its two ends) is formed once and read by the pair's second particle from the
/// lanes before, and each sum takes its terms in the general loop's order (0 + the pairs
/// (k, i), k = i - B .. i - 1, then (i, j), j = i + 1 .. i + B).
template <int kW, std::size_t B>
[[gnu::always_inline]] inline void correction_sums_vec_body(
    std::size_t i0, std::size_t i1, std::size_t s0, const double* __restrict pr,
    const double* __restrict pw, const double* __restrict vol, double* __restrict nm) {
  static_assert((B == 1 || B == 2) && kW >= static_cast<int>(B));
  using V = typename simd::Vec<kW>::d;
  constexpr std::size_t W = kW;
  const auto one = [&](std::size_t i) FCTLAB_SIMD_INLINE {  // the general loop's particle i
    const std::size_t S = s0 + B * (i - i0);
    double ni = 0.0;
    for (std::size_t d = B; d >= 1; --d) {
      const std::size_t q = S - (B - 1) * d - 1;  // pair (i - d, i)
      ni += vol[i - d] * (-pr[q] * pw[q]);
    }
    for (std::size_t d = 1; d <= B; ++d) {
      const std::size_t q = S + d - 1;  // pair (i, i + d)
      ni += vol[i + d] * (-pr[q] * pw[q]);
    }
    nm[i] = ni;
  };
  const std::size_t ia = aligned_start<kW>(i0, i1, nm);
  const std::size_t iv = ia + (i1 - ia) / W * W;
  V Pp[B];  // the terms of the pairs (k, k + d) of the vector before (lanes ia - B .. ia - 1)
  for (std::size_t d = 1; d <= B; ++d) Pp[d - 1] = V{};
  for (std::size_t l = W - B; l < W; ++l) {
    const std::size_t k = ia - (W - l);
    for (std::size_t d = 1; d <= B; ++d) {
      const std::size_t q = s0 + B * (k - i0) + d - 1;  // k < i0 too: unsigned, wraps exactly
      Pp[d - 1][l] = -pr[q] * pw[q];
    }
  }
  std::size_t i = i0;
  for (; i < ia; ++i) one(i);
  for (; i < iv; i += W) {
    const std::size_t S = s0 + B * (i - i0);
    V r[B], w[B], P[B];
    pair_vectors<B>(pr, S, r);
    pair_vectors<B>(pw, S, w);
    for (std::size_t d = 0; d < B; ++d) P[d] = -r[d] * w[d];  // -r dW of the pairs (i, i + d)
    V ni = V{};
    if constexpr (B == 2) ni = ni + vload<V>(vol + i - 2) * lanes_before<2>(Pp[1], P[1]);
    ni = ni + vload<V>(vol + i - 1) * lanes_before<1>(Pp[0], P[0]);
    for (std::size_t d = 1; d <= B; ++d) ni = ni + vload<V>(vol + i + d) * P[d - 1];
    vstore<V>(nm + i, ni);
    for (std::size_t d = 0; d < B; ++d) Pp[d] = P[d];
  }
  for (; i < i1; ++i) one(i);
}

/// f(lanes) in the width of kFusedWideMaxParticles' rule for an operator of n particles.
template <class F>
void dispatch_pair_lanes(std::size_t n, const F& f) {
  if (n <= kFusedWideMaxParticles) {
    simd::dispatch_lanes<simd::Isa::avx512>(f);
  } else {
    simd::dispatch_lanes<kSphIsa>(f);
  }
}

template <std::size_t B, bool kKick, bool kDrift>
void pair_sums_uniform(std::size_t i0, std::size_t i1, const PairSums& p) {
  const std::size_t s0 = p.start[i0];
  if constexpr (B <= 2) {
    const auto body = [&](auto lanes) FCTLAB_SIMD_INLINE {
      pair_sums_uniform_vec_body<decltype(lanes)::value, B, kKick, kDrift>(
          i0, i1, s0, p.w, p.vol, p.s, p.v, p.grad, p.grad_v);
    };
    dispatch_pair_lanes(p.n, body);
  } else {
    simd::dispatch<kSphIsa>([&]() FCTLAB_SIMD_INLINE {
      pair_sums_uniform_body<B, kKick, kDrift>(i0, i1, s0, p.w, p.vol, p.s, p.v, p.grad,
                                               p.grad_v);
    });
  }
}

template <std::size_t B, bool kKick, bool kDrift, bool kSame>
void fused_uniform(std::size_t i0, std::size_t i1, const PairSums& p, const Derivatives& d,
                   double* scratch) {
  const std::size_t s0 = p.start[i0];
  if constexpr (B <= 2) {
    const auto body = [&](auto lanes) FCTLAB_SIMD_INLINE {
      fused_uniform_vec_body<decltype(lanes)::value, B, kKick, kDrift, kSame>(
          i0, i1, s0, p.w, p.m, p.rho, p.s, p.v, d.M, d.rho0, d.dx, d.dv, d.ds, d.drho,
          scratch);
    };
    dispatch_pair_lanes(p.n, body);
  } else {
    simd::dispatch<kSphIsa>([&]() FCTLAB_SIMD_INLINE {
      fused_uniform_body<B, kKick, kDrift, kSame>(i0, i1, s0, p.w, p.m, p.rho, p.s, p.v, d.M,
                                                  d.rho0, d.dx, d.dv, d.ds, d.drho, scratch);
    });
  }
}

/// All pair sums: the uniform runs by pair_sums_uniform (difference form without viscosity),
/// the particles between them, and everything else, by pair_sums_body. With d and scratch
/// (difference form without viscosity or correction), the fused runs take the fused pass
/// instead, which writes their derivatives too; the caller leaves them out of its volumes and
/// derivative passes.
template <bool kSymmetric, bool kCorrected, bool kViscous, bool kKick, bool kDrift>
double pair_sums(const PairSums& p, std::span<const UniformRun> runs,
                 const Derivatives* d = nullptr, double* scratch = nullptr) {
  auto general = [&p](std::size_t i0, std::size_t i1) {
    return pair_sums_body<kSymmetric, kCorrected, kViscous, kKick, kDrift>(
        i0, i1, p.start, p.first, p.r, p.w, p.h, p.vol, p.s, p.v, p.rho, p.m, p.c, p.sr2, p.L,
        p.alpha, p.beta, p.grad, p.grad_v, p.acc_visc);
  };
  if constexpr (kSymmetric || kViscous) {
    (void)runs, (void)d, (void)scratch;
    return general(0, p.n);
  } else {
    const auto uniform = [&]<std::size_t B>(const UniformRun& run) {
      if (!kCorrected && d != nullptr && run.fused && run.same_material) {
        fused_uniform<B, kKick, kDrift, true>(run.begin, run.end, p, *d, scratch);
      } else if (!kCorrected && d != nullptr && run.fused) {
        fused_uniform<B, kKick, kDrift, false>(run.begin, run.end, p, *d, scratch);
      } else {
        pair_sums_uniform<B, kKick, kDrift>(run.begin, run.end, p);
      }
    };
    std::size_t i = 0;
    for (const UniformRun& run : runs) {
      general(i, run.begin);
      switch (run.width) {
        case 1: uniform.template operator()<1>(run); break;
        case 2: uniform.template operator()<2>(run); break;
        case 3: uniform.template operator()<3>(run); break;
        default: uniform.template operator()<4>(run); break;
      }
      i = run.end;
    }
    general(i, p.n);
    return 0.0;
  }
}

}  // namespace

void SphDiscretisation::update_geometry(std::span<const double> x) {
  // One pass over the particles does what were three (each O(N); measured with perf at
  // N = 1e5 they were 5 % (NeighbourList::stale), 2 % (the copy of the positions) and 8 % (the
  // distances, over the pair list) of the right-hand side): the list's validity, the copy of
  // the positions for the reuse test of evaluate(), the pair distances; by uniform runs
  // (rebuild_active), where the pass vectorises: it went from 17-31 % of the right-hand
  // side (N = 1e5, perf; scalar) to 17 %, about 1 ns per particle. Two passes (the test,
  // then the distances) were slower at N >= 1e5. On the uniform runs the pass also computes
  // the kernel derivatives (Kernel::uniform_geometry), and stores the distances only when the
  // correction or the viscosity read them: BM_SphRhs at N = 1e5 and 1e6 fell by about 30 %
  // with this and the fused pass of evaluate() (studies/bench/notes.md). A stale list is
  // rebuilt and the pass repeated on the new pairs (rare: kSkin).
  auto pass = [&]<bool kCheck>() {
    const std::size_t n = n_;
    const double* xp = x.data();
    const std::uint32_t* ends = list_.window_ends().data();
    const std::uint32_t* start = active_start_.data();
    double* gx = geometry_x_.data();
    double* r = pair_r_.data();
    const double radius = support_radius_;
    int stale = 0;
    std::size_t i = 0;
    for (const UniformRun& run : uniform_runs_) {
      stale |= geometry_general<kCheck>(i, run.begin, n, xp, ends, radius, start, gx, r);
      stale |= kernel_->uniform_geometry(run.width, kCheck, run.same_h, run.begin, run.end,
                                         start[run.begin], xp, radius, active_inv_h_.data(), gx,
                                         store_pair_r_ ? r : nullptr, pair_dw_.data());
      i = run.end;
    }
    stale |= geometry_general<kCheck>(i, n, n, xp, ends, radius, start, gx, r);
    return stale != 0;
  };
  if (pass.template operator()<true>()) {
    list_.build(x);
    rebuild_active();  // new pairs, new runs; may grow pair_r_
    pass.template operator()<false>();
  }
  // The kernel derivatives of the pairs outside the runs (the runs have theirs).
  const std::uint32_t* start = active_start_.data();
  const auto batch = [&](std::size_t i0, std::size_t i1) {
    const std::size_t q0 = start[i0], q1 = start[i1];
    if (q1 > q0) {
      kernel_->dW_batch(std::span(pair_r_).subspan(q0, q1 - q0),
                        std::span(active_inv_h_).subspan(q0, q1 - q0),
                        std::span(pair_dw_).subspan(q0, q1 - q0));
    }
  };
  std::size_t i = 0;
  for (const UniformRun& run : uniform_runs_) {
    batch(i, run.begin);
    i = run.end;
  }
  batch(i, n_);
  geometry_valid_ = true;
}

template <bool kSymmetric, bool kCorrected, bool kViscous>
void SphDiscretisation::evaluate(double t, std::span<const double> y, std::span<double> dydt,
                                 bool kick, bool drift) {
  const std::size_t n = n_;
  const auto x = y.subspan(0, n), v = y.subspan(n, n), s = y.subspan(2 * n, n),
             rho = y.subspan(3 * n, n);
  const std::vector<double>& m = p_.mass;
  ++stats_.rhs_evals;

  // 1. Pair geometry, ghost states, kernel derivatives of the (real, ghost) pairs.
  // The pair geometry depends on the positions only: when they are bitwise those of the last
  // evaluation (the drift half of a leapfrog step after its kick half), it is reused: one
  // distance pass and one dW_batch per step instead of two (with it, dW_batch is 8 % of an
  // SPH leapfrog + FCT step at N = 1e5, measured with perf; bitwise the same numbers). The
  // neighbour list was checked (and rebuilt if stale) at exactly these positions when the
  // geometry was computed, and a rebuild invalidates the geometry: a reuse needs no check.
  if (!geometry_valid_ ||
      std::memcmp(x.data(), geometry_x_.data(), n * sizeof(double)) != 0) {
    update_geometry(x);
  }
  for (GhostSet* g : active_ghosts_) g->update(t, x, v, s, rho, m);
  // The difference form without viscosity or correction takes the fused pass on the fused
  // runs (pair_sums): their volumes, pair sums and derivatives are not stored, so the passes
  // of this function leave out those particles (skip: each fused run's interior, shrunk by
  // `margin` particles at both ends).
  constexpr bool kFused = !kSymmetric && !kCorrected && !kViscous;
  const auto outside_fused = [this](std::size_t margin, auto&& pass) {
    std::size_t i = 0;
    if constexpr (kFused) {
      for (const UniformRun& run : uniform_runs_) {
        if (run.fused && run.end - run.begin > 2 * margin) {
          pass(i, run.begin + margin);
          i = run.end - margin;
        }
      }
    }
    pass(i, n_);
  };
  // Volumes V_i = m_i / rho_i (m), once per particle instead of twice per pair; those of a
  // fused run's particles are read by other particles only within max_band_ of its ends.
  outside_fused(max_band_, [&](std::size_t i0, std::size_t i1) {
    volumes(i1 - i0, m.data() + i0, rho.data() + i0, vol_.data() + i0);
  });
  const double* __restrict vol = vol_.data();
  for (GhostSet* g : active_ghosts_) {
    const int c = g->count();
    for (int a = 0; a < c; ++a) {
      const double da = g->depth[static_cast<std::size_t>(a)];
      for (int k = 0; k < c; ++k) {
        g->r[static_cast<std::size_t>(a * c + k)] = da + g->depth[static_cast<std::size_t>(k)];
      }
    }
    kernel_->dW_batch(g->r, g->inv_h, g->dw);
  }
  // The pair loops gather particle by particle over the bands of rebuild_active (pair_sums).
  const std::uint32_t* __restrict start = active_start_.data();
  const std::uint32_t* __restrict first = in_first_.data();
  const double* __restrict pr = pair_r_.data();
  const double* __restrict pw = pair_dw_.data();

  // 2. Gradient correction L_i = 1 / sum_j V_j (x_j - x_i) G_ij (= 1 / sum_j V_j r (-w)).
  if constexpr (kCorrected) {
    double* __restrict nm = norm_.data();
    const auto general = [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i) {  // gathered, as the pair sums of step 3
        double ni = 0.0;
        for (std::size_t k = first[i]; k < i; ++k) {
          const std::size_t q = start[k] + (i - k - 1);
          ni += vol[k] * (-pr[q] * pw[q]);
        }
        std::size_t j = i + 1;
        for (std::size_t q = start[i]; q < start[i + 1]; ++q, ++j) {
          ni += vol[j] * (-pr[q] * pw[q]);
        }
        nm[i] = ni;
      }
    };
    // Uniform runs of bands 1 and 2 in vectors (correction_sums_vec_body), the rest gathered.
    std::size_t done = 0;  // particles [0, done) have their sums
    for (const UniformRun& run : uniform_runs_) {
      if (run.width > 2) continue;
      general(done, run.begin);
      const auto body = [&](auto lanes) FCTLAB_SIMD_INLINE {
        constexpr int kW = decltype(lanes)::value;
        if (run.width == 1) {
          correction_sums_vec_body<kW, 1>(run.begin, run.end, start[run.begin], pr, pw, vol, nm);
        } else {
          correction_sums_vec_body<kW, 2>(run.begin, run.end, start[run.begin], pr, pw, vol, nm);
        }
      };
      dispatch_pair_lanes(n, body);
      done = run.end;
    }
    general(done, n);
    for (GhostSet* g : active_ghosts_) {
      const int c = g->count();
      for (int a = 0; a < c; ++a) {
        double sum = 0;
        for (int k = 0; k < c; ++k) {
          const auto q = static_cast<std::size_t>(a * c + k);
          sum -= g->volume[static_cast<std::size_t>(k)] * g->r[q] * g->dw[q];
        }
        norm_[g->source(a)] += sum;
      }
    }
    for (std::size_t i = 0; i < n; ++i) L_[i] = 1.0 / norm_[i];
    for (GhostSet* g : active_ghosts_) {
      for (int k = 0; k < g->count(); ++k) g->L[static_cast<std::size_t>(k)] = L_[g->source(k)];
    }
  }
  auto Lof = [&](std::size_t i) {
    if constexpr (kCorrected) {
      return L_[i];
    } else {
      (void)i;
      return 1.0;
    }
  };

  // 3. The pair sums: kick (grad_, acc_visc_) and drift (grad_v_), in one loop when both are
  // asked for (the full right-hand side), alone for rhs_part; the same sums either way.
  if constexpr (kSymmetric) {
    // sigma_i / rho_i^2 once per particle (the numbers the pair terms computed inline)
    for (std::size_t i = 0; i < n; ++i) sym_[i] = s[i] / (rho[i] * rho[i]);
  }
  PairSums ps;
  ps.n = n;
  ps.start = start;
  ps.first = first;
  ps.r = pr;
  ps.w = pw;
  ps.h = active_h_.data();
  ps.vol = vol;
  ps.s = s.data();
  ps.v = v.data();
  ps.rho = rho.data();
  ps.m = m.data();
  ps.c = p_.c.data();
  ps.sr2 = sym_.data();
  ps.L = L_.data();
  ps.alpha = options_.alpha;
  ps.beta = options_.beta;
  ps.grad = grad_.data();
  ps.grad_v = grad_v_.data();
  ps.acc_visc = acc_visc_.data();
  Derivatives dd;
  dd.grad = grad_.data();
  dd.grad_v = grad_v_.data();
  dd.acc_visc = acc_visc_.data();
  dd.L = L_.data();
  dd.v = v.data();
  dd.rho = rho.data();
  dd.M = p_.modulus.data();
  dd.rho0 = p_.rho0.data();
  dd.dx = dydt.data();
  dd.dv = dydt.data() + n;
  dd.ds = dydt.data() + 2 * n;
  dd.drho = dydt.data() + 3 * n;
  const Derivatives* fused = kFused ? &dd : nullptr;
  double* scratch = fused_volumes_.data();
  double mu_max = 0;
  if (kick && drift) {
    mu_max = pair_sums<kSymmetric, kCorrected, kViscous, true, true>(ps, uniform_runs_, fused,
                                                                      scratch);
  } else if (kick) {
    mu_max = pair_sums<kSymmetric, kCorrected, kViscous, true, false>(ps, uniform_runs_, fused,
                                                                       scratch);
  } else if (drift) {
    pair_sums<kSymmetric, kCorrected, kViscous, false, true>(ps, uniform_runs_, fused, scratch);
  }

  // 4. Kick: the ghosts' terms, the wall force.
  if (kick) {
    const double alpha = options_.alpha, beta = options_.beta;
    double wall_force = 0;  // Pa: sum_i m_i (ghost part of dv_i/dt), prescribed walls only
    for (GhostSet* g : active_ghosts_) {
      const int c = g->count();
      const double sg = g->sign();
      const bool wall = g->rule() == GhostSet::Rule::prescribed_velocity;
      for (int ia = 0; ia < c; ++ia) {
        const std::size_t i = g->source(ia);
        double gsum = 0, vsum = 0;
        for (int kk = 0; kk < c; ++kk) {
          const auto q = static_cast<std::size_t>(ia * c + kk);
          const auto k = static_cast<std::size_t>(kk);
          const double G = g->dw[q] * sg;  // G_ig
          if constexpr (kSymmetric) {
            const double P = s[i] / (rho[i] * rho[i]) + g->sigma[k] / (g->rho[k] * g->rho[k]);
            gsum += g->mass[k] * P * 0.5 * (Lof(i) + g->L[k]) * G;
          } else {
            gsum += g->volume[k] * (g->sigma[k] - s[i]) * G;
          }
          if constexpr (kViscous) {
            if (wall) {  // free surfaces take no viscous traction
              const double r = g->r[q];
              const double vx = (v[i] - g->v[k]) * sg * r;
              if (vx < 0) {
                const double h = g->h[q];
                const double mu = h * vx / (r * r + kEtaOverH * kEtaOverH * h * h);
                const double Pi = (-alpha * p_.c[i] * mu + beta * mu * mu) / (0.5 * (rho[i] + g->rho[k]));
                vsum -= g->mass[k] * Pi * G;
                mu_max = std::max(mu_max, -mu);
              }
            }
          }
        }
        grad_[i] += gsum;
        if constexpr (kViscous) acc_visc_[i] += vsum;
        if constexpr (kSymmetric) {
          if (wall) {  // the discrete force of the wall's ghosts: the balance is exact
            wall_force += m[i] * gsum;
            if constexpr (kViscous) wall_force += m[i] * vsum;
          }
        }
      }
    }
    if constexpr (!kSymmetric) {
      // The difference form is not conservative, so no part of its sum is "the wall force":
      // take the traction of the face particle's stress (rate of momentum +sigma at a right
      // end, -sigma at a left one); the balance then shows the form's own non-conservation.
      for (GhostSet* g : active_ghosts_) {
        if (g->rule() == GhostSet::Rule::prescribed_velocity) wall_force -= g->sign() * s[g->source(0)];
      }
    }
    if constexpr (kViscous) mu_max_ = mu_max;
    boundary_force_ = wall_force;
  }

  // 5. Drift: the ghosts' terms.
  if (drift) {
    for (GhostSet* g : active_ghosts_) {
      const int c = g->count();
      const double sg = g->sign();
      for (int ia = 0; ia < c; ++ia) {
        const std::size_t i = g->source(ia);
        double sum = 0;
        for (int kk = 0; kk < c; ++kk) {
          const auto q = static_cast<std::size_t>(ia * c + kk);
          const auto k = static_cast<std::size_t>(kk);
          sum += g->volume[k] * (g->v[k] - v[i]) * g->dw[q] * sg;
        }
        grad_v_[i] += sum;
      }
    }
  }

  // 6. The derivatives (kick: dv/dt; drift: dx/dt, dsigma/dt, drho/dt), one pass (the fused
  // runs have theirs).
  outside_fused(0, [&](std::size_t i0, std::size_t i1) {
    if (kick && drift) {
      derivatives<kSymmetric, kCorrected, kViscous, true, true>(dd, i0, i1);
    } else if (kick) {
      derivatives<kSymmetric, kCorrected, kViscous, true, false>(dd, i0, i1);
    } else if (drift) {
      derivatives<kSymmetric, kCorrected, kViscous, false, true>(dd, i0, i1);
    }
  });
}

void SphDiscretisation::rhs(double t, std::span<const double> y, std::span<double> dydt) {
  (this->*evaluate_)(t, y, dydt, true, true);
}

void SphDiscretisation::rhs_part(double t, std::span<const double> y, std::span<double> dydt,
                                 Part part) {
  (this->*evaluate_)(t, y, dydt, part == Part::kick, part == Part::drift);
}

void SphDiscretisation::rhs_term(double t, std::span<const double> y, std::span<double> dydt,
                                 Term term) {
  if (term == Term::nonstiff) {
    // Elastic kick and drift: evaluate<.., kViscous = false> computes exactly the full
    // right-hand side's terms minus acc_visc_ (same sums, same order).
    (this->*evaluate_elastic_)(t, y, dydt, true, true);
    return;
  }
  if (!options_.viscosity) {  // no split: everything is nonstiff
    std::fill(dydt.begin(), dydt.end(), 0.0);
    return;
  }
  // The viscous acceleration -sum_j m_j Pi_ij G_ij (Monaghan 1992) of a kick evaluation, in
  // the velocity block only (m/s^2). The kick also recomputes the elastic sums, which are
  // discarded: the stiff term is evaluated inside Newton, where the pair geometry (and so
  // most of the cost) must be refreshed for every iterate anyway.
  (this->*evaluate_)(t, y, dydt, true, false);
  std::fill(dydt.begin(), dydt.end(), 0.0);
  std::copy(acc_visc_.begin(), acc_visc_.end(), dydt.begin() + static_cast<std::ptrdiff_t>(n_));
}

void SphDiscretisation::tolerance_scales(std::span<const double>, std::span<double> scales) const {
  const std::size_t n = n_;
  const double dx_min = p_.dx_min();
  for (std::size_t i = 0; i < n; ++i) {
    scales[i] = dx_min;                                              // m
    scales[n + i] = velocity_scale_;                                 // m/s
    scales[2 * n + i] = p_.rho0[i] * p_.c[i] * velocity_scale_;      // Pa: sigma = Z v
    scales[3 * n + i] = p_.rho0[i] * velocity_scale_ / p_.c[i];      // kg/m^3
  }
}

double SphDiscretisation::time_to_contact(std::span<const double> y) const {
  const std::size_t n = n_;
  const auto x = y.subspan(0, n), v = y.subspan(n, n), rho = y.subspan(3 * n, n);
  double t = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < contact_.interfaces().size(); ++k) {
    if (contact_.closed(k)) continue;
    const double g = Contact::gap(p_, k, x, rho);                                    // m
    const double approach = v[p_.bodies[k].last()] - v[p_.bodies[k + 1].first];      // m/s
    if (g > 0 && approach > 0) t = std::min(t, g / approach);                        // s
  }
  return t;
}

double SphDiscretisation::max_stable_dt(std::span<const double> y) const {
  (void)y;
  double dt = dt_wave_;
  if (options_.viscosity) {
    double lambda = 0;  // 1/s
    for (std::size_t b = 0; b < p_.bodies.size(); ++b) {
      lambda = std::max(lambda, 2.0 * visc_S_[b] *
                                    (options_.alpha * p_.bodies[b].c + 2.0 * options_.beta * mu_max_));
    }
    if (lambda > 0) dt = std::min(dt, 2.0 / lambda);
  }
  return dt;
}

void SphDiscretisation::post_step(double t_new, double dt, std::span<const double> y_old,
                                  std::span<double> y_new) {
  (void)t_new;
  const std::size_t n = n_;
  // 1. FCT on velocity and stress, chain by chain (paper eqs. 5-11). At a separable interface
  //    the bodies stay separate chains even while it is closed (FD and FV filter a closed
  //    contact's bodies as one chain). Measured on 2026-12-18 with the one-chain form: equal to
  //    the bonded scene while closed, L1 lower in 18 and higher in 5 of 60 random separable
  //    scenes, but in the work-precision study the 144 SPH + FCT runs' velocity L1 rose by up to
  //    1.33x (geometric mean 1.024) and the difference form's momentum error from a median
  //    7.6e-4 to 1.7e-3: on the flyer the faces touch at rest after the release and the contact
  //    opens and closes there a dozen times, and filtering across it in its closed steps spread
  //    the limiters' ringing into the flyer.
  if (options_.fct) {
    for (const Chain& c : chains_) {
      const double eps = c.c_over_dx * dt;  // Courant number c dt / dx_b
      for (std::size_t field : {std::size_t{1}, std::size_t{2}}) {
        const auto& weight = field == 1 ? fct_weight_v_ : fct_weight_s_;
        limiters::fct_correct(y_old.subspan(field * n + c.first, c.count),
                              y_new.subspan(field * n + c.first, c.count),
                              std::span(weight).subspan(c.first, c.count), eps,
                              options_.fct_options, fct_work_);
      }
    }
    ++stats_.corrections;
  }
  const auto x = std::span<const double>(y_new).subspan(0, n);
  // 2. Particle order (1-D Lagrangian particles never pass each other).
  const std::size_t bad = NeighbourList::first_disorder(x);
  if (bad < n) {
    // A NaN position also breaks the order: name it as what it is (a blow-up).
    const std::size_t nan = std::isfinite(x[bad]) ? bad + 1 : bad;
    if (!std::isfinite(x[nan])) {
      throw NumericalError(fmt::format("sph: non-finite position ({}) of particle {} at t = {:.6e} s: "
                                       "the run is unstable",
                                       x[nan], nan, t_new));
    }
    // What crossed them, where it is not a blow-up: strong compression without viscosity
    // (outside sweep 9: steel on steel from about 1500 m/s, strain 0.11, pure SPH; 2000 m/s with
    // FCT; the interface particles pair up as the impact rings, then pass; gradient correction
    // ran at 1500 but not 3000 m/s, Monaghan viscosity at 3000).
    const std::string hint =
        options_.viscosity
            ? ""
            : ": particles that close in faster than the scheme can push them apart (strong "
              "compression, an impact at a good fraction of the wave speed) cross without "
              "artificial viscosity (method.stabilisation with viscosity, Monaghan's, ran a "
              "steel-on-steel impact at 3000 m/s where this form crossed from about 1500 m/s)";
    throw NumericalError(fmt::format(
        "sph: particles {} and {} crossed at t = {:.6e} s (x = {:.9e} and {:.9e} m){}", bad,
        bad + 1, t_new, x[bad], x[bad + 1], hint));
  }
  // 3. Contact state of separable interfaces.
  if (!contact_.interfaces().empty() &&
      contact_.update(p_, x, std::span<const double>(y_new).subspan(n, n),
                      std::span<const double>(y_new).subspan(2 * n, n),
                      std::span<const double>(y_new).subspan(3 * n, n))) {
    rebuild_active();
  }
  // 4. Wall impulse (exact for the leapfrog's single kick; last stage's force otherwise).
  impulse_ += dt * boundary_force_;
}

// ------------------------------------------------------------------------------------------
// Output

std::vector<ProfilePoint> SphDiscretisation::profile(std::span<const double> y) const {
  std::vector<ProfilePoint> out(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    ProfilePoint& q = out[i];
    q.body = p_.body[i];
    q.X = p_.X[i];
    q.x = y[i];
    q.lo = p_.lo[i];  // the particle's reference cell (Voronoi cell when jittered)
    q.hi = p_.hi[i];
    q.velocity = y[n_ + i];
    q.stress = y[2 * n_ + i];
    q.density = y[3 * n_ + i];
  }
  return out;
}

Totals SphDiscretisation::totals(std::span<const double> y) const {
  Totals t;
  for (std::size_t i = 0; i < n_; ++i) {
    const double v = y[n_ + i], s = y[2 * n_ + i];
    t.mass += p_.mass[i];
    t.momentum += p_.mass[i] * v;
    t.kinetic_energy += 0.5 * p_.mass[i] * v * v;
    // 0.5 sigma^2 / M per unit reference volume, reference volume m / rho0
    t.strain_energy += 0.5 * s * s / p_.modulus[i] * (p_.mass[i] / p_.rho0[i]);
  }
  return t;
}

std::vector<std::string> SphDiscretisation::components() const {
  std::vector<std::string> c;
  c.push_back(fmt::format("sph: {} particles, {}, h = {} dx, {} form", n_, kernel_->name(),
                          options_.h_over_dx,
                          options_.form == SphOptions::Form::symmetric ? "symmetric" : "difference"));
  int free_faces = 0, walls = 0, iface = 0;
  for (const GhostSet& g : ghosts_) {
    if (g.interface() >= 0) {
      ++iface;
    } else if (g.rule() == GhostSet::Rule::free_surface) {
      ++free_faces;
    } else {
      ++walls;
    }
  }
  std::string gs = "ghosts:";
  if (free_faces) gs += fmt::format(" {} free end{}", free_faces, free_faces > 1 ? "s" : "");
  if (walls) gs += fmt::format("{} {} velocity-prescribed end{}", free_faces ? "," : "", walls, walls > 1 ? "s" : "");
  if (iface) gs += fmt::format(", {} interface faces (while open)", iface);
  gs += fmt::format(", {} mirrors each", ghosts_.front().count());
  c.push_back(gs);
  if (options_.gradient_correction) c.push_back("gradient correction");
  if (options_.jitter.fraction > 0.0) {
    c.push_back(fmt::format("jitter: positions disordered by up to {} dx (seed {}), Voronoi masses",
                            options_.jitter.fraction, options_.jitter.seed));
  }
  if (options_.viscosity) {
    c.push_back(fmt::format("viscosity: Monaghan ({}, {})", options_.alpha, options_.beta));
  }
  if (options_.fct) {
    const auto& f = options_.fct_options;
    const char* lim = f.limiter == limiters::FctLimiter::boris_book ? "boris_book"
                      : f.limiter == limiters::FctLimiter::widened  ? "widened"
                                                                    : "zalesak";
    const char* coef = f.coefficients == limiters::FctCoefficients::constant ? "constant"
                       : f.coefficients == limiters::FctCoefficients::boris_book
                           ? "boris_book"
                           : "lcpfct";
    if (f.coefficients == limiters::FctCoefficients::constant) {
      c.push_back(fmt::format("fct: {} ({}, {}) on velocity and stress, {} chain{}", lim,
                              f.diffusion, f.antidiffusion, chains_.size(),
                              chains_.size() > 1 ? "s" : ""));
    } else {
      c.push_back(fmt::format("fct: {}, {} coefficients, on velocity and stress, {} chain{}",
                              lim, coef, chains_.size(), chains_.size() > 1 ? "s" : ""));
    }
  }
  if (p_.bodies.size() > 1) c.push_back(bonded_ ? "contact: bonded" : "contact: separable");
  return c;
}

}  // namespace fctlab::sph
