#include "fd/staggered_fd.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "core/integrator.hpp"
#include "core/simd.hpp"
#include "limiters/fct_params.hpp"

namespace fctlab::fd {

namespace {

/// FCT's diffusion step (paper eq. 7) adds eta1 times the differences of the OLD values V^n to
/// the transported V~. On the staggered leapfrog at Courant number lambda the grid-scale mode
/// (k dX = pi) has the amplification factors z = 1 - 2 lambda^2 +- 2i lambda sqrt(1 - lambda^2),
/// |z| = 1; diffusing both v and sigma by eta1 turns the step matrix A into A - 4 eta1 I, so
/// z moves to z - 4 eta1, which stays in the unit circle only if
///     eta1 <= Re z / 2 = (1 - 2 lambda^2) / 2      (modes k dX < pi: a weaker condition).
/// Where the limiter removes the antidiffusion (a zigzag) nothing else damps that mode, so above
/// this bound the run blows up (measured on the flyer: eta1 = 1/8 is stable at Courant 0.60 and
/// grows without bound at 0.62, the bound being 0.612; the boris_book coefficients sit exactly
/// on the bound at 0.5, lcpfct's exceed it there). The scene may want to show exactly that (a
/// stability study), so this is a warning, not an error.
void warn_fct_stability(const Scene& scene, Params& method, const limiters::FctOptions& o) {
  if (scene.method.integrator.name != "leapfrog") return;
  const double lambda = scene.method.integrator.cfl;  // upper bound (viscosity only lowers it)
  const double eta1 = limiters::fct_coefficients(o, lambda).diffusion;
  const double bound = 0.5 * (1.0 - 2.0 * lambda * lambda);
  if (eta1 <= bound * (1 + 1e-12)) return;
  method.context()->warnings.push_back(fmt::format(
      "{}: FCT diffusion eta1 = {:.4g} on the FD leapfrog at Courant number {:.4g} exceeds the "
      "stability bound (1 - 2 cfl^2)/2 = {:.4g} of the grid-scale mode: expect the run to blow "
      "up where the limiter removes the antidiffusion{}",
      method.where("fct"), eta1, lambda, bound,
      o.coefficients == limiters::FctCoefficients::constant && eta1 < 0.5
          ? fmt::format(" (this eta1 needs cfl <= {:.3f})", std::sqrt(0.5 * (1.0 - 2.0 * eta1)))
          : std::string(" (boris_book coefficients need cfl <= 0.5, lcpfct's less)")));
}

/// a and b bitwise equal (build_gather's runs: their loops then multiply by the same number).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

void StaggeredFd::read_block(Params& method) {
  method.child("fd", "options of the staggered-grid FD solver (none yet)");
}

StaggeredFd::StaggeredFd(const Scene& scene, Params& method) : grid_(scene) {
  // method.fd: this solver has no options of its own yet; claiming a given block makes any key
  // in it an "unknown key" error instead of an "ignored block" warning.
  if (method.has("fd")) read_block(method);
  if (scene.method.stabilisation.viscosity) viscosity_ = VnrViscosity::read(method);
  if (scene.method.stabilisation.fct) {
    fct_.emplace(Fct{limiters::read_fct_options(method), {}, {}, {}});
    if (!grid_.contacts.empty()) {  // fct_chains' scratch, sized once (no allocation per step)
      fct_->ties.assign(grid_.contacts.size(), 0);
      fct_->tied.reserve(grid_.nodes(), grid_.contacts.size());
    }
    fct_where_ = method.where("fct");
    warn_fct_stability(scene, method, fct_->options);
  }
  contact_ = SeparableContact(grid_.contacts);
  for (const Body& b : scene.bodies) body_velocity_.push_back(b.velocity);
  velocity_scale_ = scene.velocity_scale();
  contact_.set_velocity_scale(velocity_scale_);
  // The code path is chosen once: no per-cell test for a disabled viscosity.
  kick_ = viscosity_ ? &StaggeredFd::kick<true> : &StaggeredFd::kick<false>;
  old_ = {fct_.has_value() || !grid_.held.empty(), fct_.has_value()};  // post_step's reads
  fused_kick_ = viscosity_ ? &StaggeredFd::kick_impl<true, true>
                           : &StaggeredFd::kick_impl<false, true>;
  kick_drift_ = viscosity_ ? &StaggeredFd::kick_drift<true> : &StaggeredFd::kick_drift<false>;
  build_gather();
}

void StaggeredFd::build_gather() {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  if (viscosity_) cell_stress_.assign(nc, 0.0);  // sized once: no allocation in the time loop
  for (std::size_t j = 0; j < nc;) {
    const auto offset_of = [&](std::size_t k) {  // cell k's left node is k + offset
      return static_cast<std::ptrdiff_t>(grid_.left_node[k]) - static_cast<std::ptrdiff_t>(k);
    };
    const std::size_t b = j;
    const std::ptrdiff_t offset = offset_of(j);
    const double coef = grid_.cell_M_over_dX[j];
    while (j < nc && offset_of(j) == offset && same_bits(grid_.cell_M_over_dX[j], coef)) ++j;
    cell_runs_.push_back({b, j, offset, coef});
  }
  std::vector<std::size_t> lc(nn, kNoCell), rc(nn, kNoCell);
  for (std::size_t j = 0; j < nc; ++j) {
    const std::size_t i = grid_.left_node[j];
    if (rc[i] != kNoCell || lc[i + 1] != kNoCell) {
      throw std::logic_error(fmt::format("StaggeredFd: node {} has two cells on one side", i));
    }
    rc[i] = j;
    lc[i + 1] = j;
  }
  for (std::size_t i = 0; i < nn; ++i) {
    // A scatter over the cells would add their terms in cell order; the gather's
    // (0 - s_l) + s_r is that order (the finite-volume sum of rho0 dv/dt = dsigma/dX) when
    // the left cell comes first, which StaggeredGrid guarantees (cells numbered left to
    // right within each body, bodies left to right). A grid breaking that is a bug.
    if (lc[i] != kNoCell && rc[i] != kNoCell && !(lc[i] < rc[i])) {
      throw std::logic_error(
          fmt::format("StaggeredFd: node {}'s left cell {} is not before its right cell {}", i,
                      lc[i], rc[i]));
    }
  }
  for (std::size_t i = 0; i < nn;) {
    const bool both = lc[i] != kNoCell && rc[i] != kNoCell;
    if (!both || lc[i] + 1 != rc[i] || rc[i] > i) {
      edge_nodes_.push_back({i, lc[i], rc[i]});
      ++i;
      continue;
    }
    const std::size_t offset = i - rc[i], b = i;
    const double coef = grid_.inv_mass[i];
    while (i < nn && lc[i] != kNoCell && rc[i] != kNoCell && lc[i] + 1 == rc[i] &&
           rc[i] + offset == i && same_bits(grid_.inv_mass[i], coef)) {
      ++i;
    }
    node_runs_.push_back({b, i, static_cast<std::ptrdiff_t>(offset), coef});
  }
  // The fused kicks (kick_impl, kick_drift) kick the runs' nodes before the held ends' a = 0:
  // a held node must be an edge node (it is: an end of the grid, one cell).
  for (const HeldNode& h : grid_.held) {
    if (std::none_of(edge_nodes_.begin(), edge_nodes_.end(),
                     [&](const EdgeNode& e) { return e.node == h.node; })) {
      throw std::logic_error(fmt::format("StaggeredFd: held node {} is not an edge node", h.node));
    }
  }
}

/// The leapfrog's bound (warn_fct_stability above) for an explicit Runge-Kutta method with
/// stability function R: the semi-discrete grid-scale mode (k dX = pi) has the eigenvalues
/// +-2i c / dX, so one step multiplies it by R(2i lambda), and the filter's diffusion of the
/// old values moves that to R(2i lambda) - 4 eta1; stable only while
///     |R(2i lambda) - 4 eta1| <= 1.
/// For ssprk3 and eta1 = 1/8 that is lambda <= 0.65 (|.| = 0.995 at 0.65; the fuzzing of
/// 2026-12-17 measured runs stable at 0.6 and failing, or finishing with 97 % overshoot, at
/// 0.69-0.7). Explicit Runge-Kutta methods that report no R (PETSc's) are not checked.
std::vector<std::string> StaggeredFd::integrator_warnings(const Integrator& integ,
                                                          double cfl) const {
  if (!fct_) return {};
  const auto growth = [&](double lambda) -> std::optional<double> {
    const auto r = integ.stability_function(std::complex<double>(0.0, 2.0 * lambda));
    if (!r) return std::nullopt;
    const double eta1 = limiters::fct_coefficients(fct_->options, lambda).diffusion;
    return std::abs(*r - 4.0 * eta1);
  };
  const auto g = growth(cfl);
  if (!g || *g <= 1.0 + 1e-12) return {};
  double bound = 0;  // the largest stable Courant number below cfl, to 0.005
  for (double l = 0.005; l < cfl && *growth(l) <= 1.0 + 1e-12; l += 0.005) bound = l;
  return {fmt::format(
      "{}: FCT diffusion on FD under {} at Courant number {:.4g}: the grid-scale mode grows by "
      "|R(2i cfl) - 4 eta1| = {:.4g} per step (R the method's stability function), which "
      "needs cfl <= about {:.3g} (a necessary condition; the stability study measures each "
      "method's limit): expect the run to blow up where the limiter removes the antidiffusion",
      fct_where_, integ.name(), cfl, *g, bound)};
}

std::vector<FieldRange> StaggeredFd::fields() const {
  const std::size_t nn = grid_.nodes();
  return {{"position", 0, nn}, {"velocity", nn, nn}, {"stress", 2 * nn, grid_.cells()}};
}

std::vector<FieldRange> StaggeredFd::post_step_reads_old() const {
  return fields_named({old_.velocity ? "velocity" : "", old_.stress ? "stress" : ""});
}

void StaggeredFd::initial_state(std::span<double> y) const {
  const std::size_t nn = grid_.nodes();
  std::span<double> x = y.subspan(0, nn), v = y.subspan(nn, nn);
  std::span<double> s = y.subspan(2 * nn, grid_.cells());
  for (std::size_t i = 0; i < nn; ++i) x[i] = grid_.node_X[i];
  // Each body at its own velocity. A bonded shared node gets the momentum of its two half
  // cells over its mass (the mass-weighted mean of the two bodies' velocities).
  for (const BodyGrid& g : grid_.bodies) {
    const double u = body_velocity_[g.body];
    for (std::size_t i = g.node_begin; i < g.node_end; ++i) v[i] = u;
    if (g.body > 0 && g.node_begin < grid_.bodies[g.body - 1].node_end) {
      const std::size_t i = g.node_begin;
      const double ul = body_velocity_[g.body - 1];
      const double ml = 0.5 * grid_.cell_rho0[g.cell_begin - 1] * grid_.cell_dX[g.cell_begin - 1];
      const double mr = 0.5 * grid_.cell_rho0[g.cell_begin] * grid_.cell_dX[g.cell_begin];
      if (ul != u) v[i] = (ml * ul + mr * u) / (ml + mr);
    }
  }
  std::fill(s.begin(), s.end(), 0.0);  // stress free
  for (const HeldNode& h : grid_.held) v[h.node] = h.velocity;
  contact_.impact_at_start(x, v);  // fd/contact.hpp (a)
  contact_.update_status(x, v, [&](std::size_t j) { return effective_stress(y, j); });  // step 1
}

template <bool kViscous>
void StaggeredFd::kick(std::span<const double> y, std::span<double> dydt) {
  kick_impl<kViscous, false>(y, dydt, 0.0, nullptr, nullptr);
}

namespace {

/// The leapfrog's kick on nodes [i0, i1) of a node run (every node's cells i-1 and i of sr,
/// mass 1/im): v_old = v where kept (vo not null), v = v + dt ((0 - sigma_l) + sigma_r) / m,
/// m/s. Inlined into each instruction set's wrapper (simd::dispatch); the stresses, v and
/// v_old are three disjoint ranges: restrict lets it vectorise.
FCTLAB_SIMD_INLINE inline void kick_nodes(const double* __restrict sr, double im, double dt,
                                          double* __restrict vn, double* __restrict vo,
                                          std::size_t i0, std::size_t i1) {
  if (vo) {
    for (std::size_t i = i0; i < i1; ++i) {
      const double ai = ((0.0 - sr[i - 1]) + sr[i]) * im;  // as kick_impl's, m/s^2
      vo[i] = vn[i];
      vn[i] += dt * ai;  // the leapfrog's kick, m/s
    }
  } else {  // (v_old not kept: post_step does not read it)
    for (std::size_t i = i0; i < i1; ++i) vn[i] += dt * (((0.0 - sr[i - 1]) + sr[i]) * im);
  }
}

/// The leapfrog's drift of cells [j0, j1) of a cell run (cell j's nodes at vl[j], vl[j + 1],
/// M/dX of every cell m_over_dX, Pa/m): s_old = s where kept (so not null), s = s + dt M
/// (v_{j+1} - v_j) / dX, Pa, the expressions of StaggeredFd::drift.
FCTLAB_SIMD_INLINE inline void drift_cells(const double* __restrict vl, double m_over_dX,
                                           double dt, double* __restrict s,
                                           double* __restrict so, std::size_t j0,
                                           std::size_t j1) {
  if (so) {
    for (std::size_t j = j0; j < j1; ++j) {
      const double dsdt = m_over_dX * (vl[j + 1] - vl[j]);  // as in drift, Pa/s
      so[j] = s[j];
      s[j] += dt * dsdt;  // Pa
    }
  } else {
    for (std::size_t j = j0; j < j1; ++j) s[j] += dt * (m_over_dX * (vl[j + 1] - vl[j]));
  }
}

/// x = x + dt v on nodes [i0, i1) (dx/dt = v, as drift copies it), m.
FCTLAB_SIMD_INLINE inline void drift_nodes(const double* __restrict v, double dt,
                                           double* __restrict x, std::size_t i0,
                                           std::size_t i1) {
  for (std::size_t i = i0; i < i1; ++i) x[i] += dt * v[i];
}

}  // namespace

/// Step 1 of the kick: the stress each cell transmits, Pa: sigma, or with the artificial
/// viscosity sigma - q (into a per-cell scratch, over the contiguous cell runs), from the
/// state's x and v as they are.
template <bool kViscous>
const double* StaggeredFd::transmitted_stress(std::span<const double> y) {
  const std::size_t nn = grid_.nodes();
  const double* x = y.data();
  const double* v = y.data() + nn;
  const double* s = y.data() + 2 * nn;
  if constexpr (!kViscous) {
    return s;
  } else {
    const VnrViscosity visc = *viscosity_;
    const double* rho0 = grid_.cell_rho0.data();
    const double* dX = grid_.cell_dX.data();
    const double* c = grid_.cell_c.data();
    double* se = cell_stress_.data();
    for (const NodeRun& r : cell_runs_) {
      const double* xl = x + r.offset;  // x and v of cell j's left node: xl[j], vl[j]
      const double* vl = v + r.offset;
      for (std::size_t j = r.begin; j < r.end; ++j) {
        const double rho = rho0[j] * dX[j] / (xl[j + 1] - xl[j]);  // current density, kg/m^3
        se[j] = s[j] - visc.q(rho, c[j], vl[j + 1] - vl[j]);       // sigma - q, Pa
      }
    }
    return se;
  }
}

/// Steps 2 (its edge nodes) and 3 of the kick: the edge nodes' forces, Pa, unscaled, into a,
/// and the contact's resolve, which reads them (it reads the separable pairs' nodes only,
/// which are edge nodes: one cell each).
void StaggeredFd::edge_forces(const double* sig, std::span<const double> y, double* a) {
  const std::size_t nn = grid_.nodes();
  for (const EdgeNode& e : edge_nodes_) {
    double f = 0.0;
    if (e.left_cell != kNoCell) f -= sig[e.left_cell];
    if (e.right_cell != kNoCell) f += sig[e.right_cell];
    a[e.node] = f;
  }
  if (!contact_.empty()) {  // 3. contact at separable interfaces (fd/contact.hpp (b))
    contact_.resolve(y.subspan(0, nn), y.subspan(nn, nn), std::span<const double>(a, nn));
  }
}

/// The kick's last steps on the edge nodes: their accelerations, m/s^2 (scaled, the
/// contact's rule, held ends at 0), and with v_new their kick (v_old = v where kept).
void StaggeredFd::edge_kicks(double* a, double dt, double* v_new, double* v_old) {
  const std::size_t nn = grid_.nodes();
  const double* inv_m = grid_.inv_mass.data();
  for (const EdgeNode& e : edge_nodes_) a[e.node] *= inv_m[e.node];
  if (!contact_.empty()) contact_.apply(std::span<double>(a, nn));
  for (const HeldNode& h : grid_.held) a[h.node] = 0.0;  // fixed / velocity ends
  if (v_new) {
    for (const EdgeNode& e : edge_nodes_) {
      if (v_old) v_old[e.node] = v_new[e.node];
      v_new[e.node] += dt * a[e.node];
    }
  }
}

/// The kick (dv/dt into dydt), or with kFused the leapfrog's kick (update_part): the same
/// accelerations, and each node's v_old = v, v = v + dt a with a taken from a register on
/// the node runs (dydt then holds only the edge nodes' a, which the contact reads). The v
/// that steps 1 and 3 read are all read before step 4 writes any: a v of an edge node
/// changes only after every a is known, and the runs' a read stresses only.
template <bool kViscous, bool kFused>
void StaggeredFd::kick_impl(std::span<const double> y, std::span<double> dydt, double dt,
                            double* v_new, double* v_old) {
  double* a = dydt.data() + grid_.nodes();
  const double* sig = transmitted_stress<kViscous>(y);  // 1.
  // 2. Node forces, Pa: m_i dv_i/dt = sigma_{i+1/2} - sigma_{i-1/2} (rho0 dv/dt = dsigma/dX
  //    lumped); a free end node has one cell only (traction free).
  // Gathered per node: a_i = (0 - sigma_l) + sigma_r, a scatter's operations in its cell
  // order (the left cell's term first, a missing cell's term left out), without its chain
  // of stores and reloads of a[i + 1] through memory (one per cell; it bound the scatter
  // loop). Edge nodes first, unscaled, then the contact (3., edge_forces).
  edge_forces(sig, y, a);
  // 4. Accelerations, m/s^2: the runs' forces scaled in the same loop.
  for (const NodeRun& r : node_runs_) {
    const double* sr = sig - r.offset;  // node i's right cell: sr[i]; left cell: sr[i - 1]
    if constexpr (kFused) {
      simd::dispatch([&]() FCTLAB_SIMD_INLINE {
        kick_nodes(sr, r.coef, dt, v_new, v_old, r.begin, r.end);
      });
    } else {
      const double im = r.coef;  // = inv_m[i] on the run (build_gather)
      for (std::size_t i = r.begin; i < r.end; ++i) a[i] = ((0.0 - sr[i - 1]) + sr[i]) * im;
    }
  }
  edge_kicks(a, dt, kFused ? v_new : nullptr, v_old);
}

/// The leapfrog's kick and drift in one sweep (update_step): the kick's steps 1-3 and the
/// edge nodes' kicks first (they read the stresses and the state as on entry only), then the
/// node runs' kicks, x and the cells' drift block by block of kStepBlock nodes, each block's
/// kicked v, x, sigma and their old values in L1 while the drift reads them: a cell is
/// drifted in the block of its right node, after both its nodes' kicks, which are the only
/// readers of its stress. Every entry gets the operations of kick_impl<kViscous, true> and
/// drift_update on the same operands: the same bits (FdOperator.FusedLeapfrogHalvesGive...).
template <bool kViscous>
void StaggeredFd::kick_drift(double dt_kick, double dt, std::span<double> y,
                             std::span<double> y_old, std::span<double> scratch) {
  const std::size_t nn = grid_.nodes();
  double* x = y.data();
  double* v = y.data() + nn;
  double* s = y.data() + 2 * nn;
  double* v_old = old_.velocity ? y_old.data() + nn : nullptr;  // nullptr: not kept
  double* s_old = old_.stress ? y_old.data() + 2 * nn : nullptr;
  double* a = scratch.data() + nn;
  const double* sig = transmitted_stress<kViscous>(y);
  edge_forces(sig, y, a);
  edge_kicks(a, dt_kick, v, v_old);
  const auto sz = [](std::ptrdiff_t i) { return static_cast<std::size_t>(i); };
  simd::dispatch([&]() FCTLAB_SIMD_INLINE {
    std::size_t kn = 0, kc = 0;  // the first node run and cell run not yet done
    const std::size_t n_runs = node_runs_.size(), c_runs = cell_runs_.size();
    for (std::size_t p = 0; p < nn; p += kStepBlock) {
      const std::size_t q = std::min(nn, p + kStepBlock);  // the block's nodes [p, q)
      while (kn < n_runs && node_runs_[kn].end <= p) ++kn;
      for (std::size_t k = kn; k < n_runs && node_runs_[k].begin < q; ++k) {
        const NodeRun& r = node_runs_[k];
        kick_nodes(sig - r.offset, r.coef, dt_kick, v, v_old, std::max(r.begin, p),
                   std::min(r.end, q));
      }
      drift_nodes(v, dt, x, p, q);
      // The cells whose right node j + offset + 1 is in [p, q); a run is done when its last
      // cell's right node, end + offset, is before p.
      const auto lo = static_cast<std::ptrdiff_t>(p), hi = static_cast<std::ptrdiff_t>(q);
      const auto done = [&](const NodeRun& r) {
        return static_cast<std::ptrdiff_t>(r.end) + r.offset < lo;
      };
      while (kc < c_runs && done(cell_runs_[kc])) ++kc;
      for (std::size_t k = kc; k < c_runs; ++k) {
        const NodeRun& r = cell_runs_[k];
        const auto b = static_cast<std::ptrdiff_t>(r.begin), e = static_cast<std::ptrdiff_t>(r.end);
        if (b + r.offset + 1 >= hi) break;
        const std::ptrdiff_t j0 = std::max(b, lo - r.offset - 1);
        const std::ptrdiff_t j1 = std::min(e, hi - r.offset - 1);
        if (j0 < j1) drift_cells(v + r.offset, r.coef, dt, s, s_old, sz(j0), sz(j1));
      }
    }
  });
}

void StaggeredFd::drift(std::span<const double> y, std::span<double> dydt) const {
  const std::size_t nn = grid_.nodes();
  const double* v = y.data() + nn;
  double* dxdt = dydt.data();
  double* dsdt = dydt.data() + 2 * nn;
  std::copy(v, v + nn, dxdt);  // dx/dt = v, m/s
  // d sigma_j/dt = M (v_{j+1} - v_j) / dX, Pa/s; cell j's nodes are j + offset and the next
  // within a run (contiguous: vectorised, where the indexed form was not), whose cells have
  // one M/dX (build_gather).
  for (const NodeRun& r : cell_runs_) {
    const double* vl = v + r.offset;  // v of cell j's left node: vl[j]
    const double m_over_dX = r.coef;
    for (std::size_t j = r.begin; j < r.end; ++j) dsdt[j] = m_over_dX * (vl[j + 1] - vl[j]);
  }
}

void StaggeredFd::rhs(double, std::span<const double> y, std::span<double> dydt) {
  (this->*kick_)(y, dydt);
  drift(y, dydt);
  ++full_evals_;
  count_evals();
}

/// The leapfrog's drift (update_part): x = x + dt v (dx/dt = v, as drift copies it) and
/// s_old = s (when post_step reads it), s = s + dt M (v_{j+1} - v_j) / dX, the drift's
/// expressions; reads the kicked v, which it does not change. No x_old: post_step does not
/// read it.
void StaggeredFd::drift_update(double dt, std::span<double> y, std::span<double> y_old) const {
  const std::size_t nn = grid_.nodes();
  double* x = y.data();
  const double* v = y.data() + nn;
  double* s = y.data() + 2 * nn;
  double* s_old = old_.stress ? y_old.data() + 2 * nn : nullptr;
  simd::dispatch([&]() FCTLAB_SIMD_INLINE { drift_nodes(v, dt, x, 0, nn); });
  for (const NodeRun& r : cell_runs_) {
    simd::dispatch([&]() FCTLAB_SIMD_INLINE {
      drift_cells(v + r.offset, r.coef, dt, s, s_old, r.begin, r.end);
    });
  }
}

bool StaggeredFd::update_part(double, double dt, std::span<double> y, std::span<double> y_old,
                              std::span<double> scratch, Part part) {
  const std::size_t nn = grid_.nodes();
  if (part == Part::kick) {
    double* v_old = old_.velocity ? y_old.data() + nn : nullptr;  // nullptr: not kept
    (this->*fused_kick_)(y, scratch, dt, y.data() + nn, v_old);
  } else {
    drift_update(dt, y, y_old);
  }
  ++part_evals_;  // as rhs_part
  count_evals();
  return true;
}

bool StaggeredFd::update_step(double, double dt_kick, double dt, std::span<double> y,
                              std::span<double> y_old, std::span<double> scratch) {
  (this->*kick_drift_)(dt_kick, dt, y, y_old, scratch);
  part_evals_ += 2;  // as update_part's kick and drift
  count_evals();
  return true;
}

void StaggeredFd::rhs_part(double, std::span<const double> y, std::span<double> dydt, Part part) {
  if (part == Part::kick) {
    (this->*kick_)(y, dydt);
  } else {
    drift(y, dydt);
  }
  ++part_evals_;  // a kick and a drift make one evaluation
  count_evals();
}

void StaggeredFd::rhs_term(double, std::span<const double> y, std::span<double> dydt, Term term) {
  const std::size_t nn = grid_.nodes();
  if (term == Term::nonstiff || !viscosity_) {
    if (term == Term::stiff) {  // no split: everything is nonstiff
      std::fill(dydt.begin(), dydt.end(), 0.0);
      return;
    }
    kick<false>(y, dydt);
    drift(y, dydt);
  } else {
    // stiff = viscous kick - elastic kick (velocity block only)
    if (split_scratch_.size() != dydt.size()) split_scratch_.resize(dydt.size());
    kick<true>(y, dydt);
    kick<false>(y, split_scratch_);
    for (std::size_t i = nn; i < 2 * nn; ++i) dydt[i] -= split_scratch_[i];
    std::fill(dydt.begin(), dydt.begin() + static_cast<std::ptrdiff_t>(nn), 0.0);
    std::fill(dydt.begin() + static_cast<std::ptrdiff_t>(2 * nn), dydt.end(), 0.0);
  }
  ++part_evals_;  // the two terms make one evaluation
  count_evals();
}

void StaggeredFd::tolerance_scales(std::span<const double>, std::span<double> scales) const {
  const std::size_t nn = grid_.nodes();
  fill_tolerance_scales(grid_, velocity_scale_, scales.subspan(0, nn), scales.subspan(nn, nn),
                        scales.subspan(2 * nn, grid_.cells()));
}

/// min(init, f(j) over all cells j), f(j, xl, vl) reading cell j's left node's position and
/// velocity as xl[j], vl[j] (over the contiguous cell runs). By blocks: f into a buffer (a
/// plain loop over contiguous arrays, which GCC vectorises, divisions and square roots
/// included, in the widest vectors the CPU has: core/simd.hpp), then the buffer's minimum in
/// four accumulators of two lanes (GCC vectors of the baseline's SSE2 width; GCC does not
/// vectorise a min reduction of doubles itself without -ffinite-math-only, minpd differing
/// from std::min on NaN). Each lane is updated as
/// std::min(m, d) = d < m ? d : m, which skips a NaN d as the sequential std::min loop did,
/// and a minimum does not depend on the order of its operands: the result is bitwise that
/// loop's (tests/test_fd.cpp).
template <class F>
double StaggeredFd::min_over_cells(std::span<const double> y, double init, F f) const {
  using Lanes = double __attribute__((vector_size(16)));  // 2 doubles
  constexpr std::size_t kAcc = 4, kStride = kAcc * sizeof(Lanes) / sizeof(double), kBlock = 512;
  alignas(64) double buf[kBlock];  // 4 KiB: stays in L1
  const std::size_t nn = grid_.nodes();
  Lanes m[kAcc];
  for (Lanes& a : m) a = Lanes{} + init;
  double tail = init;
  for (const NodeRun& r : cell_runs_) {
    const double* xl = y.data() + r.offset;
    const double* vl = y.data() + nn + r.offset;
    for (std::size_t b0 = r.begin; b0 < r.end; b0 += kBlock) {
      const std::size_t len = std::min(kBlock, r.end - b0);
      simd::dispatch([&]() FCTLAB_SIMD_INLINE {
        for (std::size_t k = 0; k < len; ++k) buf[k] = f(b0 + k, xl, vl);
      });
      std::size_t k = 0;
      for (; k + kStride <= len; k += kStride) {
        for (std::size_t a = 0; a < kAcc; ++a) {
          Lanes d;
          std::memcpy(&d, buf + k + 2 * a, sizeof d);
          m[a] = d < m[a] ? d : m[a];
        }
      }
      for (; k < len; ++k) tail = buf[k] < tail ? buf[k] : tail;
    }
  }
  for (const Lanes& a : m) {
    tail = std::min(tail, std::min(static_cast<double>(a[0]), static_cast<double>(a[1])));
  }
  return tail;
}

double StaggeredFd::max_stable_dt(std::span<const double> y) const {
  if (!viscosity_) return grid_.courant_one_dt();  // min dX / c: Courant number 1
  // Every step (the integrator's step size): vectorised over the cells (min_over_cells, the
  // branch-free VnrViscosity::stable_dt). The viscous flyer at 20 um, `fctlab run --timers`:
  // it had taken 1.6 s of a 4.4 s solve as a scalar loop calling stable_dt out of line.
  const VnrViscosity visc = *viscosity_;
  const double* dX = grid_.cell_dX.data();
  const double* c = grid_.cell_c.data();
  return min_over_cells(y, grid_.courant_one_dt(),
                        [&](std::size_t j, const double* xl,
                            const double* vl) FCTLAB_SIMD_INLINE {
                          const double rho_ratio = dX[j] / (xl[j + 1] - xl[j]);  // rho / rho0
                          return visc.stable_dt(dX[j], c[j], rho_ratio, vl[j + 1] - vl[j]);
                        });
}

void StaggeredFd::check_state(double t, std::span<const double> y) const {
  // J = dx / dX = rho0 / rho of every cell, every step: the smallest by min_over_cells
  // (vectorised), and only if it is below the limit the cells again, for the first such cell
  // (the one the message names, as the sequential check did). A NaN J is skipped by both.
  const double* x = y.data();
  const double* dX = grid_.cell_dX.data();
  const auto ratio = [&](std::size_t j, const double* xl, const double*) FCTLAB_SIMD_INLINE {
    return (xl[j + 1] - xl[j]) / dX[j];
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (!(min_over_cells(y, kInf, ratio) < kMinLengthRatio)) return;
  for (std::size_t j = 0; j < grid_.cells(); ++j) {
    const std::uint32_t i = grid_.left_node[j];
    const double r = (x[i + 1] - x[i]) / dX[j];
    if (r < kMinLengthRatio) fail_length_ratio(grid_, "fd", j, r, t);
  }
}

double StaggeredFd::momentum(std::span<const double> y) const {
  const std::size_t nn = grid_.nodes();
  double p = 0;
  for (std::size_t i = 0; i < nn; ++i) p += grid_.node_mass[i] * y[nn + i];
  return p;
}

void StaggeredFd::post_step(double, double dt, std::span<const double> y_old,
                            std::span<double> y_new) {
  const std::size_t nn = grid_.nodes();
  // 1. Momentum delivered through held ends during the step (header), Pa s.
  if (!grid_.held.empty()) impulse_ += momentum(y_new) - momentum(y_old);
  // 2. FCT on velocity and stress, chain by chain (paper eqs. 5-11 with lumped masses). Bodies
  //    whose separable interface was closed in this step are filtered as one chain (fct_chains).
  if (fct_) {
    for_each_joined_chains(
        grid_, [&](std::size_t k) { return contact_.status(k) == 1; },
        [&](std::size_t a, std::size_t b, double c_over_dX) {
          fct_chains(a, b, dt * c_over_dX, y_old, y_new);  // eps = c dt / dX, the largest
        });
    ++stats_.corrections;
  }
  // 3. Contact: merge closed gaps and re-join contact pairs (fd/contact.hpp (c)).
  if (!contact_.empty()) {
    contact_.enforce(y_new.subspan(0, nn), y_new.subspan(nn, nn),
                     y_new.subspan(2 * nn, grid_.cells()), grid_.cell_M, grid_.cell_dX);
    contact_.update_status(y_new.subspan(0, nn), y_new.subspan(nn, nn),
                           [&](std::size_t j) { return effective_stress(y_new, j); });  // next step
  }
}

void StaggeredFd::fct_chains(std::size_t a, std::size_t b, double eps,
                             std::span<const double> y_old, std::span<double> y_new) {
  // A separable interface closed during the step (status 1: its two end nodes L and R moved
  // as one node, fd/contact.hpp (b)) carries the wave as a bonded one does, so chains a .. b
  // are filtered as one, as the bonded grid's single chain is: cells a .. b are consecutive
  // (the stress chain is one range), and so are their nodes, in which each closed pair (R =
  // L + 1) is tied: one entry of mass m_L + m_R, the bonded grid's shared node
  // (limiters::fct_correct_tied). As separate chains, each closed end was diffused every step
  // and never antidiffused (limiters/fct.hpp, chain ends); two equal entries L, R in one chain
  // would do the same to their neighbours (Delta = 0 between them closes eq. 9's min). A PMMA
  // flyer on steel at 10 m/s and Courant 0.1 had stress L1 1.5 x the bonded scene's and a
  // front twice as wide (tests/test_fd.cpp, FdFct.AClosedSeparableInterfaceIsFilteredAsABondedOne).
  const std::size_t nn = grid_.nodes();
  const std::vector<FctChain>& chains = grid_.chains;
  const limiters::FctOptions& o = fct_->options;
  const std::size_t n0 = chains[a].node_begin, n = chains[b].node_end - n0;
  std::size_t* ties = fct_->ties.data();
  for (std::size_t c = a; c < b; ++c) ties[c - a] = grid_.contacts[c].left_node - n0;
  limiters::fct_correct_tied(y_old.subspan(nn + n0, n), y_new.subspan(nn + n0, n),
                             std::span<const double>(grid_.node_mass).subspan(n0, n),
                             {ties, b - a}, eps, o, fct_->work, fct_->tied);
  const std::size_t c0 = chains[a].cell_begin, nc = chains[b].cell_end - c0;
  limiters::fct_correct(y_old.subspan(2 * nn + c0, nc), y_new.subspan(2 * nn + c0, nc),
                        std::span<const double>(grid_.cell_compliance).subspan(c0, nc), eps, o,
                        fct_->work);
}

double StaggeredFd::time_to_contact(std::span<const double> y) const {
  const std::size_t nn = grid_.nodes();
  double t = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < contact_.size(); ++k) {
    const ContactPair& p = contact_.pair(k);
    const double g = y[p.right_node] - y[p.left_node];              // m
    const double approach = y[nn + p.left_node] - y[nn + p.right_node];  // m/s
    if (g > 0 && approach > 0) t = std::min(t, g / approach);       // s
  }
  return t;
}

double StaggeredFd::effective_stress(std::span<const double> y, std::size_t j) const {
  const std::size_t nn = grid_.nodes();
  const double s = y[2 * nn + j];
  if (!viscosity_) return s;
  const std::uint32_t i = grid_.left_node[j];
  const double rho = grid_.cell_rho0[j] * grid_.cell_dX[j] / (y[i + 1] - y[i]);  // kg/m^3
  return s - viscosity_->q(rho, grid_.cell_c[j], y[nn + i + 1] - y[nn + i]);     // as in kick()
}

double StaggeredFd::gap(std::size_t k, std::span<const double> y) const {
  return contact_.gap(k, y.subspan(0, grid_.nodes()));
}

std::vector<ProfilePoint> StaggeredFd::profile(std::span<const double> y) const {
  const std::size_t nn = grid_.nodes();
  const double* x = y.data();
  const double* v = y.data() + nn;
  const double* s = y.data() + 2 * nn;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::vector<ProfilePoint> out;
  out.reserve(nn + grid_.cells());
  auto node_point = [&](std::size_t i, int body, double lo, double hi) {
    out.push_back({body, grid_.node_X[i], x[i], lo, hi, v[i], kNaN, kNaN});
  };
  for (std::size_t b = 0; b < grid_.bodies.size(); ++b) {
    const BodyGrid& g = grid_.bodies[b];
    const bool shares_left = b > 0 && g.node_begin < grid_.bodies[b - 1].node_end;
    const bool shares_right =
        b + 1 < grid_.bodies.size() && grid_.bodies[b + 1].node_begin < g.node_end;
    const double half = 0.5 * g.dX;
    for (std::size_t k = 0; k < g.cells(); ++k) {
      const std::size_t i = g.node_begin + k;
      // Node i: its half cells [X - dX/2, X + dX/2] (one half at a body end).
      if (k == 0) {
        if (!shares_left) node_point(i, g.body, grid_.node_X[i], grid_.node_X[i] + half);
      } else {
        node_point(i, g.body, grid_.node_X[i] - half, grid_.node_X[i] + half);
      }
      // Cell j between nodes i and i + 1, sampled at its centre.
      const std::size_t j = g.cell_begin + k;
      const double Xl = grid_.node_X[i], Xr = grid_.node_X[i + 1];
      const double density = grid_.cell_rho0[j] * grid_.cell_dX[j] / (x[i + 1] - x[i]);
      out.push_back({g.body, 0.5 * (Xl + Xr), 0.5 * (x[i] + x[i + 1]), Xl, Xr, kNaN, s[j],
                     density});
    }
    const std::size_t last = g.node_end - 1;
    const double hi = shares_right ? grid_.node_X[last] + 0.5 * grid_.bodies[b + 1].dX
                                   : grid_.node_X[last];
    node_point(last, g.body, grid_.node_X[last] - half, hi);  // a shared node: the left body's
  }
  return out;
}

Totals StaggeredFd::totals(std::span<const double> y) const {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  const double* v = y.data() + nn;
  const double* s = y.data() + 2 * nn;
  Totals t;
  for (std::size_t i = 0; i < nn; ++i) {
    const double m = grid_.node_mass[i];  // kg/m^2
    t.mass += m;
    t.momentum += m * v[i];
    t.kinetic_energy += 0.5 * m * v[i] * v[i];
  }
  for (std::size_t j = 0; j < nc; ++j) {
    t.strain_energy += 0.5 * s[j] * s[j] / grid_.cell_M[j] * grid_.cell_dX[j];  // J/m^2
  }
  return t;
}

std::vector<std::string> StaggeredFd::components() const {
  std::vector<std::string> c;
  c.push_back(fmt::format("fd: staggered Lagrangian grid, {} nodes, {} cells", grid_.nodes(),
                          grid_.cells()));
  if (viscosity_) {
    c.push_back(fmt::format("viscosity: von Neumann-Richtmyer (c_L = {}, c_Q = {})",
                            viscosity_->linear, viscosity_->quadratic));
  }
  if (fct_) {
    const limiters::FctOptions& o = fct_->options;
    const std::string coeff =
        o.coefficients == limiters::FctCoefficients::constant
            ? fmt::format("eta1 = {}, eta2 = {}", o.diffusion, o.antidiffusion)
            : fmt::format("{} coefficients at eps = c dt / dX",
                          limiters::fct_coefficients_name(o.coefficients));
    c.push_back(fmt::format("fct: {} limiter on velocity and stress ({}, {} form), {} chain{}",
                            limiters::fct_limiter_name(o.limiter), coeff,
                            limiters::fct_form_name(o.form), grid_.chains.size(),
                            grid_.chains.size() == 1 ? "" : "s"));
  }
  if (!contact_.empty()) {
    c.push_back(fmt::format("contact: separable, compression only ({} interface{})",
                            contact_.size(), contact_.size() == 1 ? "" : "s"));
  } else if (grid_.bodies.size() > 1) {
    c.push_back("interfaces: bonded (shared nodes)");
  }
  return c;
}

}  // namespace fctlab::fd
