#pragma once
// Cell-centred Lagrangian finite volumes with the exact acoustic Riemann solver at every face
// (registered as discretisation "fv"; issue 7): Godunov's method and LeVeque's wave-propagation
// high-resolution form with a TVD limiter (what Clawpack does), for the linear-elastic scenes.
//
// Equations, in the reference coordinate X (total Lagrangian, stress positive in tension), in
// conservation form for the momentum rho0 v and the strain eps = sigma / M of each cell j:
//     rho0 dX_j dv_j/dt     = sigma_{j+1/2} - sigma_{j-1/2}        (Pa)
//     (dX_j / M_j) dsigma_j/dt = v_{j+1/2} - v_{j-1/2}             (m/s)
//     dx_{j+1/2}/dt          = v_{j+1/2}                           (face positions)
// with the face values from the exact Riemann solution (fd/fv_riemann.hpp). The face positions
// integrate the same face velocities as the strain, so x_{j+1/2} - x_{j-1/2} = dX_j (1 + eps_j)
// holds to round-off (the density of the profile is rho0 / (1 + eps)).
//
// Mesh and boundaries are the staggered grid's (fd/staggered_grid.hpp): its cells are the
// finite volumes, its nodes the faces. A separable interface has two faces (the left body's
// last node L and the right body's first node R, each with its own position); a bonded one
// shares one face; an end node is a boundary face; `held` nodes carry a prescribed velocity;
// `chains` are the FCT segments.
//
// Faces, ghost cells and the contact rule (every step, from the state at its start):
//   * each body end has two ghost cells (LeVeque 2002, Ch. 7): free end, or an open separable
//     contact: the mirror (v, -sigma) of the two inner cells (sigma* = 0); velocity V (fixed:
//     0): (2V - v, sigma) (v* = V); closed contact: copies of the neighbour body's two cells, so
//     that the faces L and R compute the same solution, bit for bit (momentum exact);
//   * the face values are then overwritten with the exact boundary values (free: sigma = 0,
//     held: v = V), so that momentum and the held velocity are exact to the last bit;
//   * a separable interface is closed iff its gap x_R - x_L <= 0 and its contact Riemann
//     solution is compressive (sigma* <= 0); otherwise both faces are free surfaces. The
//     semi-discrete form decides it at step boundaries (initial state: on each state until
//     the first step ends) and keeps it for every stage, as the FD contact does
//     (fd/contact.hpp): on stage states an implicit method's Newton perturbations flipped a
//     contact sitting on its switch as the flyer separates, and every DIRK table then failed
//     to converge with FCT (tests/test_integrator_flyer.cpp). Open faces
//     approach iff the contact solution would be compressive (v*_R,free - v*_L,free =
//     sigma*_contact (Z_L + Z_R) / (Z_L Z_R)), so a closing gap always closes in compression.
//     In the one-step scheme a gap that closes within a step (overlap at its end) is resolved
//     in time: the two faces carry the free-surface flux for the fraction tau of the step before
//     they meet and the contact flux after (first order there), and both end the step at the
//     same position.
//
// Two time-discretisations, `method.fv.time`:
//   one_step (default): the wave-propagation update (LeVeque 2002, Ch. 6, high-resolution
//     methods for linear systems; Ch. 9 for heterogeneous media)
//         Q^{n+1} = Q^n - dt/dX (A+dQ_{j-1/2} + A-dQ_{j+1/2}) - dt/dX (F~_{j+1/2} - F~_{j-1/2}),
//         F~ = 1/2 sum_p |s_p| (1 - |s_p| dt/dX) W~_p,   W~_p = phi(theta_p) W_p,
//     is a one-step method for the given dt, so it runs as "its own step": rhs() is Godunov's
//     semi-discrete operator (face values from the cell averages), whose forward-Euler step is
//     exactly the first-order Godunov update (the fluctuation terms above), and post_step()
//     adds the correction fluxes F~ computed from y_old and dt. The integrator thus supplies the
//     step size (cfl x max_stable_dt, landing on the output times) and the Godunov predictor;
//     this needs an integrator whose step is exactly y_new = y_old + dt rhs(t, y_old), i.e.
//     forward_euler. Any other integrator is refused when the scene is read (InputError at
//     method.fv.time, naming the fix), because a Runge-Kutta combination of stages plus the
//     correction is not the wave-propagation scheme (and the correction is already second
//     order in time). post_step reuses the faces of that one rhs call (it checks that exactly
//     one rhs, at t_new - dt, came since the last step, and recomputes them from y_old
//     otherwise), so a step costs one face sweep plus the correction sweep.
//     Courant 1 (c dt / dX = 1) makes F~ vanish and Godunov exact (tested).
//   semi_discrete: rhs() is Godunov's flux of MUSCL traces, q_j +- 1/2 (s1 r1 + s2 r2), with
//     the characteristic slopes limited by the same phi (LeVeque 2002, Ch. 6: the slope-limiter
//     form, slope phi(theta) Delta on the downwind side of the upwind cell, is the flux-limiter
//     method), for the registered Runge-Kutta integrators (ssprk2, ssprk3, and any other that
//     calls rhs); lax_wendroff (phi = 1) gives the central second-order slopes, none no slopes
//     (then rhs is the one-step mode's Godunov operator, bit for bit). post_step() runs the
//     FCT filter (if asked), keeps contact faces from overlapping and books the boundary
//     impulse. The SSP methods keep the TVD property of the forward-Euler step, which holds for
//     cfl <= 1/2: forward_euler itself is accepted (with a warning above cfl 0.5, where it
//     blows up: measured at 0.75), leapfrog runs too (it is not SSP: measured 0.1 % ringing).
//
// Waves and the limiter (one_step). At every face the Riemann solution gives a left-going wave
// W1 = a (1, Z_l) (speed -c_l, into the left cell) and a right-going one W2 = b (1, -Z_r)
// (speed +c_r, into the right cell). theta_p is transmission-based (Fogarty & LeVeque, J.
// Acoust. Soc. Am. 106 (1999) 17): the upwind face's wave of the same family (for W1 the face
// to the right, for W2 the face to the left) is decomposed into this face's eigenvectors, and
// its part in family p divided by this face's strength: theta_1 = (Z_u + Z_r) / (Z_l + Z_r)
// a_u / a, theta_2 = (Z_w + Z_l) / (Z_l + Z_r) b_w / b, Z_u, Z_w the impedances of the cells
// the upwind waves entered; in one material the plain ratio of strengths. (The ratio of
// velocity strengths alone oscillated by several times the jump at an impedance ratio of 400:
// tests/test_fv.cpp, FvBonded.) The correction flux of a face, written as
// corrections (dv, dsigma) of its face velocity and stress (F~ = -(dv, dsigma) in the
// conservation form above), is
//     dv     = 1/2 [ -(1 - nu_l) phi1 a + (1 - nu_r) phi2 b ],
//     dsigma = 1/2 [ -(1 - nu_l) phi1 Z_l a - (1 - nu_r) phi2 Z_r b ],   nu = c dt / dX,
// (each wave's "f-wave" s W is the jump of (-v, -sigma) across it, which is what makes this
// conservative at material interfaces too: the f-wave form, LeVeque 2002, Ch. 15, and Bale,
// LeVeque, Mitran & Rossmanith, SIAM J. Sci. Comput. 24 (2002) 955). Free faces keep
// dsigma = 0 and held faces dv = 0.
//
// FCT (`stabilisation: fct`, read with the FD solver's method.fct keys, limiters/fct_params.hpp):
//   * limiter zalesak (one_step only): Zalesak's FCT with Godunov's flux as the low-order flux
//     and the wave-propagation flux of method.fv.limiter (default lax_wendroff: phi = 1) as the
//     high-order one. The antidiffusive fluxes are the correction fluxes, on the pair graph of
//     the faces between two cells (interior faces, bonded faces, closed contacts), limited by
//     limiters::zalesak_limit against the bounds of the low-order (Godunov) solution, as the
//     FCT module's chain form does. `method.fv.zalesak_variables` says in which variables:
//       characteristic (default): w1 = Z v + sigma and w2 = Z v - sigma (Pa), weights dX / c;
//         in one material a left-going wave changes only w1 and a right-going one only w2, so
//         each face's family parts A (left-going) and B (right-going) are limited on their
//         own, against the bounds of w1 and w2 (pair flux -dt A (Z_l + Z_r)/2, resp. B), and
//         the limited parts C1 A, C2 B are applied to momentum and strain as above
//         (conservative, whatever the coefficients);
//       conserved: dt dsigma on the momentum (masses rho0 dX) and dt dv on the strain (weights
//         dX / M), velocity and stress limited separately as the post-step filters do. Limiting
//         the two coupled fields separately lets the next Godunov step mix them into new
//         extrema: measured on the flyer, over/undershoot 0.4-0.9 % of the jump, against 0 with
//         the characteristic variables.
//     Boundary faces and open contact faces have one cell only, not a pair: they keep the
//     low-order flux (first order there; adding their correction unlimited was measured to
//     change L1 by < 0.01 % and to add a 0.13 % undershoot). The eta / coefficients / form keys
//     of method.fct do not enter (no diffusion step); prelimit does.
//   * limiter boris_book | widened: the paper's post-step filter (limiters::fct_correct, eqs.
//     5-11, lumped masses rho0 dX for v, dX / M for sigma, eps = c dt / dX) applied after the
//     method.fv.limiter step (default lax_wendroff), chain by chain, as the paper does on SPH;
//     in either time mode. The interior face positions are then re-summed from the strains.
//   With fct, method.fv.limiter defaults to lax_wendroff (the high-order step FCT corrects);
//   without, to mc.
//
// Stabilisation `viscosity` is refused: the upwinding of the Riemann solver is this scheme's
// dissipation.
//
// State layout: [ x (all faces = grid nodes) | v (all cells) | sigma (all cells) ]; kick_range
// is the v block. max_stable_dt = min over cells of dX / c (Courant number 1). No allocation in
// the time loop: every work array is sized in the constructor (the FCT workspaces on their
// first use).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/discretisation.hpp"
#include "fd/staggered_grid.hpp"
#include "limiters/fct.hpp"
#include "limiters/tvd.hpp"

namespace fctlab::fd {

class GodunovFv final : public Discretisation {
 public:
  enum class Time { one_step, semi_discrete };
  /// The method.fv block as read (its Params view for messages about its keys).
  struct FvBlock {
    Params params;
    std::string limiter_name;
    limiters::TvdLimiter limiter;
    Time time;
    bool characteristic;
  };
  /// Reads method.fv (defaults: limiter mc, or lax_wendroff when `fct`); the constructor's
  /// reader, and the check of an fv block that a scene of another method carries.
  static FvBlock read_block(Params& method, bool fct);

  /// Reads method.fv (and method.fct when the stabilisation includes fct).
  GodunovFv(const Scene& scene, Params& method);

  std::string name() const override { return "fv"; }
  std::size_t size() const override { return grid_.nodes() + 2 * grid_.cells(); }
  std::vector<FieldRange> fields() const override;
  FieldRange kick_range() const override { return {"velocity", grid_.nodes(), grid_.cells()}; }
  void initial_state(std::span<double> y) const override;
  void rhs(double t, std::span<const double> y, std::span<double> dydt) override;
  double max_stable_dt(std::span<const double> y) const override;
  /// Over the contacts apart (face gap > 0) whose face cells approach: gap / (v_l - v_r).
  double time_to_contact(std::span<const double> y) const override;
  /// Physical scales for the absolute tolerances (fill_tolerance_scales, fd/staggered_grid.hpp).
  void tolerance_scales(std::span<const double> y0, std::span<double> scales) const override;
  void post_step(double t_new, double dt, std::span<const double> y_old,
                 std::span<double> y_new) override;
  bool needs_post_step() const override;
  /// A cell whose strain puts it below kMinLengthRatio of its reference length (J = 1 + eps,
  /// the J its density uses) is a NumericalError (fd/staggered_grid.hpp).
  void check_state(double t, std::span<const double> y) const override;
  std::vector<ProfilePoint> profile(std::span<const double> y) const override;
  Totals totals(std::span<const double> y) const override;
  std::vector<std::string> components() const override;
  double boundary_impulse() const override { return impulse_; }
  /// The semi-discrete form with lax_wendroff slopes is the central scheme: warns when the
  /// integrator's stability region leaves out its eigenvalues (below, at the definition).
  std::vector<std::string> integrator_warnings(const Integrator& integ, double cfl) const override;

  const StaggeredGrid& grid() const { return grid_; }
  limiters::TvdLimiter limiter() const { return limiter_; }
  Time time_mode() const { return time_; }
  /// Gap of separable interface k (between bodies k and k+1) in state y, m.
  double gap(std::size_t k, std::span<const double> y) const;
  /// True when separable interface k was closed at the last rhs evaluation.
  bool contact_closed(std::size_t k) const { return closed_[k] != 0; }

 private:
  /// One end of a body that is not bonded to the next one: what its two ghost cells hold.
  struct End {
    enum class Kind { free, held, contact };
    Kind kind = Kind::free;
    double velocity = 0;             ///< m/s (held)
    std::size_t contact = 0;         ///< separable interface index (contact)
    std::size_t node = 0;            ///< the end face
    std::size_t in0 = 0, in1 = 0;    ///< the inner cells, next to the face first
    std::size_t out0 = 0, out1 = 0;  ///< contact: the neighbour body's cells, the same order
    std::size_t g0 = 0, g1 = 0;      ///< the ghost cells (extended index), next to the face first
    std::size_t ghost_face = 0;      ///< the face between the two ghost cells
  };
  /// A separable interface: faces L and R, cells next to them.
  struct Contact {
    std::size_t node_l = 0, node_r = 0;  ///< faces (grid nodes)
    std::size_t cell_l = 0, cell_r = 0;  ///< the left body's last, the right body's first cell
  };

  StaggeredGrid grid_;
  limiters::TvdLimiter limiter_ = limiters::TvdLimiter::mc;
  Time time_ = Time::one_step;
  bool characteristic_ = true;
  std::string limiter_where_;  ///< "file:line: method.fv.limiter", for the warnings about it
  std::optional<limiters::FctOptions> fct_;
  limiters::FctWorkspace fct_work_;
  limiters::ZalesakWorkspace zalesak_work_;
  double velocity_scale_ = 1;  ///< Scene::velocity_scale, m/s
  std::vector<double> body_velocity_;  ///< m/s

  // Per cell (extended: real cells 0 .. nc-1, then 4 ghost cells per body).
  std::vector<double> ext_v_, ext_s_;                   ///< velocity m/s, stress Pa
  std::vector<double> ext_z_;                           ///< impedance rho0 c, Pa s/m
  std::vector<double> ext_c_over_dX_;                   ///< 1/s
  std::vector<double> slope1_, slope2_;                 ///< MUSCL slopes (semi_discrete), m/s
  std::vector<std::size_t> cell_face_l_, cell_face_r_;  ///< faces of an extended cell
  std::vector<double> cell_mass_;                       ///< rho0 dX, kg/m^2
  std::vector<double> cell_compliance_;                 ///< dX / M, m/Pa
  std::vector<double> inv_mass_;                        ///< 1 / (rho0 dX), m^2/kg
  std::vector<double> inv_compliance_;                  ///< M / dX, Pa/m
  // Per face (real faces 0 .. nn-1 = grid nodes, then 2 ghost faces per body).
  std::vector<std::size_t> face_l_, face_r_;  ///< extended cells on either side
  std::vector<std::size_t> up1_, up2_;        ///< upwind faces of the left-/right-going waves
  std::vector<double> wave_a_, wave_b_;       ///< wave strengths, m/s
  std::vector<double> face_v_, face_s_;       ///< face velocity m/s, stress Pa
  std::vector<double> corr_v_, corr_s_;       ///< one-step corrections dv (m/s), dsigma (Pa)
  std::vector<double> corr_a_, corr_b_;       ///< their family parts A, B (header), m/s
  std::vector<End> ends_;
  std::vector<Contact> contacts_;
  std::vector<std::uint8_t> closed_, closing_;  ///< per contact: closed / closing this step
  /// Semi-discrete form: per contact the status (1 closed, 0 open) decided at the last step
  /// boundary and kept for every stage of the step; -1 before the first (initial_state).
  mutable std::vector<std::int8_t> status_;
  // Zalesak pair graph.
  std::vector<limiters::Pair> pairs_;
  std::vector<std::size_t> pair_face_, pair_face2_;  ///< faces of each pair (face2: contact R)
  std::size_t static_pairs_ = 0;
  std::vector<double> flux_m_, flux_s_, flux_1_, flux_2_;
  std::vector<double> w1_, w2_, char_mass_;  ///< characteristic variables (Pa), dX / c (s)

  double impulse_ = 0;       ///< Pa s
  double cache_t_ = 0;       ///< time of the last rhs
  long rhs_since_post_ = 0;  ///< rhs calls since the last post_step

  /// The contact rule for contact k on positions x and cell values v, s (cells of the grid).
  bool contact_rule(std::size_t k, std::span<const double> x, const double* v,
                    const double* s) const;
  void decide_contacts(std::span<const double> x);
  void fill_ghosts();
  void solve_faces();
  void reconstruct_and_solve();
  void apply_face_bcs(std::vector<double>& fv, std::vector<double>& fs, double scale) const;
  /// Waves and face values of state y (fills the extended cells, decides the contacts).
  void faces_of(std::span<const double> y, bool slopes);
  void corrections(double dt);
  template <class Phi>
  void corrections_with(double dt, Phi phi);
  template <class Phi>
  void slopes_with(Phi phi);
  void close_gaps(double dt, std::span<const double> y_old, std::span<double> y_new);
  void apply_corrections(double dt, std::span<double> y_new) const;
  void zalesak(double dt, std::span<double> y_new);
  void fct_filter(double dt, std::span<const double> y_old, std::span<double> y_new);
  /// Face positions from the strains over chains a .. b, filtered as one (fct_filter).
  void resum_positions(std::size_t a, std::size_t b, std::span<double> y) const;
  double momentum(std::span<const double> y) const;
};

}  // namespace fctlab::fd
