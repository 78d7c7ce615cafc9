#pragma once
// The semi-discrete operator (DESIGN.md, "Discretisation"): a state vector y of named fields,
// its right-hand side dy/dt = f(t, y), a stable step estimate, and a post-step correction where
// FCT runs. The state is seen only through spans, never as a container, so an integrator may
// keep it in a std::vector, a SUNDIALS N_Vector or a PETSc Vec (issue 2: "do not bake a serial
// std::vector into the interfaces the integrators see").
#include <algorithm>
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/params.hpp"
#include "core/registry.hpp"
#include "core/scene.hpp"

namespace fctlab {

class Integrator;  // core/integrator.hpp

/// A contiguous named range of the state vector, e.g. {"velocity", offset, n}.
struct FieldRange {
  std::string name;
  std::size_t offset = 0;
  std::size_t size = 0;
};

/// One sample of the solution, as profiles.csv writes it and diagnostics measure it.
/// A field that is not defined at this point (FD: stress at nodes) is NaN and written empty.
/// [lo, hi] is the reference interval the sample represents (its weight in the norms).
struct ProfilePoint {
  int body = 0;
  double X = 0;   ///< reference position, m
  double x = 0;   ///< current position, m
  double lo = 0, hi = 0;  ///< reference interval, m
  double velocity = std::numeric_limits<double>::quiet_NaN();  ///< m/s
  double stress = std::numeric_limits<double>::quiet_NaN();    ///< Pa, tension positive
  double density = std::numeric_limits<double>::quiet_NaN();   ///< kg/m^3
};

/// Conserved and monitored totals of a state (per unit cross-section area).
struct Totals {
  double mass = 0;             ///< kg/m^2
  double momentum = 0;         ///< kg/(m s) per m^2 ... i.e. Pa s
  double kinetic_energy = 0;   ///< J/m^2
  double strain_energy = 0;    ///< J/m^2
  double energy() const { return kinetic_energy + strain_energy; }
};

/// Counters a discretisation keeps (summary.json).
struct DiscretisationStats {
  long rhs_evals = 0;
  long corrections = 0;  ///< post-step (FCT) corrections applied
};

class Discretisation {
 public:
  virtual ~Discretisation() = default;

  virtual std::string name() const = 0;
  /// Length of the state vector.
  virtual std::size_t size() const = 0;
  /// The fields of the state vector, in layout order.
  virtual std::vector<FieldRange> fields() const = 0;
  /// Components that a partitioned (symplectic) integrator "kicks" first: the velocities.
  /// The rest ("drift": positions, stresses, densities) is advanced with the kicked velocities.
  virtual FieldRange kick_range() const = 0;
  /// Writes the initial state.
  virtual void initial_state(std::span<double> y) const = 0;
  /// dy/dt = f(t, y): writes every entry of dydt, whose contents on entry are unspecified
  /// (solvers pass buffers that held anything; the ERK adapter relies on it, see
  /// sundials::overwrite_view). The same holds for rhs_term.
  virtual void rhs(double t, std::span<const double> y, std::span<double> dydt) = 0;
  /// Which part of dy/dt a partitioned (symplectic) integrator needs.
  enum class Part { kick, drift };
  /// Only the kick (velocity) or the drift (all other) components of dy/dt need be valid on
  /// return; the default computes all of them. Solvers override it to halve the leapfrog cost.
  virtual void rhs_part(double t, std::span<const double> y, std::span<double> dydt, Part part) {
    (void)part;
    rhs(t, y, dydt);
  }
  /// The leapfrog's update of one part fused with that part's right-hand side: for every
  /// component i of the part (kick_range() for Part::kick, all the others for Part::drift)
  ///     y_old[i] = y[i];   y[i] = y[i] + dt * f_i,   f = rhs_part(t, y as on entry, part),
  /// bitwise what rhs_part followed by that loop gives; the other components of y and y_old
  /// are left as they are. The y_old[i] = y[i] may be left out outside the fields of
  /// post_step_reads_old() (y_old's only reader after a leapfrog step). `scratch` (size()
  /// entries, contents unspecified) may serve as rhs_part's dydt. Returns false, having done
  /// nothing, where the discretisation has no
  /// fused form (the default); the leapfrog then calls rhs_part and updates y itself. What
  /// it saves: writing the part of dy/dt and reading it back (fd: 56 of about 270 bytes per
  /// cell and step; studies/bench/notes.md, tenth session).
  virtual bool update_part(double t, double dt, std::span<double> y, std::span<double> y_old,
                           std::span<double> scratch, Part part) {
    (void)t, (void)dt, (void)y, (void)y_old, (void)scratch, (void)part;
    return false;
  }
  /// The leapfrog's whole step, both parts in one call: bitwise what
  ///     update_part(t, dt_kick, y, y_old, scratch, Part::kick);
  ///     update_part(t + dt, dt, y, y_old, scratch, Part::drift);
  /// give (the drift reads the kicked velocities), in one sweep over the state where the
  /// discretisation can (fd: each block of the grid kicked and drifted while in cache).
  /// Returns false, having done nothing, where it has no such form (the default).
  virtual bool update_step(double t, double dt_kick, double dt, std::span<double> y,
                           std::span<double> y_old, std::span<double> scratch) {
    (void)t, (void)dt_kick, (void)dt, (void)y, (void)y_old, (void)scratch;
    return false;
  }
  /// The largest step that is stable for forward-in-time schemes at Courant number 1, s.
  /// Integrators multiply it by their `cfl`.
  virtual double max_stable_dt(std::span<const double> y) const = 0;

  // --- Additive split for IMEX and multirate integrators (issue 4) -------------------------
  // f = f_nonstiff + f_stiff. Contract: for every (t, y),
  //   rhs_term(t, y, a, Term::nonstiff) + rhs_term(t, y, b, Term::stiff) == rhs(t, y)
  // to round-off. The stiff term is the artificial viscosity (its stable explicit step shrinks
  // like dx^2, or like dx / alpha, at fine spacing): `ark_imex` treats it implicitly and the
  // elastic terms explicitly. For `mri` the stiff term is the fast one (integrated with many
  // small inner steps per slow step): the viscosity, or, in a multi-body scene, the terms of
  // the stiffest body or contact, whichever limits the explicit step.
  // The two terms are separate calls because ARKODE evaluates them separately (the implicit
  // term many times per stage inside Newton, the explicit one once).
  enum class Term { nonstiff, stiff };
  /// True when rhs_term splits f; the defaults put everything in the nonstiff term.
  virtual bool has_split() const { return false; }
  /// One term of the split right-hand side; the default gives f in the nonstiff term, 0 in
  /// the stiff one (an IMEX method then reduces to its explicit table).
  virtual void rhs_term(double t, std::span<const double> y, std::span<double> dydt, Term term) {
    if (term == Term::nonstiff) {
      rhs(t, y, dydt);
    } else {
      for (double& v : dydt) v = 0.0;
    }
  }
  /// Both terms at once (a convenience over rhs_term).
  void rhs_split(double t, std::span<const double> y, std::span<double> f_nonstiff,
                 std::span<double> f_stiff) {
    rhs_term(t, y, f_nonstiff, Term::nonstiff);
    rhs_term(t, y, f_stiff, Term::stiff);
  }
  /// The largest forward-in-time stable step of the nonstiff term alone at Courant 1, s: the
  /// elastic-wave (Courant) limit without the viscous limit. IMEX, implicit and the slow
  /// steps of multirate integrators take `cfl` times this. Default: max_stable_dt(y).
  virtual double max_stable_dt_nonstiff(std::span<const double> y) const { return max_stable_dt(y); }
  /// The time until the nearest open separable interface closes if its two faces keep their
  /// velocities (gap / approach speed), s; infinity when none is open and approaching (the
  /// default). Adaptive integrators cap their steps with it (AdaptiveStepCap,
  /// core/integrator.hpp): bodies in free flight have a zero right-hand side away from their
  /// faces, so the error estimate is zero too, and an uncapped step grew to microseconds and
  /// carried a flyer through its target (contact is decided at step boundaries).
  virtual double time_to_contact(std::span<const double> y) const {
    (void)y;
    return std::numeric_limits<double>::infinity();
  }
  /// Typical magnitude of each state component, for the absolute tolerances of adaptive and
  /// implicit integrators (atol_i = atol * scale_i; the state mixes m, m/s, Pa, kg/m^3).
  /// Default: per field, the largest |y0| of that field, and 0 ("unknown") where the field
  /// starts at zero; the integrators then take max |f(0, y0)| * max_stable_dt(y0) over that
  /// field (for a stress field at an impact: rho c dv), or 1 if that is zero too
  /// (absolute_tolerances in core/integrator.hpp). Solvers may override it with
  /// physical scales (velocity: impact speed; stress: rho c v; position: the spacing).
  virtual void tolerance_scales(std::span<const double> y0, std::span<double> scales) const {
    for (double& s : scales) s = 0.0;
    for (const FieldRange& f : fields()) {
      double m = 0;
      for (std::size_t i = f.offset; i < f.offset + f.size && i < y0.size(); ++i)
        m = std::max(m, y0[i] < 0 ? -y0[i] : y0[i]);
      for (std::size_t i = f.offset; i < f.offset + f.size && i < scales.size(); ++i) scales[i] = m;
    }
  }
  /// Post-step hook: `y_old` is V^n, `y_new` the transported V~ on entry and the corrected
  /// V^{n+1} on exit (paper eqs. 5-10 for FCT). Also enforces constraints (contact).
  /// The default does nothing.
  virtual void post_step(double t_new, double dt, std::span<const double> y_old,
                         std::span<double> y_new) {
    (void)t_new, (void)dt, (void)y_old, (void)y_new;
  }
  /// Throws NumericalError when the state `y` at time t has left the range where the
  /// discretisation means anything (an inverted or collapsed Lagrangian cell), a failure the
  /// finite-state and energy tests do not see. Called by the run after every step (O(N));
  /// the default accepts every state.
  virtual void check_state(double t, std::span<const double> y) const { (void)t, (void)y; }
  /// The fields of y_old that post_step reads (as fields() gives them): a leapfrog step keeps
  /// y^n only on these, its other components are then unspecified. Asked once, when an
  /// integrator starts (Integrator::init), so it must not change during a run. The default:
  /// every field.
  virtual std::vector<FieldRange> post_step_reads_old() const { return fields(); }
  /// The fields of fields() with these names, in layout order (for post_step_reads_old).
  std::vector<FieldRange> fields_named(std::initializer_list<std::string_view> names) const;
  /// True when post_step changes the state (integrators that cannot call it refuse to run).
  virtual bool needs_post_step() const { return false; }
  /// Warnings about running with `integ` at Courant number `cfl` (a stability bound that the
  /// pair exceeds, say); build_simulation adds them to the scene's warnings.
  virtual std::vector<std::string> integrator_warnings(const Integrator& integ, double cfl) const {
    (void)integ, (void)cfl;
    return {};
  }
  /// Samples for profiles.csv and the error norms.
  virtual std::vector<ProfilePoint> profile(std::span<const double> y) const = 0;
  /// Mass, momentum and energy of a state.
  virtual Totals totals(std::span<const double> y) const = 0;
  /// The components this discretisation built (printed by `fctlab check`).
  virtual std::vector<std::string> components() const = 0;
  /// Total external impulse per unit area delivered through the boundaries up to the last
  /// rhs call, Pa s (for the momentum balance; 0 with free ends).
  virtual double boundary_impulse() const { return 0.0; }

  const DiscretisationStats& stats() const { return stats_; }

 protected:
  DiscretisationStats stats_;
};

/// Builds a discretisation from the scene and the `method` block (which it reads its own
/// optional blocks from: method.sph, method.viscosity, method.fct, ...).
using DiscretisationFactory =
    std::function<std::unique_ptr<Discretisation>(const Scene&, Params& method)>;
/// The registry that fd/ and sph/ fill (studies/ calls their register functions).
Registry<DiscretisationFactory>& discretisations();
/// The integrator a discretisation runs with when the scene names none (default leapfrog):
/// e.g. "fv" -> "forward_euler", its one-step wave-propagation update. Filled at registration.
std::map<std::string, std::string>& preferred_integrators();

}  // namespace fctlab
