#pragma once
// Shared plumbing of the SUNDIALS adapters (ARKODE: core/integrators_arkode.cpp, CVODE:
// core/integrators_cvode.cpp). Contract as in core/integrator.hpp, implemented as:
//   - construction is cheap (no SUNContext, no solver memory: `fctlab list` builds every
//     registered integrator); init() creates the context, the serial N_Vector state and the
//     solver memory;
//   - advance_to(T) evolves in ONE_STEP mode, so the observer sees every accepted step and T
//     is reached by a step, never by interpolation. Adaptive steps: the stop time is set
//     before every evolve call (DESIGN.md, Facts: otherwise the solver steps past T and
//     interpolates an unlimited state);
//   - fixed step: dt = cfl * stable step (next_fixed_step), set before each step and measured
//     from the solver's own time, so that the last step lands on T exactly (to an ulp) and
//     the solver, which takes exactly dt, cannot pass T: no stop time is set, which spares
//     ARKODE's interpolation at t_stop (a pass over four vectors per interval);
//   - fused vector operations are enabled on the serial N_Vectors (one pass per linear
//     combination instead of one per term); the explicit adapter's vectors are deferred-copy
//     vectors with compiled operations (sundials::new_deferred_vector, core/nvector_fast.cpp),
//     the other adapters' plain serial vectors with compiled operations that give the
//     packaged bits (sundials::use_exact_serial_ops);
//   - post-step (FCT): a *SetPostprocessStepFn callback calls d.post_step(t, dt, V^n, V~)
//     with V^n the previous accepted (corrected) state. Fixed steps keep it without a copy:
//     the state lives in two N_Vectors used in turn as the solver's output vector (yout,
//     which ARKODE also uses as its ycur), so during step n+1 the other one still holds the
//     output of step n, which in ONE_STEP mode is exactly ARKODE's corrected yn (measured:
//     the copy cost 5 % of an ssprk3_sundials step on FD at N = 1e5,
//     studies/bench/RESULTS.md). Adaptive steps copy the corrected state after each step
//     instead: their output at a stop time is interpolated and may differ from it by
//     round-off;
//   - C callbacks never let a C++ exception cross SUNDIALS: it is stored, the callback
//     returns an unrecoverable failure, and advance_to rethrows it; a SUNDIALS failure flag
//     becomes a NumericalError naming the time, the step and the flag name.
#include <exception>
#include <string>
#include <vector>

#include "core/integrator.hpp"
#include "core/nvector_span.hpp"

namespace fctlab {

class SundialsIntegrator : public Integrator {
 public:
  SundialsIntegrator(double cfl, SolverOptions options) : cfl_(cfl), opt_(options) {}
  void init(Discretisation& d, double t0, std::span<const double> y0) final;
  void advance_to(double t_target, StepObserver* observer) final;
  double time() const final { return t_; }
  std::span<const double> state() const final;
  IntegratorStats stats() const final { return stats_; }

 protected:
  /// Creates the solver memory for state y_ at t0 (context ctx_, tolerances abstol_ ready).
  virtual void create(double t0) = 0;
  /// Frees the solver memory (called before re-init; derived destructors call it too).
  virtual void destroy() = 0;
  /// Fixed-step mode: the step for the next step (MRI: the slow step; y is the current state).
  virtual void set_fixed_step(double h, std::span<const double> y) = 0;
  virtual int set_stop_time(double t_stop) = 0;
  /// One internal step towards tout in ONE_STEP mode; returns the SUNDIALS flag.
  virtual int evolve_one_step(double tout, double* tret) = 0;
  /// Solver counters into stats_ (steps, rejected, rhs, nonlinear/linear iterations).
  virtual void read_stats() = 0;
  virtual std::string flag_name(int flag) const = 0;
  /// True when the fixed step is cfl * max_stable_dt_nonstiff (implicit, IMEX, MRI slow).
  virtual bool step_from_nonstiff() const { return false; }
  /// True when the solver may run on sundials::use_fast_serial_ops, with deferred copies
  /// (sundials::new_deferred_vector, unless sundials::set_deferred_copies(false)). Only the explicit
  /// (ERK) adapter says yes: the Newton-Krylov solves of the implicit, IMEX and MRI adapters
  /// at a fixed step on the FD impact are sensitive to the round-off of the reductions
  /// (measured: with the four-partial-sum dot products, ark_imex's first Newton solve at the
  /// elastic limit no longer converges and the set of DIRK tables that fail changes), so they
  /// get the compiled operations with SUNDIALS' own sequential sums instead
  /// (sundials::use_exact_serial_ops): bit for bit the packaged results, 5.8x less solve time
  /// on an SDIRK run of the FD impact, whose Gram-Schmidt dot products dominated it.
  virtual bool fast_vector_ops() const { return false; }
  /// True when the postprocess callback (and so d.post_step) is registered.
  virtual bool registers_post_step() const { return properties().post_step_hook; }

  /// Called after d.post_step changed (or may have changed) the state at t: solvers that keep
  /// a second copy of the state (MRIStep's inner stepper) resynchronise it here.
  virtual void after_post_step(double t, N_Vector y) { (void)t, (void)y; }

  /// Throws std::runtime_error for a failed setup call (a programming error, not the user's).
  void check(int flag, const char* call) const;
  /// Rethrows an exception stored by a callback.
  void rethrow_pending();

  // C callbacks; user_data is the SundialsIntegrator.
  static int rhs_full(double t, N_Vector y, N_Vector ydot, void* self);
  static int rhs_nonstiff(double t, N_Vector y, N_Vector ydot, void* self);
  static int rhs_stiff(double t, N_Vector y, N_Vector ydot, void* self);
  static int post_process(double t, N_Vector y, void* self);
  /// Explicit stability limit for adaptive explicit steps: cfl * max_stable_dt(y)
  /// (nonstiff variant: cfl * max_stable_dt_nonstiff, for the explicit part of IMEX).
  static int stable_step(N_Vector y, double t, double* hstab, void* self);
  static int stable_step_nonstiff(N_Vector y, double t, double* hstab, void* self);
  /// Keeps SUNDIALS' last error message for the NumericalError text.
  static void error_handler(int code, const char* module, const char* function, char* msg,
                            void* self);

  Discretisation* d_ = nullptr;
  double cfl_;
  SolverOptions opt_;
  AdaptiveStepCap step_cap_;  ///< adaptive steps: the contact cap (core/integrator.hpp)
  sundials::Context ctx_;
  sundials::Vector y_;       ///< the state (output of evolve); swapped with y_prev_ per step
  sundials::Vector abstol_;  ///< atol * tolerance_scales
  IntegratorStats stats_;
  std::string last_error_;  ///< SUNDIALS' message of the last failure

 private:
  double t_ = 0;
  double t_target_ = 0;
  double t_prev_ = 0;           ///< time of y_prev_
  double t_solver_ = 0;         ///< the solver's own time of its last step (t_ unsnapped)
  /// V^n for the post-step: the previous output vector (fixed steps, see above) or a copy of
  /// the corrected state (adaptive steps). Same length and vector operations as y_.
  sundials::Vector y_prev_;
  std::exception_ptr pending_;
};

/// Name of a SUNDIALS return flag from one of the *GetReturnFlagName functions (which return
/// malloc'd strings), e.g. "ARK_TOO_MUCH_WORK".
std::string take_flag_name(char* malloced);

}  // namespace fctlab
