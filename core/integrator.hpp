#pragma once
// Time integrators (DESIGN.md, "Integrator"; style 4 after MFEM's ODESolver).
//
// Contract of every integrator:
//   init(d, t0, y0)      copies y0 into the integrator's own storage (a std::vector, an
//                        N_Vector or a PETSc Vec: callers see it only as a span) and sets t = t0;
//   advance_to(T, obs)   takes steps until t == T exactly (the last steps are shortened, never
//                        overshoot, so no unlimited state is ever interpolated), calling
//                        d.post_step(t_new, dt, y_old, y_new) after every accepted step (that is
//                        where FCT runs) and then obs.on_step(...);
//   state(), time()      the current y and t.
// Fixed-step methods take dt = cfl * d.max_stable_dt(y), re-evaluated every step.
// properties() says the order, stage count, explicit or not, and whether the method is
// strong-stability-preserving (SSP: a convex combination of forward-Euler steps).
#include <complex>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/discretisation.hpp"
#include "core/params.hpp"
#include "core/registry.hpp"

namespace fctlab {

struct IntegratorProperties {
  int order = 1;
  int stages = 1;
  bool is_explicit = true;
  bool ssp = false;
  bool post_step_hook = true;  ///< d.post_step is called after each step (FCT possible)
  bool adaptive = false;       ///< error-controlled step sizes
};

struct IntegratorStats {
  long steps = 0;
  long rejected_steps = 0;
  long rhs_evals = 0;  ///< counted by the integrator (stages x steps for fixed methods);
                       ///< explicit + implicit + those of Jacobian-vector difference quotients
  long rhs_evals_explicit = 0;  ///< of the explicit (nonstiff) term, for IMEX/MRI; else = rhs_evals
  long rhs_evals_implicit = 0;  ///< of the implicit (or fast) term, incl. Newton/Krylov ones
  long nonlinear_iterations = 0;
  long linear_iterations = 0;
  long post_steps = 0;
  double last_dt = 0;
};

/// Thrown from inside a step when the run has been asked to stop (a signal, a watchdog:
/// core/run.cpp): the run ends "interrupted" as it does between steps.
struct StepInterrupted {};
/// Throws StepInterrupted if the run has been asked to stop. The SUNDIALS and PETSc adapters
/// call it before each right-hand side: a step of very many stages or Newton-Krylov
/// iterations (`-ts_ssp_nstages 1000000000`) had kept SIGINT and SIGTERM waiting for its end
/// (an outside sweep, 2026-12-18: only SIGKILL stopped it). One atomic load.
void throw_if_interrupted();

/// Called after each accepted step; may throw (NumericalError, interruption) to stop the run.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void on_step(double t, double dt, long step, std::span<const double> y) = 0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  virtual IntegratorProperties properties() const = 0;
  virtual void init(Discretisation& d, double t0, std::span<const double> y0) = 0;
  virtual void advance_to(double t_target, StepObserver* observer) = 0;
  virtual double time() const = 0;
  virtual std::span<const double> state() const = 0;
  virtual IntegratorStats stats() const = 0;
  /// The linear stability function R(z) of one fixed step (y_{n+1} = R(h lambda) y_n on
  /// y' = lambda y) for methods that have one, explicit Runge-Kutta; nullopt for the others
  /// (the leapfrog is a partitioned method, implicit and adaptive ones are not checked this
  /// way). Discretisation::integrator_warnings uses it for Courant bounds.
  virtual std::optional<std::complex<double>> stability_function(std::complex<double>) const {
    return std::nullopt;
  }
};

/// Base of the built-in fixed-step methods: owns y in a std::vector and implements
/// advance_to() with the Courant-number step rule; derived classes implement step().
class FixedStepIntegrator : public Integrator {
 public:
  explicit FixedStepIntegrator(double cfl) : cfl_(cfl) {}
  void init(Discretisation& d, double t0, std::span<const double> y0) override;
  void advance_to(double t_target, StepObserver* observer) override;
  double time() const override { return t_; }
  std::span<const double> state() const override { return y_; }
  IntegratorStats stats() const override { return stats_; }

 protected:
  /// Advance y_ from t_ by dt (without the post-step hook, which advance_to calls). On
  /// return y_ holds y^{n+1} and y_old_ y^n, which the post-step reads (the leapfrog keeps it
  /// only on the fields the post-step reads: Discretisation::post_step_reads_old): the Runge-Kutta
  /// methods build y^{n+1} in y_old_ (their stage buffer) and swap the two vectors, so no
  /// step copies the state unless it updates y_ in place (the leapfrog). The swap exchanges
  /// buffers: state() is valid until the next advance_to.
  virtual void step(double dt) = 0;
  /// dydt = f(t, y) and count it.
  void eval(double t, std::span<const double> y, std::span<double> dydt);

  Discretisation* d_ = nullptr;
  double cfl_;
  double t_ = 0;
  std::vector<double> y_, y_old_;
  IntegratorStats stats_;
};

/// Options that the SUNDIALS and PETSc adapters read from `method.integrator` (each with a
/// default and doc string, core/params.hpp). Fixed step (`adaptive: false`) takes
/// dt = cfl * stable step; `adaptive: true` lets the solver's error control choose dt with
/// rtol and atol (atol relative to Discretisation::tolerance_scales). In fixed-step mode the
/// tolerances still set the Newton convergence test of implicit methods.
struct SolverOptions {
  bool adaptive = false;
  double rtol = 1e-6;
  double atol = 1e-8;
  int krylov_dim = 20;  ///< GMRES subspace (implicit methods)
};
/// Reads adaptive/rtol/atol (and krylov_dim when `implicit`). `adaptive_default` is the
/// default of `adaptive`.
SolverOptions read_solver_options(Params& block, bool implicit, bool adaptive_default = false);

/// atol_i = atol * scale_i with the scales of d.tolerance_scales(y0), where a zero scale
/// (a field that starts at zero) is replaced by max over its field of |f(t0, y0)| times
/// d.max_stable_dt(y0) (the change in one stable step), and by 1 if that is zero too.
std::vector<double> absolute_tolerances(Discretisation& d, double t0, std::span<const double> y0,
                                        double atol);

/// The fixed-step rule shared by every fixed-step integrator (built-in, ARKODE, PETSc):
/// dt = cfl * dt_stable, except that the last step before `t_target` takes the remainder when
/// it fits and the last two split the remainder evenly (no sliver steps). Throws
/// NumericalError (naming t and the step) when dt is not finite/positive or collapses.
double next_fixed_step(double cfl, double dt_stable, double t, double t_target, long step);

/// The largest step an adaptive integrator may take next, s (infinity: no limit). While a
/// separable interface is open and closing (Discretisation::time_to_contact): the time to its
/// closing, but at least one elastic stable step (max_stable_dt_nonstiff), so that a flyer in
/// free flight, whose error estimate is zero, lands at the impact within one stable step (as a
/// fixed-step run does) instead of stepping through it; and the step after such a cap one
/// stable step, since the error controller's next step still comes from the free flight
/// (measured: adaptive PETSc RK and ARKODE DIRK took the flyer 1 mm before its target
/// through it in 4-5 steps, velocity L1 26 m/s instead of 1.4, status 0; capped only to the
/// closing, SPH's next step made the state non-finite).
class AdaptiveStepCap {
 public:
  double next(const Discretisation& d, std::span<const double> y);

 private:
  bool closing_ = false;  ///< the last cap came from a closing contact
};

/// True when t is t_target to a few ulps of the time scale ("already there").
bool reached(double t, double t_target);

/// Builds an integrator from the `method.integrator` block (it reads its own options).
using IntegratorFactory = std::function<std::unique_ptr<Integrator>(Params& block, double cfl)>;
/// Every registered integrator; the built-ins are always there, issue 4 adds SUNDIALS/PETSc.
Registry<IntegratorFactory>& integrators();

/// Builds the named integrator with default options (for `fctlab list` and tests).
std::unique_ptr<Integrator> make_integrator(const std::string& name, double cfl);

}  // namespace fctlab
