#pragma once
// Staggered-grid Lagrangian finite differences for linear elastic waves in uniaxial strain
// (registered as discretisation "fd"). Total Lagrangian form in the reference coordinate X:
//
//   rho0 dv/dt = d sigma / dX            at nodes   (lumped mass m_i = sum of half cells, kg/m^2)
//   d sigma_j / dt = M_j (v_{j+1} - v_j) / dX_j   at cells   (M = K + 4G/3, Pa)
//   dx_i / dt = v_i                      at nodes
//
// i.e. m_i dv_i/dt = sigma_{i+1/2} - sigma_{i-1/2} (with the viscous pressure q subtracted from
// sigma when the stabilisation includes viscosity, fd/viscosity.hpp). With the built-in leapfrog
// (kick v with sigma^n, then drift x and sigma with v^{n+1}) this is the classic staggered
// leapfrog, second order, and exact at Courant number 1 on a uniform one-material grid
// (DESIGN.md, Facts; tested).
//
// State layout: [ x (all nodes) | v (all nodes) | sigma (all cells) ], chain order (left to
// right over the bodies, fd/staggered_grid.hpp). kick_range() is the v block. rhs_part() fills
// only the v block (kick) or only the x and sigma blocks (drift), so a leapfrog step costs one
// right-hand side.
//
// Ends: free (the end node feels only its one cell: traction free), fixed (v = 0 held) and
// velocity (v = V held): held nodes start at V and get dv/dt = 0.
// Interfaces: bonded = one shared node; separable = two end nodes with compression-only contact
// (fd/contact.hpp, in rhs and post_step).
//
// post_step, in this order:
//   1. boundary impulse (only with a held end): the momentum change of the step. Internal forces
//      cancel pairwise (each cell's stress enters its two nodes with opposite signs) and contact
//      forces are internal, so the only momentum the integrator adds is the reaction at held
//      nodes, whatever the integrator's stage weights;
//   2. FCT (only when the stabilisation includes fct): limiters::fct_correct on v (weights =
//      node masses) and on sigma (weights = dX / M, so the total strain is conserved) for each
//      FCT chain, eps = c dt / dX (the chain's largest); held nodes are left out of the chain;
//      bodies whose separable interface was closed in the step are one chain (fct_chains);
//   3. contact enforcement (only with separable interfaces, fd/contact.hpp step (c)).
//
// FCT and the leapfrog: paper eq. 7 diffuses with the differences of the old values V^n, which
// moves the leapfrog's grid-scale eigenvalues off the unit circle unless
// eta1 <= (1 - 2 lambda^2) / 2 (lambda = c dt / dX): eta1 = 1/8 is stable up to Courant 0.612,
// the boris_book coefficients up to 0.5 (staggered_fd.cpp, warn_fct_stability; measured and
// tested). The constructor warns; max_stable_dt does not include it (the Courant convention).
//
// Time levels: with the leapfrog the state at t_n holds x(t_n) and sigma(t_n) but v(t_n - dt/2)
// (the kick is centred at t_n); profile() reports the state as it is. At Courant 0.5 that puts
// the velocity fronts c dt / 2 = dX / 4 behind, about 0.01 % of the impact speed in the flyer's
// velocity L1 per front (tests/test_fd.cpp compares at t_n - dt/2 where it tests exactness).
//
// Courant convention: max_stable_dt = min over cells of dX / c (c dt / dX = 1); with viscosity
// the min of that and the viscous limit dX / (b + sqrt(b^2 + c^2)) of each compressing cell
// (fd/viscosity.hpp), which is the smaller one wherever a cell compresses.
//
// Materials: the stress rate uses the constant tangent modulus M = modulus(0) (linear
// elastic); a non-linear material would need modulus(strain) in the drift.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/discretisation.hpp"
#include "fd/contact.hpp"
#include "fd/staggered_grid.hpp"
#include "fd/viscosity.hpp"
#include "limiters/fct.hpp"

namespace fctlab::fd {

class StaggeredFd final : public Discretisation {
 public:
  /// Reads method.viscosity / method.fct only when the stabilisation uses them.
  StaggeredFd(const Scene& scene, Params& method);

  std::string name() const override { return "fd"; }
  std::size_t size() const override { return 2 * grid_.nodes() + grid_.cells(); }
  std::vector<FieldRange> fields() const override;
  FieldRange kick_range() const override { return {"velocity", grid_.nodes(), grid_.nodes()}; }
  void initial_state(std::span<double> y) const override;
  void rhs(double t, std::span<const double> y, std::span<double> dydt) override;
  void rhs_part(double t, std::span<const double> y, std::span<double> dydt, Part part) override;
  /// The leapfrog's kick and drift fused with their right-hand sides (core/discretisation.hpp);
  /// y_old gets only what post_step reads: v with FCT or a held end, sigma with FCT, never x.
  bool update_part(double t, double dt, std::span<double> y, std::span<double> y_old,
                   std::span<double> scratch, Part part) override;
  /// Both in one sweep over the grid (kick_drift): the bits of the two update_part calls.
  bool update_step(double t, double dt_kick, double dt, std::span<double> y,
                   std::span<double> y_old, std::span<double> scratch) override;
  double max_stable_dt(std::span<const double> y) const override;
  /// IMEX / multirate split (core/discretisation.hpp): the stiff term is the von
  /// Neumann-Richtmyer viscosity's share of the node accelerations, defined as
  /// (viscous kick) - (elastic kick) so that the two terms add up to rhs exactly, contact
  /// included; the nonstiff term is the elastic kick and the drift. Without viscosity there
  /// is no split.
  bool has_split() const override { return viscosity_.has_value(); }
  void rhs_term(double t, std::span<const double> y, std::span<double> dydt, Term term) override;
  double max_stable_dt_nonstiff(std::span<const double>) const override {
    return grid_.courant_one_dt();
  }
  /// Over the contact pairs apart (g > 0) whose end nodes approach (v_L > v_R): g / (v_L - v_R).
  double time_to_contact(std::span<const double> y) const override;
  /// Physical scales for the absolute tolerances (fill_tolerance_scales, fd/staggered_grid.hpp).
  void tolerance_scales(std::span<const double> y0, std::span<double> scales) const override;
  void post_step(double t_new, double dt, std::span<const double> y_old,
                 std::span<double> y_new) override;
  /// Reads method.fd (no keys yet): the constructor's reader, and the check of an fd block
  /// that a scene of another method carries.
  static void read_block(Params& method);
  bool needs_post_step() const override { return fct_.has_value() || !contact_.empty(); }
  /// v with FCT or a held end (its impulse), sigma with FCT: old_ below.
  std::vector<FieldRange> post_step_reads_old() const override;
  /// FCT under an explicit Runge-Kutta method: the grid-scale Courant bound (see the .cpp).
  std::vector<std::string> integrator_warnings(const Integrator& integ, double cfl) const override;
  /// A cell compressed below kMinLengthRatio of its reference length, or inverted
  /// (fd/staggered_grid.hpp), is a NumericalError.
  void check_state(double t, std::span<const double> y) const override;
  std::vector<ProfilePoint> profile(std::span<const double> y) const override;
  Totals totals(std::span<const double> y) const override;
  std::vector<std::string> components() const override;
  double boundary_impulse() const override { return impulse_; }

  const StaggeredGrid& grid() const { return grid_; }
  const SeparableContact& contact() const { return contact_; }
  /// Cell j's stress including the artificial viscosity, sigma - q (Pa), of state y.
  double effective_stress(std::span<const double> y, std::size_t j) const;
  /// Gap of separable interface k (between bodies k and k+1) in state y, m.
  double gap(std::size_t k, std::span<const double> y) const;

 private:
  struct Fct {
    limiters::FctOptions options;
    limiters::FctWorkspace work;
    /// fct_chains' ties (closed contact pairs) and their scratch.
    std::vector<std::size_t> ties;
    limiters::FctTiedWorkspace tied;
  };
  /// FCT (step 2 of post_step) on chains a .. b filtered as one: the separable interfaces
  /// between them were closed in the step. eps = c dt / dX.
  void fct_chains(std::size_t a, std::size_t b, double eps, std::span<const double> y_old,
                  std::span<double> y_new);

  StaggeredGrid grid_;
  std::optional<VnrViscosity> viscosity_;
  std::optional<Fct> fct_;
  std::string fct_where_;  ///< "file:line: method.fct", for the warnings about it
  SeparableContact contact_;
  std::vector<double> body_velocity_;  ///< initial velocity of each body, m/s
  double velocity_scale_ = 1;          ///< Scene::velocity_scale, m/s
  double impulse_ = 0;  ///< Pa s
  long full_evals_ = 0, part_evals_ = 0;
  std::vector<double> split_scratch_;  ///< elastic kick for the stiff term (sized once)
  /// The kick kernel, chosen once (with or without viscosity).
  void (StaggeredFd::*kick_)(std::span<const double>, std::span<double>) = nullptr;
  /// Which blocks of y^n post_step reads (held ends' impulse: v; FCT: v and sigma), so that
  /// update_part keeps only those (post_step_reads_old says the same).
  struct OldBlocks {
    bool velocity = true, stress = true;
  } old_;
  /// Its fused form (update_part): y, scratch for dydt, dt, v and v_old (y's and y_old's).
  void (StaggeredFd::*fused_kick_)(std::span<const double>, std::span<double>, double, double*,
                                   double*) = nullptr;
  /// The kick's node forces gathered per node (build_gather): runs [begin, end) of nodes
  /// whose cells are i-1-offset (left) and i-offset (right), and the other nodes (ends,
  /// separable interface nodes) with their cells (kNoCell: none). build_gather throws
  /// std::logic_error if some node's left cell does not come before its right one (no
  /// StaggeredGrid does that).
  struct NodeRun {
    std::size_t begin, end;
    std::ptrdiff_t offset;
    /// Node runs: 1/m of every node in the run (1/kg per m^2 of cross-section); cell runs:
    /// M/dX of every cell (Pa/m). build_gather cuts the runs where the value changes (a body
    /// of one material and spacing has one of each), so the loops read one number instead of
    /// an array: 8 B per node and per cell less (the same values, the same bits).
    double coef = 0;
  };
  struct EdgeNode {
    std::size_t node, left_cell, right_cell;
  };
  static constexpr std::size_t kNoCell = static_cast<std::size_t>(-1);
  std::vector<NodeRun> node_runs_;
  /// The cells in runs [begin, end) whose left node is j + offset (all cells): the drift's
  /// and the viscous kick's loops.
  std::vector<NodeRun> cell_runs_;
  std::vector<double> cell_stress_;  ///< sigma - q per cell (the viscous kick's scratch), Pa
  std::vector<EdgeNode> edge_nodes_;
  void build_gather();
  template <class F>
  double min_over_cells(std::span<const double> y, double init, F f) const;

  template <bool kViscous>
  void kick(std::span<const double> y, std::span<double> dydt);
  template <bool kViscous, bool kFused>
  void kick_impl(std::span<const double> y, std::span<double> dydt, double dt, double* v_new,
                 double* v_old);
  template <bool kViscous>
  const double* transmitted_stress(std::span<const double> y);
  void edge_forces(const double* sig, std::span<const double> y, double* a);
  void edge_kicks(double* a, double dt, double* v_new, double* v_old);
  template <bool kViscous>
  void kick_drift(double dt_kick, double dt, std::span<double> y, std::span<double> y_old,
                  std::span<double> scratch);
  /// kick_drift's blocks, nodes: about 5 x 4 KB of v, v_old, x, sigma, sigma_old per block,
  /// within the 32-48 KB L1 of current x86 cores.
  static constexpr std::size_t kStepBlock = 512;
  /// update_step's kernel, chosen once (with or without viscosity).
  void (StaggeredFd::*kick_drift_)(double, double, std::span<double>, std::span<double>,
                                   std::span<double>) = nullptr;
  void drift(std::span<const double> y, std::span<double> dydt) const;
  void drift_update(double dt, std::span<double> y, std::span<double> y_old) const;
  void count_evals() { stats_.rhs_evals = full_evals_ + part_evals_ / 2; }
  double momentum(std::span<const double> y) const;
};

}  // namespace fctlab::fd
