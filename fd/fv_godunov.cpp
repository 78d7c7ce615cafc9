// Cell-centred Lagrangian finite volumes with the exact acoustic Riemann solver: see
// fv_godunov.hpp for the equations, the two time modes, the wave-propagation correction, the
// contact rule and FCT. "LeVeque" is R. J. LeVeque, Finite Volume Methods for Hyperbolic
// Problems, Cambridge University Press 2002; "paper eq. N" the founding paper
// (seed/fct_in_sph_paper.txt); Zalesak is J. Comput. Phys. 31 (1979) 335.
#include "fd/fv_godunov.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "core/integrator.hpp"
#include "limiters/fct_params.hpp"
#include "fd/fv_riemann.hpp"

namespace fctlab::fd {

namespace {

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

/// Calls f with the limiter's phi(theta) as an inlinable callable (the limiter is chosen once,
/// not tested per face).
template <class F>
void with_phi(limiters::TvdLimiter l, F&& f) {
  using limiters::TvdLimiter;
  switch (l) {
    case TvdLimiter::none:
      f([](double t) { return limiters::phi_none(t); });
      return;
    case TvdLimiter::minmod:
      f([](double t) { return limiters::phi_minmod(t); });
      return;
    case TvdLimiter::superbee:
      f([](double t) { return limiters::phi_superbee(t); });
      return;
    case TvdLimiter::van_leer:
      f([](double t) { return limiters::phi_van_leer(t); });
      return;
    case TvdLimiter::mc:
      f([](double t) { return limiters::phi_mc(t); });
      return;
    case TvdLimiter::lax_wendroff:
      f([](double t) { return limiters::phi_lax_wendroff(t); });
      return;
  }
}

}  // namespace

GodunovFv::FvBlock GodunovFv::read_block(Params& method, bool fct) {
  namespace lim = limiters;
  FvBlock b{method.child("fv",
                         "options of the cell-centred finite-volume solver (exact "
                         "acoustic Riemann solver at every face)"),
            "", lim::TvdLimiter::none, Time::one_step, true};
  Params& p = b.params;
  b.limiter_name = p.get_choice(
      "limiter", fct ? "lax_wendroff" : "mc", lim::tvd_limiter_names(),
      "wave limiter phi(theta) (LeVeque 2002, Ch. 6): none (first-order Godunov), minmod, "
      "superbee, van_leer, mc, lax_wendroff (phi = 1, unlimited); default mc, or lax_wendroff "
      "(the high-order step that FCT corrects) with stabilisation fct");
  b.limiter = lim::parse_tvd_limiter(b.limiter_name);  // get_choice validated the name
  const std::string time = p.get_choice(
      "time", "one_step", {"one_step", "semi_discrete"},
      "one_step: the wave-propagation update as its own step (integrator forward_euler: its "
      "step is the Godunov step, post_step adds the limited correction fluxes); semi_discrete: "
      "Godunov flux of limited MUSCL slopes as the rhs of a Runge-Kutta integrator");
  b.time = time == "one_step" ? Time::one_step : Time::semi_discrete;
  const std::string vars = p.get_choice(
      "zalesak_variables", "characteristic", {"characteristic", "conserved"},
      "what Zalesak's FCT (stabilisation fct, method.fct.limiter zalesak) bounds: characteristic "
      "(Z v + sigma and Z v - sigma, each wave family's antidiffusive flux limited on its own) or "
      "conserved (velocity and stress separately, as the post-step filters do)");
  b.characteristic = vars == "characteristic";
  return b;
}

GodunovFv::GodunovFv(const Scene& scene, Params& method) : grid_(scene) {
  namespace lim = limiters;
  const Stabilisation& st = scene.method.stabilisation;
  if (st.viscosity) {
    method.fail("stabilisation",
                "discretisation fv has no artificial viscosity (the upwind Riemann solver is its "
                "dissipation): use stabilisation none (the TVD limiter of method.fv.limiter) or "
                "fct");
  }
  FvBlock block = read_block(method, st.fct);
  Params& p = block.params;
  const std::string& lim_name = block.limiter_name;
  limiter_ = block.limiter;
  time_ = block.time;
  characteristic_ = block.characteristic;
  limiter_where_ = p.where("limiter");
  if (st.fct) fct_ = limiters::read_fct_options(method);

  const std::string& integ = scene.method.integrator.name;
  if (time_ == Time::one_step && integ != "forward_euler") {
    const std::string why = fmt::format(
        "one_step (the default) is the wave-propagation update, a one-step method: "
        "its forward-Euler step is Godunov's and post_step adds the correction "
        "fluxes, so it runs only under integrator forward_euler, not '{}'. Set "
        "method.integrator.name=forward_euler, or method.fv.time=semi_discrete to "
        "run the semi-discrete form (Godunov flux + limited slopes) under a "
        "Runge-Kutta integrator (ssprk2, ssprk3)",
        integ);
    // At the line of the key the scene gives (the integrator's when the fv block is left
    // out: the message had no line; outside sweep 10).
    if (p.has("time")) p.fail("time", why);
    method.fail("integrator", "with method.fv.time " + why);
  }
  if (fct_ && fct_->limiter == lim::FctLimiter::zalesak) {
    // FV's Zalesak FCT takes its low- and high-order fluxes from the step itself (Godunov,
    // Lax-Wendroff): the filter's coefficients and form are not used (outside sweep 8: set,
    // they gave bitwise the same profiles, unwarned, and `check` listed them as read).
    Params f = method.detached().child("fct", "");
    for (const char* key : {"coefficients", "diffusion", "antidiffusion", "form"}) {
      if (!f.has(key)) continue;
      method.context()->warnings.push_back(fmt::format(
          "{}: not used by FV's Zalesak FCT, whose low- and high-order fluxes are the step's "
          "Godunov and Lax-Wendroff fluxes (the key sets the post-step filters boris_book and "
          "widened, and FCT on FD and SPH)",
          f.where(key)));
    }
  }
  if (fct_ && fct_->limiter == lim::FctLimiter::zalesak && time_ == Time::semi_discrete) {
    p.fail("time",
           "Zalesak's FCT (method.fct.limiter zalesak) limits the antidiffusive flux "
           "between the Godunov and the high-order flux of one step: it needs "
           "method.fv.time one_step; the post-step filters boris_book and widened run "
           "in either mode");
  }
  if (time_ == Time::semi_discrete && limiter_ != lim::TvdLimiter::none &&
      integ == "forward_euler" && scene.method.integrator.cfl > 0.5) {
    // Forward Euler on the MUSCL semi-discretisation is TVD only for c dt / dX <= 1/2 (the
    // slope terms double the upwind coefficient); measured on the flyer: bounded at 0.5, blows
    // up at 0.75. A stability study may want exactly that, so this warns.
    method.context()->warnings.push_back(fmt::format(
        "{}: forward Euler on the semi-discrete MUSCL form (limiter {}) is TVD only for cfl <= "
        "0.5; cfl {} will likely blow up (use ssprk2/ssprk3, or method.fv.time one_step)",
        p.key_path("time"), lim_name, format_number(scene.method.integrator.cfl)));
  }
  if (fct_ && fct_->limiter != lim::FctLimiter::zalesak && time_ == Time::one_step) {
    // The post-step filter's diffusion (paper eq. 7) adds eta1 times the differences of the
    // OLD values V^n. On the grid-scale mode (k dX = pi, a zigzag) the one-step update has
    // the real amplification factor z = 1 - 2 lambda^2 with the Lax-Wendroff correction
    // (phi = 1, the default under FCT) and z = 1 - 2 lambda with a TVD limiter (phi(-1) = 0:
    // Godunov); the filter moves it to z - 4 eta1, and where the limiter removes the
    // antidiffusion (a zigzag) nothing else damps the mode, so the run is stable only for
    // z - 4 eta1 >= -1:  lambda <= sqrt(1 - 2 eta1)  (Lax-Wendroff),  1 - 2 eta1  (TVD).
    // Measured on the flyer, constant eta1 = 1/16, 1/8, 1/4: stable to 0.9-0.95, 0.85-0.875,
    // 0.7-0.75 with Lax-Wendroff (bounds 0.935, 0.866, 0.707), and exactly to 0.875, 0.75,
    // 0.5 with mc. A warning, as the FD solver's (a stability study may want the blow-up).
    const double lambda = scene.method.integrator.cfl;
    const double eta1 = limiters::fct_coefficients(*fct_, lambda).diffusion;
    const bool lw = limiter_ == lim::TvdLimiter::lax_wendroff;
    const double bound = lw ? std::sqrt(std::max(0.0, 1.0 - 2.0 * eta1)) : 1.0 - 2.0 * eta1;
    if (lambda > bound * (1 + 1e-12)) {
      method.context()->warnings.push_back(fmt::format(
          "{}: the FCT filter's diffusion eta1 = {:.4g} on the one-step FV update ({}) at "
          "Courant number {} exceeds the stability bound {} = {:.4g} of the grid-scale mode: "
          "expect the run to blow up where the limiter removes the antidiffusion",
          method.key_path("fct"), eta1, lw ? "Lax-Wendroff correction" : "TVD limiter " + lim_name,
          format_number(lambda), lw ? "sqrt(1 - 2 eta1)" : "1 - 2 eta1", bound));
    }
  }
  if (fct_ && fct_->limiter != lim::FctLimiter::zalesak && limiter_ == lim::TvdLimiter::superbee) {
    // Superbee (phi up to 2, the most compressive TVD limiter) under the post-step filter,
    // whose eta1 = eta2 adds no net diffusion: no bound of the grid-scale mode above covers
    // it, and measured it is unstable over long runs at every Courant number (a 10 mm copper
    // bar on a fixed end, 160 us = 76 transits: boris_book status 3 at cfl 0.1-0.4 one-step
    // and 0.2-0.5 semi-discrete; widened +12 % energy and 46 % overshoot at 0.2 semi-discrete,
    // status 3 at 0.5; the flyer fails after 23 transits; an outside sweep, 2026-12-18), where
    // minmod, van_leer, mc and lax_wendroff lose 5-14 % of the energy and stay bounded, and
    // Zalesak's limiter with superbee is clean.
    method.context()->warnings.push_back(fmt::format(
        "{}: the TVD limiter superbee under the post-step FCT filter ({}) grows over long runs "
        "at every Courant number measured (status 3 after 20-80 transits, or energy gain): "
        "use mc, van_leer, minmod or lax_wendroff, or method.fct.limiter zalesak",
        p.key_path("limiter"), lim::fct_limiter_name(fct_->limiter)));
  }
  for (const Body& b : scene.bodies) body_velocity_.push_back(b.velocity);
  velocity_scale_ = scene.velocity_scale();

  const std::size_t nn = grid_.nodes(), nc = grid_.cells(), nb = grid_.bodies.size();
  const std::size_t ne = nc + 4 * nb, nf = nn + 2 * nb;

  // 1. Cells: impedance, c / dX, masses and compliances (real cells; ghosts get theirs below).
  ext_v_.assign(ne, 0.0);
  ext_s_.assign(ne, 0.0);
  ext_z_.assign(ne, 1.0);
  ext_c_over_dX_.assign(ne, 0.0);
  slope1_.assign(ne, 0.0);
  slope2_.assign(ne, 0.0);
  cell_face_l_.assign(ne, 0);
  cell_face_r_.assign(ne, 0);
  cell_mass_.resize(nc);
  cell_compliance_.resize(nc);
  inv_mass_.resize(nc);
  inv_compliance_.resize(nc);
  std::vector<std::size_t> node_cell_l(nn, kNone), node_cell_r(nn, kNone);
  for (std::size_t j = 0; j < nc; ++j) {
    const double rho0 = grid_.cell_rho0[j], c = grid_.cell_c[j], dX = grid_.cell_dX[j];
    ext_z_[j] = rho0 * c;                            // Pa s/m
    ext_c_over_dX_[j] = c / dX;                      // 1/s
    cell_mass_[j] = rho0 * dX;                       // kg/m^2
    cell_compliance_[j] = grid_.cell_compliance[j];  // dX / M, m/Pa
    inv_mass_[j] = 1.0 / cell_mass_[j];
    inv_compliance_[j] = grid_.cell_M_over_dX[j];  // M / dX, Pa/m
    const std::size_t i = grid_.left_node[j];
    cell_face_l_[j] = i;
    cell_face_r_[j] = i + 1;
    node_cell_r[i] = j;
    node_cell_l[i + 1] = j;
  }

  // 2. Faces: the cells on either side and the upwind faces of the two wave families.
  face_l_.assign(nf, 0);
  face_r_.assign(nf, 0);
  up1_.assign(nf, 0);
  up2_.assign(nf, 0);
  for (std::size_t i = 0; i < nn; ++i) {
    if (node_cell_l[i] != kNone && node_cell_r[i] != kNone) {  // interior or bonded face
      face_l_[i] = node_cell_l[i];
      face_r_[i] = node_cell_r[i];
      up1_[i] = i + 1;  // the left-going wave comes from the face to the right
      up2_[i] = i - 1;  // the right-going wave from the face to the left
    }
  }
  for (std::size_t b = 0; b < nb; ++b) {
    const BodyGrid& g = grid_.bodies[b];
    for (int side = 0; side < 2; ++side) {
      const bool left = side == 0;
      const std::size_t node = left ? g.node_begin : g.node_end - 1;
      if (node_cell_l[node] != kNone && node_cell_r[node] != kNone) continue;  // bonded: shared
      End e;
      e.node = node;
      e.in0 = left ? g.cell_begin : g.cell_end - 1;
      e.in1 = left ? g.cell_begin + 1 : g.cell_end - 2;
      e.g0 = nc + 4 * b + (left ? 0 : 2);
      e.g1 = e.g0 + 1;
      e.ghost_face = nn + 2 * b + (left ? 0 : 1);
      const bool outer = left ? b == 0 : b + 1 == nb;
      if (outer) {
        const Boundary& bc = left ? scene.left : scene.right;
        if (bc.prescribes_velocity()) {
          e.kind = End::Kind::held;
          e.velocity = bc.prescribed_velocity();
        } else {
          e.kind = End::Kind::free;
        }
      } else {
        e.kind = End::Kind::contact;
        e.contact = left ? b - 1 : b;
        const BodyGrid& o = grid_.bodies[left ? b - 1 : b + 1];
        e.out0 = left ? o.cell_end - 1 : o.cell_begin;
        e.out1 = left ? o.cell_end - 2 : o.cell_begin + 1;
      }
      // Ghosts start as mirrors of the inner cells (material data of those cells).
      ext_z_[e.g0] = ext_z_[e.in0];
      ext_z_[e.g1] = ext_z_[e.in1];
      ext_c_over_dX_[e.g0] = ext_c_over_dX_[e.in0];
      ext_c_over_dX_[e.g1] = ext_c_over_dX_[e.in1];
      if (left) {
        face_l_[node] = e.g0;
        face_r_[node] = e.in0;
        up1_[node] = node + 1;
        up2_[node] = e.ghost_face;
        face_l_[e.ghost_face] = e.g1;  // ghost face: between the two ghost cells
        face_r_[e.ghost_face] = e.g0;
        cell_face_l_[e.g0] = e.ghost_face;
        cell_face_r_[e.g0] = node;
      } else {
        face_l_[node] = e.in0;
        face_r_[node] = e.g0;
        up1_[node] = e.ghost_face;
        up2_[node] = node - 1;
        face_l_[e.ghost_face] = e.g0;
        face_r_[e.ghost_face] = e.g1;
        cell_face_l_[e.g0] = node;
        cell_face_r_[e.g0] = e.ghost_face;
      }
      up1_[e.ghost_face] = up2_[e.ghost_face] = e.ghost_face;  // never used
      ends_.push_back(e);
    }
  }
  // Ghost faces of bonded body ends are not wired to anything: point them at ghost cells with
  // finite data so that the face loop may run over every face.
  for (std::size_t b = 0; b < nb; ++b) {
    for (int side = 0; side < 2; ++side) {
      const std::size_t gf = nn + 2 * b + static_cast<std::size_t>(side);
      if (face_l_[gf] == 0 && face_r_[gf] == 0) {
        face_l_[gf] = face_r_[gf] = nc + 4 * b + 2 * static_cast<std::size_t>(side);
        up1_[gf] = up2_[gf] = gf;
      }
    }
  }

  // 3. Separable interfaces (the grid's contact pairs).
  for (std::size_t k = 0; k < grid_.contacts.size(); ++k) {
    Contact c;
    c.node_l = grid_.contacts[k].left_node;
    c.node_r = grid_.contacts[k].right_node;
    c.cell_l = grid_.bodies[k].cell_end - 1;
    c.cell_r = grid_.bodies[k + 1].cell_begin;
    contacts_.push_back(c);
  }
  closed_.assign(contacts_.size(), 0);
  closing_.assign(contacts_.size(), 0);
  status_.assign(contacts_.size(), -1);

  // 4. Face work arrays and the Zalesak pair graph (static pairs + room for every contact).
  wave_a_.assign(nf, 0.0);
  wave_b_.assign(nf, 0.0);
  face_v_.assign(nf, 0.0);
  face_s_.assign(nf, 0.0);
  corr_v_.assign(nf, 0.0);
  corr_s_.assign(nf, 0.0);
  corr_a_.assign(nf, 0.0);
  corr_b_.assign(nf, 0.0);
  w1_.assign(nc, 0.0);
  w2_.assign(nc, 0.0);
  char_mass_.resize(nc);
  for (std::size_t j = 0; j < nc; ++j) char_mass_[j] = grid_.cell_dX[j] / grid_.cell_c[j];
  for (std::size_t i = 0; i < nn; ++i) {
    if (node_cell_l[i] != kNone && node_cell_r[i] != kNone) {
      pairs_.push_back(
          {static_cast<std::uint32_t>(node_cell_l[i]), static_cast<std::uint32_t>(node_cell_r[i])});
      pair_face_.push_back(i);
      pair_face2_.push_back(i);
    }
  }
  static_pairs_ = pairs_.size();
  pairs_.resize(static_pairs_ + contacts_.size());
  pair_face_.resize(pairs_.size());
  pair_face2_.resize(pairs_.size());
  flux_m_.assign(pairs_.size(), 0.0);
  flux_s_.assign(pairs_.size(), 0.0);
  flux_1_.assign(pairs_.size(), 0.0);
  flux_2_.assign(pairs_.size(), 0.0);
}

void GodunovFv::tolerance_scales(std::span<const double>, std::span<double> scales) const {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  fill_tolerance_scales(grid_, velocity_scale_, scales.subspan(0, nn), scales.subspan(nn, nc),
                        scales.subspan(nn + nc, nc));
}

std::vector<FieldRange> GodunovFv::fields() const {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  return {{"position", 0, nn}, {"velocity", nn, nc}, {"stress", nn + nc, nc}};
}

void GodunovFv::initial_state(std::span<double> y) const {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  for (std::size_t i = 0; i < nn; ++i) y[i] = grid_.node_X[i];  // faces at rest positions, m
  for (std::size_t j = 0; j < nc; ++j) {
    y[nn + j] = body_velocity_[grid_.cell_body[j]];  // each body at its own velocity, m/s
    y[nn + nc + j] = 0.0;                            // stress free, Pa
  }
  // The semi-discrete form's contact status for the first step's stages, from the initial
  // state, as post_step decides it for every later step (header). Decided on each stage
  // state instead (status -1), a gap closing within the first step switched the contact
  // between the perturbed states of an implicit method's Newton iteration: every ARKODE DIRK
  // table failed to converge (ARK_CONV_FAILURE, status 3) on a flyer 1e-9 m from its target
  // at 100 m/s (outside sweep 7). (The one-step form decides on each state as before.)
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    status_[k] = time_ != Time::semi_discrete                          ? std::int8_t{-1}
                 : contact_rule(k, y, y.data() + nn, y.data() + nn + nc) ? std::int8_t{1}
                                                                          : std::int8_t{0};
  }
}

double GodunovFv::max_stable_dt(std::span<const double>) const {
  return grid_.courant_one_dt();  // min dX / c: Courant number 1
}

bool GodunovFv::needs_post_step() const {
  return time_ == Time::one_step || fct_.has_value() || !contacts_.empty() || !grid_.held.empty();
}

double GodunovFv::gap(std::size_t k, std::span<const double> y) const {
  return y[contacts_[k].node_r] - y[contacts_[k].node_l];
}

// ---- faces --------------------------------------------------------------------------------

double GodunovFv::time_to_contact(std::span<const double> y) const {
  // The face velocities of a free face in flight are its cell's (no stress): the cells'.
  const std::size_t nn = grid_.nodes();
  double t = std::numeric_limits<double>::infinity();
  for (const Contact& c : contacts_) {
    const double g = y[c.node_r] - y[c.node_l];                   // m
    const double approach = y[nn + c.cell_l] - y[nn + c.cell_r];  // m/s
    if (g > 0 && approach > 0) t = std::min(t, g / approach);     // s
  }
  return t;
}

bool GodunovFv::contact_rule(std::size_t k, std::span<const double> x, const double* v,
                             const double* s) const {
  // Closed iff touching (gap <= 0) and the contact solution is compressive (header).
  const Contact& c = contacts_[k];
  const AcousticRiemann w = acoustic_riemann(v[c.cell_l], s[c.cell_l], ext_z_[c.cell_l],
                                             v[c.cell_r], s[c.cell_r], ext_z_[c.cell_r]);
  return x[c.node_r] - x[c.node_l] <= 0.0 && w.sigma <= 0.0;
}

void GodunovFv::decide_contacts(std::span<const double> x) {
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    // The semi-discrete form keeps the status of the last step boundary (header).
    closed_[k] = time_ == Time::semi_discrete && status_[k] >= 0
                     ? static_cast<std::uint8_t>(status_[k])
                     : static_cast<std::uint8_t>(contact_rule(k, x, ext_v_.data(), ext_s_.data()));
  }
}

void GodunovFv::fill_ghosts() {
  // Ghost cells (LeVeque 2002, Ch. 7): mirror for free surfaces and open contacts, odd about V
  // for held velocities, the neighbour's cells for closed contacts (fv_riemann.hpp).
  auto copy = [&](std::size_t to, std::size_t from) {
    ext_v_[to] = ext_v_[from];
    ext_s_[to] = ext_s_[from];
    ext_z_[to] = ext_z_[from];
    ext_c_over_dX_[to] = ext_c_over_dX_[from];
  };
  for (const End& e : ends_) {
    if (e.kind == End::Kind::contact && closed_[e.contact]) {
      copy(e.g0, e.out0);
      copy(e.g1, e.out1);
      continue;
    }
    copy(e.g0, e.in0);
    copy(e.g1, e.in1);
    if (e.kind == End::Kind::held) {
      ext_v_[e.g0] = 2.0 * e.velocity - ext_v_[e.g0];
      ext_v_[e.g1] = 2.0 * e.velocity - ext_v_[e.g1];
    } else {  // free surface, or an open contact
      ext_s_[e.g0] = -ext_s_[e.g0];
      ext_s_[e.g1] = -ext_s_[e.g1];
    }
  }
}

void GodunovFv::solve_faces() {
  // The exact Riemann solution at every face, ghost faces included (fv_riemann.hpp).
  const std::size_t nf = face_l_.size();
  for (std::size_t f = 0; f < nf; ++f) {
    const std::size_t l = face_l_[f], r = face_r_[f];
    const AcousticRiemann w =
        acoustic_riemann(ext_v_[l], ext_s_[l], ext_z_[l], ext_v_[r], ext_s_[r], ext_z_[r]);
    wave_a_[f] = w.a;
    wave_b_[f] = w.b;
    face_v_[f] = w.v;
    face_s_[f] = w.sigma;
  }
}

template <class Phi>
void GodunovFv::slopes_with(Phi phi) {
  // Characteristic slopes of a cell (LeVeque 2002, Ch. 6, slope = phi(theta) times the
  // jump on the downwind side of the upwind cell): the left-going family's downwind face is the
  // left one, the right-going family's the right one; theta = upwind / downwind jump.
  auto slope = [&](std::size_t e) {
    const std::size_t fl = cell_face_l_[e], fr = cell_face_r_[e];
    const double al = wave_a_[fl], ar = wave_a_[fr], bl = wave_b_[fl], br = wave_b_[fr];
    slope1_[e] = phi(ar / al) * al;  // m/s; phi is finite for theta = +-inf, 0 for NaN
    slope2_[e] = phi(bl / br) * br;
  };
  const std::size_t nc = grid_.cells();
  for (std::size_t j = 0; j < nc; ++j) slope(j);
  for (const End& e : ends_) slope(e.g0);  // the ghost next to each end face
}

void GodunovFv::reconstruct_and_solve() {
  with_phi(limiter_, [&](auto phi) { slopes_with(phi); });
  // MUSCL traces q_e +- 1/2 (s1 (1, Z) + s2 (1, -Z)) and the Riemann solution between them.
  const std::size_t nn = grid_.nodes();
  for (std::size_t f = 0; f < nn; ++f) {
    const std::size_t l = face_l_[f], r = face_r_[f];
    const double vl = ext_v_[l] + 0.5 * (slope1_[l] + slope2_[l]);
    const double sl = ext_s_[l] + 0.5 * ext_z_[l] * (slope1_[l] - slope2_[l]);
    const double vr = ext_v_[r] - 0.5 * (slope1_[r] + slope2_[r]);
    const double sr = ext_s_[r] - 0.5 * ext_z_[r] * (slope1_[r] - slope2_[r]);
    const AcousticRiemann w = acoustic_riemann(vl, sl, ext_z_[l], vr, sr, ext_z_[r]);
    face_v_[f] = w.v;
    face_s_[f] = w.sigma;
  }
}

void GodunovFv::apply_face_bcs(std::vector<double>& fv, std::vector<double>& fs,
                               double scale) const {
  // Exact boundary values: free surfaces (and open contacts) carry no stress, held faces move
  // at their velocity (scale 1); corrections of those values are 0 (scale 0).
  for (const End& e : ends_) {
    switch (e.kind) {
      case End::Kind::free:
        fs[e.node] = 0.0;
        break;
      case End::Kind::held:
        fv[e.node] = scale * e.velocity;
        break;
      case End::Kind::contact:
        if (!closed_[e.contact]) fs[e.node] = 0.0;
        break;
    }
  }
}

void GodunovFv::faces_of(std::span<const double> y, bool slopes) {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  std::copy(y.begin() + nn, y.begin() + nn + nc, ext_v_.begin());
  std::copy(y.begin() + nn + nc, y.begin() + nn + 2 * nc, ext_s_.begin());
  decide_contacts(y.subspan(0, nn));
  fill_ghosts();
  solve_faces();
  if (slopes) reconstruct_and_solve();
  apply_face_bcs(face_v_, face_s_, 1.0);
}

void GodunovFv::rhs(double t, std::span<const double> y, std::span<double> dydt) {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  faces_of(y, time_ == Time::semi_discrete && limiter_ != limiters::TvdLimiter::none);
  double* dx = dydt.data();
  double* dv = dydt.data() + nn;
  double* ds = dydt.data() + nn + nc;
  for (std::size_t i = 0; i < nn; ++i) dx[i] = face_v_[i];  // dx/dt = v*, m/s
  for (std::size_t j = 0; j < nc; ++j) {
    const std::size_t fl = cell_face_l_[j], fr = fl + 1;
    dv[j] = (face_s_[fr] - face_s_[fl]) * inv_mass_[j];        // m/s^2
    ds[j] = (face_v_[fr] - face_v_[fl]) * inv_compliance_[j];  // Pa/s
  }
  ++stats_.rhs_evals;
  cache_t_ = t;
  ++rhs_since_post_;
}

// ---- the one-step wave-propagation update ---------------------------------------------------

template <class Phi>
void GodunovFv::corrections_with(double dt, Phi phi) {
  // Second-order correction of every face (header; LeVeque 2002, Ch. 6, high-resolution
  // methods for linear systems: F~ = 1/2 sum_p |s_p| (1 - dt/dX |s_p|) phi(theta_p) W_p, written as
  // corrections of the face velocity and stress; theta_p = upwind strength / own strength).
  // theta is transmission-based (Fogarty & LeVeque, J. Acoust. Soc. Am. 106 (1999) 17, the
  // limiter of Clawpack's heterogeneous acoustics): the upwind wave is decomposed into this
  // face's two eigenvectors and the part of its own family compared with this face's wave.
  // With W1 = a (-1, -Z_l) and W2 = b (1, -Z_r) in (v, sigma) at face f (header), an upwind
  // left-going wave a_u (-1, -Z_u) from the face to the right (Z_u: the impedance of the cell
  // it entered) has the W1 part (Z_u + Z_r) / (Z_l + Z_r) a_u, and an upwind right-going wave
  // b_w (1, -Z_w) the W2 part (Z_w + Z_l) / (Z_l + Z_r) b_w. In one material both factors
  // are exactly 1 (the plain ratio of strengths, bit for bit); at an interface the ratio of
  // velocity strengths alone misread a wave's transmission as a jump of its own (found by
  // fuzzing: mc undershot by 8x the jump at an impedance ratio of 400).
  const std::size_t nn = grid_.nodes();
  for (std::size_t f = 0; f < nn; ++f) {
    const std::size_t l = face_l_[f], r = face_r_[f];
    const double a = wave_a_[f], b = wave_b_[f];
    const double nu_l = dt * ext_c_over_dX_[l];  // Courant number of the left-going wave
    const double nu_r = dt * ext_c_over_dX_[r];  // ... of the right-going wave
    const double zl = ext_z_[l], zr = ext_z_[r];                      // Pa s/m
    const double zu = ext_z_[face_l_[up1_[f]]], zw = ext_z_[face_r_[up2_[f]]];
    const double ta = (zu + zr) / (zl + zr), tb = (zw + zl) / (zl + zr);  // transmission parts
    const double A = (1.0 - nu_l) * phi(ta * (wave_a_[up1_[f]] / a)) * a;  // m/s
    const double B = (1.0 - nu_r) * phi(tb * (wave_b_[up2_[f]] / b)) * b;
    corr_a_[f] = A;
    corr_b_[f] = B;
    corr_v_[f] = 0.5 * (B - A);                           // m/s
    corr_s_[f] = -0.5 * (ext_z_[l] * A + ext_z_[r] * B);  // Pa
  }
}

void GodunovFv::corrections(double dt) {
  with_phi(limiter_, [&](auto phi) { corrections_with(dt, phi); });
  // Exact boundary values stay exact (free: no stress correction, held: no velocity one).
  apply_face_bcs(corr_v_, corr_s_, 0.0);
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    if (!closing_[k]) continue;  // a face that closes within the step stays first order
    corr_v_[contacts_[k].node_l] = corr_s_[contacts_[k].node_l] = 0.0;
    corr_v_[contacts_[k].node_r] = corr_s_[contacts_[k].node_r] = 0.0;
  }
}

void GodunovFv::close_gaps(double dt, std::span<const double> y_old, std::span<double> y_new) {
  // A gap that is open at t_n and overlaps at t_n + dt closes at t_n + tau dt (tau from the
  // free faces' closing speed): the faces carry the free-surface flux before and the contact
  // flux after (header). The contact solution of approaching faces is compressive.
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  double* v = y_new.data() + nn;
  double* s = y_new.data() + nn + nc;
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    closing_[k] = 0;
    const Contact& c = contacts_[k];
    const double g0 = y_old[c.node_r] - y_old[c.node_l];
    const double g1 = y_new[c.node_r] - y_new[c.node_l];
    if (closed_[k] || !(g0 > 0.0) || !(g1 < 0.0)) continue;
    const double tau = g0 / (g0 - g1);                                     // in (0, 1)
    const double x_meet = y_old[c.node_l] + tau * dt * face_v_[c.node_l];  // m
    const AcousticRiemann w =
        acoustic_riemann(ext_v_[c.cell_l], ext_s_[c.cell_l], ext_z_[c.cell_l], ext_v_[c.cell_r],
                         ext_s_[c.cell_r], ext_z_[c.cell_r]);
    if (w.sigma > 0.0) {  // round-off case: they touch without load; no overlap
      y_new[c.node_l] = y_new[c.node_r] = x_meet;
      continue;
    }
    const double rest = (1.0 - tau) * dt;  // s in contact
    // Face L is the right face of cell_l, face R the left face of cell_r (the free-surface
    // stress they carried is 0).
    v[c.cell_l] += rest * (w.sigma - face_s_[c.node_l]) * inv_mass_[c.cell_l];
    s[c.cell_l] += rest * (w.v - face_v_[c.node_l]) * inv_compliance_[c.cell_l];
    v[c.cell_r] -= rest * (w.sigma - face_s_[c.node_r]) * inv_mass_[c.cell_r];
    s[c.cell_r] -= rest * (w.v - face_v_[c.node_r]) * inv_compliance_[c.cell_r];
    y_new[c.node_l] = y_new[c.node_r] = x_meet + rest * w.v;
    closing_[k] = 1;
  }
}

void GodunovFv::apply_corrections(double dt, std::span<double> y_new) const {
  // Q^{n+1} = Q_Godunov - dt/dX (F~_{j+1/2} - F~_{j-1/2}) in the conservation form of the
  // header: momentum by dsigma, strain by dv, face positions by dt dv.
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  double* x = y_new.data();
  double* v = y_new.data() + nn;
  double* s = y_new.data() + nn + nc;
  for (std::size_t j = 0; j < nc; ++j) {
    const std::size_t fl = cell_face_l_[j], fr = fl + 1;
    v[j] += dt * (corr_s_[fr] - corr_s_[fl]) * inv_mass_[j];
    s[j] += dt * (corr_v_[fr] - corr_v_[fl]) * inv_compliance_[j];
  }
  for (std::size_t i = 0; i < nn; ++i) x[i] += dt * corr_v_[i];
}

void GodunovFv::zalesak(double dt, std::span<double> y_new) {
  // Zalesak (1979) FCT: low order = the Godunov step already in y_new, antidiffusive fluxes =
  // the high-order correction fluxes on the pairs of cells that share a face; boundary faces
  // and open contacts keep the low-order flux (header).
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  std::size_t np = static_pairs_;
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    if (!closed_[k] || closing_[k]) continue;
    pairs_[np] = {static_cast<std::uint32_t>(contacts_[k].cell_l),
                  static_cast<std::uint32_t>(contacts_[k].cell_r)};
    pair_face_[np] = contacts_[k].node_l;
    pair_face2_[np] = contacts_[k].node_r;
    ++np;
  }
  const std::span<const limiters::Pair> pairs(pairs_.data(), np);
  const limiters::ZalesakOptions zo{fct_->prelimit};
  std::span<double> v = y_new.subspan(nn, nc), s = y_new.subspan(nn + nc, nc);
  const std::span<double> fm(flux_m_.data(), np), fs(flux_s_.data(), np);
  if (characteristic_) {
    // Characteristic limiting: w1 = Z v + sigma (changed only by left-going waves), w2 = Z v -
    // sigma (right-going), weights dX / c; each family's part of the correction flux is limited
    // by its own coefficient, then applied to momentum and strain (conservative either way).
    for (std::size_t j = 0; j < nc; ++j) {
      const double zv = ext_z_[j] * v[j];
      w1_[j] = zv + s[j];
      w2_[j] = zv - s[j];
    }
    for (std::size_t p = 0; p < np; ++p) {
      const std::size_t f = pair_face_[p];
      const double zsum = ext_z_[face_l_[f]] + ext_z_[face_r_[f]];
      flux_1_[p] = -0.5 * dt * corr_a_[f] * zsum;  // (dX/c) w1 of the left cell gains this, Pa s
      flux_2_[p] = -0.5 * dt * corr_b_[f] * zsum;
      fm[p] = flux_1_[p];
      fs[p] = flux_2_[p];
    }
    limiters::zalesak_limit(pairs, w1_, {}, char_mass_, fm, zalesak_work_, zo);
    limiters::zalesak_limit(pairs, w2_, {}, char_mass_, fs, zalesak_work_, zo);
    for (std::size_t p = 0; p < np; ++p) {
      const std::size_t f = pair_face_[p];
      const double c1 = flux_1_[p] != 0.0 ? fm[p] / flux_1_[p] : 0.0;  // in [0, 1]
      const double c2 = flux_2_[p] != 0.0 ? fs[p] / flux_2_[p] : 0.0;
      const double A = c1 * corr_a_[f], B = c2 * corr_b_[f];
      fm[p] = -0.5 * dt * (ext_z_[face_l_[f]] * A + ext_z_[face_r_[f]] * B);  // Pa s
      fs[p] = 0.5 * dt * (B - A);                                             // m
    }
    limiters::apply_pair_fluxes(pairs, fm, cell_mass_, v);
    limiters::apply_pair_fluxes(pairs, fs, cell_compliance_, s);
  } else {
    for (std::size_t p = 0; p < np; ++p) {
      fm[p] = dt * corr_s_[pair_face_[p]];  // Pa s: +A to m_i v_i (left cell), -A to the right
      fs[p] = dt * corr_v_[pair_face_[p]];  // m: +A to (dX/M) sigma of the left cell
    }
    limiters::zalesak_limit(pairs, v, {}, cell_mass_, fm, zalesak_work_, zo);
    limiters::apply_pair_fluxes(pairs, fm, cell_mass_, v);
    limiters::zalesak_limit(pairs, s, {}, cell_compliance_, fs, zalesak_work_, zo);
    limiters::apply_pair_fluxes(pairs, fs, cell_compliance_, s);
  }
  // Face positions move with the limited face velocity (strain and positions stay consistent).
  for (std::size_t p = 0; p < np; ++p) {
    y_new[pair_face_[p]] += fs[p];
    if (pair_face2_[p] != pair_face_[p]) y_new[pair_face2_[p]] += fs[p];
  }
  ++stats_.corrections;
}

void GodunovFv::fct_filter(double dt, std::span<const double> y_old, std::span<double> y_new) {
  // The paper's post-step filter (eqs. 5-11, limiters::fct_correct) on velocity (weights
  // rho0 dX) and stress (weights dX / M, so the strain is conserved), chain by chain.
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  const std::span<const double> mass(cell_mass_), compliance(cell_compliance_);
  const auto filter = [&](std::size_t c0, std::size_t c1, double max_c_over_dX) {
    const double eps = dt * max_c_over_dX;  // Courant number c dt / dX
    const std::size_t n = c1 - c0;
    limiters::fct_correct(y_old.subspan(nn + c0, n), y_new.subspan(nn + c0, n),
                          mass.subspan(c0, n), eps, *fct_, fct_work_);
    limiters::fct_correct(y_old.subspan(nn + nc + c0, n), y_new.subspan(nn + nc + c0, n),
                          compliance.subspan(c0, n), eps, *fct_, fct_work_);
  };
  // A separable interface closed in this step carries the wave as a bonded one does, so the
  // bodies on either side are filtered as one chain: as separate chains, the closed chain
  // ends were diffused every step and never antidiffused (fct.hpp, chain ends), at an
  // interface that a front leaves at once. A PMMA flyer on steel at 10 m/s and Courant 0.1
  // then sent a wave train of 128 % / 153 % stress over- and undershoot into the steel, where
  // the bonded scene, the same high-order step bit for bit, has 0 % / 0.9 % (a sweep of
  // unseen scenes, 2026-12-18). A body's cells follow its predecessor's (StaggeredGrid).
  for_each_joined_chains(
      grid_, [&](std::size_t k) { return closed_[k] != 0; },
      [&](std::size_t a, std::size_t b, double c_over_dX) {
        filter(grid_.chains[a].cell_begin, grid_.chains[b].cell_end, c_over_dX);
        resum_positions(a, b, y_new);
      });
  ++stats_.corrections;
}

void GodunovFv::resum_positions(std::size_t a, std::size_t b, std::span<double> y) const {
  // x_{j+1/2} = x_{j-1/2} + dX_j (1 + sigma_j / M_j) from the left face of chain a on; the
  // last face of chain b keeps its integrated position (the filter conserves the total strain
  // of the chains it filtered as one). Between two chains filtered as one (a closed contact,
  // whose cells may have exchanged strain) the next body's first face keeps its gap to the
  // face before it.
  const std::size_t sigma0 = grid_.nodes() + grid_.cells();  // offset of the stress block
  for (std::size_t c = a; c <= b; ++c) {
    const FctChain& ch = grid_.chains[c];
    const bool more = c < b;  // contact c, to chain c + 1, follows
    const double gap = more ? y[contacts_[c].node_r] - y[contacts_[c].node_l] : 0.0;  // m
    for (std::size_t j = ch.cell_begin; j < (more ? ch.cell_end : ch.cell_end - 1); ++j) {
      const std::size_t i = grid_.left_node[j];
      y[i + 1] = y[i] + grid_.cell_dX[j] + cell_compliance_[j] * y[sigma0 + j];  // m
    }
    if (more) y[contacts_[c].node_r] = y[contacts_[c].node_l] + gap;
  }
}

/// With lax_wendroff (phi = 1) the semi-discrete MUSCL slope is the jump on the downwind side
/// (slopes_with), so both traces at a face are the mean of its two cells and the Godunov flux
/// is the central one: on a uniform grid each characteristic family's Fourier mode k has the
/// eigenvalue -+i (c / dX) sin(k dX), no dissipation. One step multiplies it by R(i y) with
/// |y| <= cfl (c dt / dX = cfl at the stiffest cell), so the step is linearly stable only
/// where |R(i y)| <= 1 on [-cfl, cfl]: ssprk3 to sqrt(3) = 1.73, ssprk2 and forward Euler
/// nowhere (|R(i y)|^2 = 1 + y^4 / 4 and 1 + y^2). Measured on the flyer over 100 us: ssprk3
/// stable at 1.6, status 3 at 1.75; ssprk2 +0.3 % energy at 0.1, status 3 at 0.2 and above.
/// With FCT the filter's diffusion holds the growth back where the limiter removes the
/// antidiffusion, so such runs finished with status 0 and stress overshoots of 10-55 times
/// the largest jump (a sweep of unseen FV scenes, 2026-12-18): FCT limits a high-order step
/// that has to be stable on its own. Integrators without a stability function (implicit,
/// adaptive, PETSc's) are not checked.
std::vector<std::string> GodunovFv::integrator_warnings(const Integrator& integ,
                                                        double cfl) const {
  if (time_ != Time::semi_discrete || limiter_ != limiters::TvdLimiter::lax_wendroff) return {};
  double worst = 1.0, at = 0.0;
  constexpr int kSamples = 400;
  for (int k = 1; k <= kSamples; ++k) {
    const double y = cfl * k / kSamples;
    const auto r = integ.stability_function(std::complex<double>(0.0, y));
    if (!r) return {};
    if (std::abs(*r) > worst) worst = std::abs(*r), at = y;
  }
  if (!(worst > 1.0 + 1e-12)) return {};
  return {fmt::format(
      "{}: lax_wendroff slopes make the semi-discrete form the central scheme (eigenvalues "
      "+-i c/dX sin(k dX), no dissipation), which {} at cfl {} does not keep stable: "
      "|R(i y)| = {:.6g} per step at y = {:.3g} (R the method's stability function){}; use a "
      "TVD limiter (mc is the default without FCT), or an integrator whose stability region "
      "holds the imaginary axis to cfl (ssprk3: to sqrt(3) = 1.73)",
      limiter_where_, integ.name(), format_number(cfl), worst, at,
      fct_ ? "; the FCT filter can hold the growth back as large errors, not remove it" : "")};
}

double GodunovFv::momentum(std::span<const double> y) const {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  double p = 0;
  for (std::size_t j = 0; j < nc; ++j) p += cell_mass_[j] * y[nn + j];
  return p;
}

void GodunovFv::post_step(double t_new, double dt, std::span<const double> y_old,
                          std::span<double> y_new) {
  const bool zalesak_fct = fct_ && fct_->limiter == limiters::FctLimiter::zalesak;
  if (time_ == Time::one_step) {
    // y_new is the forward-Euler step of rhs(y_old): the Godunov update. Its faces are those of
    // the last rhs when that was the only call since the last step, at t_new - dt.
    const bool cached =
        rhs_since_post_ == 1 && std::abs(cache_t_ - (t_new - dt)) <= 1e-9 * std::max(dt, 1e-300);
    if (!cached) faces_of(y_old, false);
    // 1. Gaps that close within the step (first order, time-resolved).
    close_gaps(dt, y_old, y_new);
    // 2. Correction fluxes: limited (method.fv.limiter), or antidiffusion limited by Zalesak.
    if (limiter_ != limiters::TvdLimiter::none) {
      corrections(dt);
      if (zalesak_fct) {
        zalesak(dt, y_new);
      } else {
        apply_corrections(dt, y_new);
      }
    }
  }
  rhs_since_post_ = 0;
  // 3. The paper's post-step filter.
  if (fct_ && !zalesak_fct) fct_filter(dt, y_old, y_new);
  // 4. Contact faces: closed ones move together; an overlap (semi-discrete stages) is undone.
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    const Contact& c = contacts_[k];
    if (y_new[c.node_r] < y_new[c.node_l]) {
      const double mid = 0.5 * (y_new[c.node_l] + y_new[c.node_r]);
      y_new[c.node_l] = y_new[c.node_r] = mid;
    }
  }
  // The semi-discrete form's contact status for every stage of the next step, from the state
  // at its start (header): on stage states an implicit method's Newton perturbations flipped
  // a contact that sits on its switch (gap 0, zero interface stress) as the flyer separates.
  if (time_ == Time::semi_discrete) {
    const std::size_t nn = grid_.nodes(), nc = grid_.cells();
    for (std::size_t k = 0; k < contacts_.size(); ++k) {
      status_[k] = contact_rule(k, y_new, y_new.data() + nn, y_new.data() + nn + nc) ? 1 : 0;
    }
  }
  // 5. Momentum delivered through held ends (only held faces carry external force), Pa s.
  if (!grid_.held.empty()) impulse_ += momentum(y_new) - momentum(y_old);
}

// ---- output -------------------------------------------------------------------------------

void GodunovFv::check_state(double t, std::span<const double> y) const {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  const auto strain_ratio = [&](std::size_t j) {
    return 1.0 + y[nn + nc + j] / grid_.cell_M[j];  // J = 1 + eps, eps = sigma / M
  };
  for (std::size_t j = 0; j < nc; ++j) {
    const double ratio = strain_ratio(j);
    if (ratio < kMinLengthRatio) fail_length_ratio(grid_, "fv", j, ratio, t);
  }
  // The cells' node positions (integrated from the interface velocities) as well: in a run
  // gone unstable they can cross while the strain looks healthy (outside sweep 8: FV
  // semi-discrete, backward Euler at cfl 4 with FCT on a 700 m/s impact, cell centres out of
  // order, density 7880 kg/m^3, stresses 4x the exact range, status 0). Only checked once the
  // strain test passed, so a compression beyond the model keeps its own message.
  for (std::size_t j = 0; j < nc; ++j) {
    const std::size_t i = grid_.left_node[j];
    const double jx = (y[i + 1] - y[i]) / grid_.cell_dX[j];  // dx / dX of the nodes
    if (!(jx < kMinLengthRatio)) continue;
    const std::size_t body = static_cast<std::size_t>(grid_.cell_body[j]);
    throw NumericalError(fmt::format(
        "fv: cell {} of body '{}' (reference X = {:.6e} .. {:.6e} m) inverted at t = {:.6e} s: "
        "its nodes' positions give J = dx / dX = {:.3e} while its strain gives {:.3e}: the "
        "scheme has gone unstable (positions and strain no longer agree)",
        j - grid_.bodies[body].cell_begin, grid_.body_names[body], grid_.node_X[i],
        grid_.node_X[i + 1], t, jx, strain_ratio(j)));
  }
}

std::vector<ProfilePoint> GodunovFv::profile(std::span<const double> y) const {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  std::vector<ProfilePoint> out;
  out.reserve(nc);
  for (std::size_t j = 0; j < nc; ++j) {
    const std::size_t i = grid_.left_node[j];
    const double Xl = grid_.node_X[i], Xr = grid_.node_X[i + 1];
    const double sigma = y[nn + nc + j];
    const double strain = sigma / grid_.cell_M[j];
    ProfilePoint p;
    p.body = grid_.cell_body[j];
    p.X = 0.5 * (Xl + Xr);
    p.x = 0.5 * (y[i] + y[i + 1]);
    p.lo = Xl;
    p.hi = Xr;
    p.velocity = y[nn + j];
    p.stress = sigma;
    p.density = grid_.cell_rho0[j] / (1.0 + strain);  // kg/m^3, rho0 dX / (dX (1 + eps))
    out.push_back(p);
  }
  return out;
}

Totals GodunovFv::totals(std::span<const double> y) const {
  const std::size_t nn = grid_.nodes(), nc = grid_.cells();
  Totals t;
  for (std::size_t j = 0; j < nc; ++j) {
    const double m = cell_mass_[j], v = y[nn + j], s = y[nn + nc + j];
    t.mass += m;                                           // kg/m^2
    t.momentum += m * v;                                   // Pa s
    t.kinetic_energy += 0.5 * m * v * v;                   // J/m^2
    t.strain_energy += 0.5 * s * s * cell_compliance_[j];  // J/m^2
  }
  return t;
}

std::vector<std::string> GodunovFv::components() const {
  std::vector<std::string> c;
  c.push_back(
      fmt::format("fv: cell-centred Lagrangian finite volumes, {} cells, {} faces, exact "
                  "acoustic Riemann solver at every face",
                  grid_.cells(), grid_.nodes()));
  const std::string lim = limiters::tvd_limiter_name(limiter_);
  if (time_ == Time::one_step) {
    c.push_back(
        fmt::format("fv time: one_step wave-propagation update (LeVeque), limiter {}{}", lim,
                    limiter_ == limiters::TvdLimiter::none ? " (first-order Godunov)" : ""));
  } else {
    c.push_back(
        fmt::format("fv time: semi_discrete Godunov flux of MUSCL traces, limiter {}{}", lim,
                    limiter_ == limiters::TvdLimiter::none ? " (first order, no slopes)" : ""));
  }
  if (fct_) {
    const limiters::FctOptions& o = *fct_;
    if (o.limiter == limiters::FctLimiter::zalesak) {
      c.push_back(
          fmt::format("fct: zalesak on the face pair graph (low order Godunov, high order "
                      "limiter {}), {} variables",
                      lim, characteristic_ ? "characteristic" : "conserved"));
    } else {
      const std::string coeff =
          o.coefficients == limiters::FctCoefficients::constant
              ? fmt::format("eta1 = {}, eta2 = {}", o.diffusion, o.antidiffusion)
              : fmt::format("{} coefficients at eps = c dt / dX",
                            limiters::fct_coefficients_name(o.coefficients));
      c.push_back(
          fmt::format("fct: {} post-step filter on velocity and stress ({}, {} form), {} "
                      "chain{}",
                      limiters::fct_limiter_name(o.limiter), coeff, limiters::fct_form_name(o.form),
                      grid_.chains.size(), grid_.chains.size() == 1 ? "" : "s"));
    }
  }
  if (!contacts_.empty()) {
    c.push_back(fmt::format("contact: separable, compression only ({} interface{})",
                            contacts_.size(), contacts_.size() == 1 ? "" : "s"));
  } else if (grid_.bodies.size() > 1) {
    c.push_back("interfaces: bonded (shared faces, impedance-weighted Riemann solution)");
  }
  return c;
}

}  // namespace fctlab::fd
