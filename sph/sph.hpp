#pragma once
// 1-D SPH for the elastic stress wave (the paper; DESIGN.md: sph/ "SPH operator"), registered
// as discretisation "sph".
//
// Particles: sph/particles.hpp. State layout [x | v | sigma | rho] (N values each, particles in
// reference order): current position (m), velocity (m/s), axial stress (Pa, tension positive),
// density (kg/m^3). The kick range of the symplectic integrators is the v block.
//
// Equations (updated Lagrangian, as the paper: kernels at the current positions x, volumes
// V_j = m_j / rho_j; G_ij = dW(|x_i - x_j|, h_ij)/dx_i, h_ij = (h_i + h_j)/2):
//   gradient    (df/dx)_i = L_i sum_j V_j (f_j - f_i) G_ij                  paper eq. (1)
//               L_i = 1 / sum_j V_j (x_j - x_i) G_ij  with gradient_correction (exact for
//               linear f; removes the 2.2 % fast wave of the cubic spline at h = 1.2 dx,
//               DESIGN.md Facts), L_i = 1 without;
//   momentum    difference: dv_i/dt = (1/rho_i) (dsigma/dx)_i                paper eq. (3)
//               symmetric:  dv_i/dt = sum_j m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2) L_ij G_ij,
//                           L_ij = (L_i + L_j)/2 (antisymmetric pair forces: momentum is
//                           conserved to round-off, with or without the correction)
//               + viscosity: - sum_j m_j Pi_ij G_ij                  Monaghan (1989, 1992)
//   stress      dsigma_i/dt = M (rho0_i / rho_i) (dv/dx)_i: the reference strain rate
//               dv/dX = (rho0/rho) dv/dx, so that sigma = M e with e = dx/dX - 1 exactly as
//               core/material.hpp defines linear_elastic (total-Lagrangian constitutive law,
//               linear where the exact solution is; with M alone it would be hypoelastic,
//               sigma = M ln(1 + e), 0.2 % off at the seed's strain 0.0038);
//   density     drho_i/dt = -rho_i (dv/dx)_i (continuity);  position dx_i/dt = v_i.
// Viscosity (Monaghan 1989, 1992; Liu & Liu 2003, ch. 4): for v_ij x_ij < 0,
//   Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij,  mu_ij = h_ij v_ij x_ij/(x_ij^2 + eta^2),
//   eta = 0.1 h_ij, c_ij and rho_ij pair means; 0 otherwise.
// Boundaries: ghost particles (sph/boundaries.hpp). Contact: sph/contact.hpp.
// Known limitation: the symmetric form has the SPH tensile instability (Swegle, Hicks &
// Attaway 1995: unstable where sigma W'' > 0; the cubic spline at h = 1.2 dx has W'' > 0 at the
// nearest neighbour), so it breaks up in tension (the flyer's reflected wave at 28 us); no
// artificial stress (Monaghan 2000) is implemented. The difference form is stable there.
// FCT (paper eqs. 5-11, limiters/fct.hpp) in post_step on v and sigma along each chain
// (particles of one body for separable interfaces, all bodies when bonded), lumped weights
// m_i for v and m_i / (rho0_i M_i) (reference volume / M) for sigma, Courant number
// eps = c dt / dx_b. Positions and densities are not corrected (rho enters only the volumes
// m/rho, and the strain it implies then differs from sigma/M by the FCT's stress correction).
// Step limit (Courant number 1): min_b dx_b / c_b; with viscosity also 2 / lambda_v, the
// forward-Euler limit of the linearised viscous damping, lambda_v = max_b 2 S_b (alpha c_b +
// 2 beta max|mu|) (Gershgorin bound; S_b = sum_j m_j h r |W'| / (rho0 (r^2 + eta^2)) of the
// reference lattice), max|mu| from the last right-hand side.
#include <memory>
#include <string>
#include <vector>

#include "core/discretisation.hpp"
#include "limiters/fct.hpp"
#include "sph/boundaries.hpp"
#include "sph/contact.hpp"
#include "sph/kernel.hpp"
#include "sph/neighbours.hpp"
#include "sph/particles.hpp"

namespace fctlab::sph {

struct SphOptions {
  enum class Form { difference, symmetric };
  std::string kernel = "cubic_spline";
  double h_over_dx = 1.2;
  Form form = Form::difference;
  bool gradient_correction = false;
  Particles::Jitter jitter;  ///< method.sph.jitter (read only when the scene gives it)
  bool viscosity = false;
  double alpha = 1.0, beta = 2.0;  ///< Monaghan viscosity coefficients (dimensionless)
  bool fct = false;
  limiters::FctOptions fct_options;

  /// Reads method.sph (always), method.viscosity and method.fct only when the scene's
  /// stabilisation uses them. Bad values throw InputError through Params.
  static SphOptions read(const Scene& scene, Params& method);
};

/// A run of particles with uniform neighbour bands (SphDiscretisation::rebuild_active).
/// `fused`: no particle of the run is the source of a ghost, so that (difference form, no
/// viscosity, no correction) its volumes, pair sums and derivatives are one blocked pass.
struct UniformRun {
  std::uint32_t begin = 0, end = 0, width = 0;
  bool fused = false;
  /// Every pair of the run has the same 1/h (the geometry reads it once, not per pair).
  bool same_h = false;
  /// One modulus and one rho0 over the run (the fused pass reads them once, not per particle).
  bool same_material = false;
};

class SphDiscretisation final : public Discretisation {
 public:
  SphDiscretisation(const Scene& scene, const SphOptions& options);

  std::string name() const override { return "sph"; }
  std::size_t size() const override { return 4 * n_; }
  std::vector<FieldRange> fields() const override;
  /// FCT reads V^n of velocity and stress; nothing else reads y_old (core/discretisation.hpp).
  std::vector<FieldRange> post_step_reads_old() const override;
  FieldRange kick_range() const override { return {"velocity", n_, n_}; }
  void initial_state(std::span<double> y) const override;
  void rhs(double t, std::span<const double> y, std::span<double> dydt) override;
  void rhs_part(double t, std::span<const double> y, std::span<double> dydt, Part part) override;
  double max_stable_dt(std::span<const double> y) const override;
  void post_step(double t_new, double dt, std::span<const double> y_old,
                 std::span<double> y_new) override;
  bool needs_post_step() const override { return options_.fct || !contact_.interfaces().empty(); }

  // IMEX / multirate split (core/discretisation.hpp): stiff = the Monaghan viscous
  // acceleration, nonstiff = everything else (the elastic kick and the drift).
  bool has_split() const override { return options_.viscosity; }
  void rhs_term(double t, std::span<const double> y, std::span<double> dydt, Term term) override;
  /// The elastic (Courant) limit min_b dx_b / c_b, without the viscous one.
  double max_stable_dt_nonstiff(std::span<const double>) const override { return dt_wave_; }
  /// Over the open interfaces whose face particles approach: gap / (v_last - v_first).
  double time_to_contact(std::span<const double> y) const override;
  /// Physical scales: positions dx_min, velocities the scene's velocity scale v, stresses
  /// rho0 c v (acoustic), densities rho0 v / c (acoustic: drho = rho0 dv / c).
  void tolerance_scales(std::span<const double> y0, std::span<double> scales) const override;

  std::vector<ProfilePoint> profile(std::span<const double> y) const override;
  Totals totals(std::span<const double> y) const override;
  std::vector<std::string> components() const override;
  /// Impulse of the velocity-prescribed ends, Pa s, accumulated in post_step as dt times the
  /// wall force of the last kick (exact for the leapfrog). Symmetric form: the discrete force
  /// of the wall ghosts (momentum balance to round-off). Difference form (not conservative):
  /// the traction of the face particles' stress.
  double boundary_impulse() const override { return impulse_; }

  // Introspection (tests, diagnostics).
  const Particles& particles() const { return p_; }
  const SphOptions& options() const { return options_; }
  const Contact& contact() const { return contact_; }
  const NeighbourList& neighbours() const { return list_; }
  const std::vector<GhostSet>& ghost_sets() const { return ghosts_; }
  /// L_i of the last right-hand side (all 1 without gradient correction).
  std::span<const double> gradient_normalisation() const { return L_; }
  /// The fixed-shape vectorised pair loops over uniform runs (rebuild_active) on or off; off,
  /// every particle takes the general gathered loop. The numbers are the same either way
  /// (tests/test_sph.cpp compares the bits); for tests and timing.
  void set_uniform_runs(bool on);
  std::size_t uniform_run_count() const { return uniform_runs_.size(); }
  std::span<const UniformRun> uniform_runs() const { return uniform_runs_; }
  /// Particles of the uniform runs that take the fused pass (no ghost sources among them).
  std::size_t fused_particle_count() const;

 private:
  using Evaluator = void (SphDiscretisation::*)(double, std::span<const double>,
                                                std::span<double>, bool, bool);
  template <bool kSymmetric, bool kCorrected, bool kViscous>
  void evaluate(double t, std::span<const double> y, std::span<double> dydt, bool kick,
                bool drift);
  /// Pair geometry at positions x (pair_r_, pair_dw_, geometry_x_), with the neighbour list's
  /// staleness check (and rebuild) in the same pass.
  void update_geometry(std::span<const double> x);
  void rebuild_active();

  SphOptions options_;
  Particles p_;
  std::size_t n_ = 0;
  bool bonded_ = false;
  std::unique_ptr<Kernel> kernel_;
  Evaluator evaluate_ = nullptr;  ///< the code path, chosen once at construction
  Evaluator evaluate_elastic_ = nullptr;  ///< the same without viscosity (the nonstiff term)
  double velocity_scale_ = 1.0;  ///< Scene::velocity_scale(), m/s (tolerance scales)

  NeighbourList list_;
  double support_radius_ = 0;  ///< largest kernel support 2 h_max, m
  std::vector<NeighbourPair> active_;  ///< pairs that interact now (contact state applied)
  /// active_ grouped by its first particle (the list is built i by i): the pairs (i, j) of
  /// particle i are active_[active_start_[i] .. active_start_[i + 1]) (n + 1 offsets)
  std::vector<std::uint32_t> active_start_;
  /// the first particle k < i paired with i (i if none): the pairs (k, i) of particle i are
  /// k = in_first_[i] .. i - 1, at active_start_[k] + i - k - 1 (bands; rebuild_active checks)
  std::vector<std::uint32_t> in_first_;
  /// Particles [begin, end) whose pairs are all (i - w, i) .. (i, i + w), band width w, with
  /// predecessors of the same band (rebuild_active): the pair sums' vectorised loop.
  std::vector<UniformRun> uniform_runs_;
  bool uniform_runs_on_ = true;  ///< set_uniform_runs
  std::size_t max_band_ = 0;     ///< largest |i - j| of an active pair (rebuild_active)
  std::vector<double> fused_volumes_;  ///< block scratch of the fused pass (V_i, m)
  std::vector<double> active_h_, active_inv_h_, pair_r_, pair_dw_;
  /// pair_r_ of the runs' pairs is read only by the correction and the viscosity; without
  /// them the runs' geometry does not store it
  bool store_pair_r_ = true;
  std::vector<GhostSet> ghosts_;
  std::vector<GhostSet*> active_ghosts_;
  Contact contact_;
  std::vector<double> L_, norm_, grad_, grad_v_, acc_visc_;  ///< per particle scratch
  std::vector<double> sym_;  ///< sigma_i / rho_i^2 (symmetric form only)
  std::vector<double> vol_;  ///< V_i = m_i / rho_i of the current right-hand side, m
  /// Positions of the last pair geometry (pair_r_, pair_dw_), m: a leapfrog step evaluates its
  /// kick and drift halves at the same positions, so the second reuses the first's geometry.
  std::vector<double> geometry_x_;
  bool geometry_valid_ = false;  ///< pair_r_, pair_dw_ belong to geometry_x_ and active_

  // Viscosity step limit.
  std::vector<double> visc_S_;  ///< S_b per body, 1/m
  mutable double mu_max_ = 0;   ///< max |mu_ij| of the last kick evaluation, m/s

  // FCT.
  struct Chain {
    std::size_t first = 0, count = 0;
    double c_over_dx = 0;  ///< max_b c_b / dx_b over the chain's bodies, 1/s
  };
  std::vector<Chain> chains_;
  std::vector<double> fct_weight_v_, fct_weight_s_;
  limiters::FctWorkspace fct_work_;

  double dt_wave_ = 0;          ///< min_b dx_b / c_b, s
  double boundary_force_ = 0;   ///< force of prescribed-velocity walls in the last kick, Pa
  double impulse_ = 0;          ///< accumulated wall impulse, Pa s
};

}  // namespace fctlab::sph
