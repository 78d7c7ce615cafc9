#include "core/sundials_integrator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "core/errors.hpp"

namespace fctlab {

std::string take_flag_name(char* malloced) {
  std::string s = malloced ? malloced : "unknown flag";
  std::free(malloced);
  return s;
}

void SundialsIntegrator::check(int flag, const char* call) const {
  if (flag < 0) {
    throw std::runtime_error(
        fmt::format("integrator {}: {} failed: {} ({})", name(), call, flag_name(flag), flag));
  }
}

void SundialsIntegrator::rethrow_pending() {
  if (pending_) {
    auto e = pending_;
    pending_ = nullptr;
    std::rethrow_exception(e);
  }
}

void SundialsIntegrator::init(Discretisation& d, double t0, std::span<const double> y0) {
  destroy();
  d_ = &d;
  t_ = t_prev_ = t_target_ = t_solver_ = t0;
  stats_ = {};
  step_cap_ = {};
  pending_ = nullptr;
  if (!ctx_) {
    SUNContext c = nullptr;
    // SUNDIALS 6.4 built with MPI: the argument is a pointer to a communicator, or NULL for
    // none (DESIGN.md, Facts); the serial adapters need none.
    if (SUNContext_Create(nullptr, &c) != 0 || !c) throw std::runtime_error("SUNContext_Create failed");
    ctx_.reset(c);
  }
  const auto n = static_cast<sunindextype>(y0.size());
  if (fast_vector_ops() && sundials::deferred_copies()) {
    // Compiled vector operations, fused ones included, and deferred copies: ERKStep's
    // whole-state copies (four per step) mostly never happen (core/nvector_fast.cpp).
    y_.reset(sundials::new_deferred_vector(n, ctx_.get()));
    if (!y_) throw std::runtime_error("new_deferred_vector failed");
    abstol_.reset(N_VClone(y_.get()));
    if (!abstol_) throw std::runtime_error("N_VClone failed");
  } else {
    y_.reset(N_VNew_Serial(n, ctx_.get()));
    abstol_.reset(N_VNew_Serial(n, ctx_.get()));
    if (!y_ || !abstol_) throw std::runtime_error("N_VNew_Serial failed");
    // Fused vector operations (N_VLinearCombination, N_VScaleAddMulti, ...) in one pass over
    // the data instead of SUNDIALS' fallback of one N_VScale plus one N_VLinearSum per term:
    // an s-stage ERK step otherwise streams its stage vectors s(s+1)/2 extra times (measured,
    // studies/bench/RESULTS.md). Every vector the solver clones from y_ inherits the setting.
    if (N_VEnableFusedOps_Serial(y_.get(), SUNTRUE) != 0)
      throw std::runtime_error("N_VEnableFusedOps_Serial failed");
    if (fast_vector_ops()) {
      sundials::use_fast_serial_ops(y_.get());
    } else if (sundials::compiled_exact_ops()) {
      sundials::use_exact_serial_ops(y_.get());  // the packaged bits, compiled
    }
  }
  std::copy(y0.begin(), y0.end(), sundials::view(y_.get()).begin());
  const std::vector<double> atol = absolute_tolerances(d, t0, y0, opt_.atol);
  std::copy(atol.begin(), atol.end(), sundials::view(abstol_.get()).begin());
  y_prev_.reset(N_VClone(y_.get()));  // a clone: the same (fused, fast) vector operations
  if (!y_prev_) throw std::runtime_error("N_VClone failed");
  std::copy(y0.begin(), y0.end(), sundials::view(y_prev_.get()).begin());
  create(t0);
}

std::span<const double> SundialsIntegrator::state() const {
  if (!y_) return {};
  return sundials::const_view(y_.get());
}

void SundialsIntegrator::advance_to(double t_target, StepObserver* observer) {
  if (!d_) throw std::logic_error("advance_to before init");
  while (!reached(t_, t_target)) {
    t_target_ = t_target;
    if (!opt_.adaptive) {
      // Fixed step, measured from the solver's own time t_solver_ (t_ is snapped to t_target
      // at the end of an interval, the solver's tn may be an ulp off): the last step is
      // h = t_target - t_solver_, and tn + h == t_target exactly whenever that subtraction is
      // exact (Sterbenz: t_solver_ >= t_target / 2, and always from t = 0), else within an
      // ulp. The solver takes exactly h in ONE_STEP mode, so it cannot step past t_target
      // and no stop time is needed; setting one would make ARKODE interpolate the output at
      // t_stop (an extra pass over four vectors every step that ends an interval).
      const auto y = sundials::const_view(y_.get());
      const double stable = step_from_nonstiff() ? d_->max_stable_dt_nonstiff(y) : d_->max_stable_dt(y);
      set_fixed_step(next_fixed_step(cfl_, stable, t_solver_, t_target, stats_.steps), y);
    } else {
      // Adaptive steps choose their own h: the stop time keeps them from stepping past
      // t_target and interpolating an unlimited state (DESIGN.md, Facts), and from stepping
      // over a contact that closes (AdaptiveStepCap). A stop time, not SetMaxStep: ARKODE
      // applies a new maximum step only to the step after the next, a stop time at once.
      const double cap = step_cap_.next(*d_, sundials::const_view(y_.get()));
      const double t_cap = t_ + cap;  // s; infinite without a closing contact
      const double t_stop = t_cap < t_target && !reached(t_cap, t_target) ? t_cap : t_target;
      check(set_stop_time(t_stop), "SetStopTime");
    }
    // Fixed steps: the current state becomes V^n of the step (y_prev_) and the other vector
    // the solver's output; ARKODE writes only its own vectors and yout during a step, so
    // y_prev_ is untouched until the post-step reads it (header, "post-step").
    if (!opt_.adaptive) std::swap(y_, y_prev_);
    double tret = t_;
    const int flag = evolve_one_step(t_target, &tret);
    rethrow_pending();
    read_stats();
    if (flag < 0) {
      // (the step size it failed with is in SUNDIALS' own text; before any accepted step
      // there is no last one to name)
      const std::string done =
          stats_.steps > 0 ? fmt::format("after {} accepted steps, the last of dt = {:.3e} s",
                                         stats_.steps, stats_.last_dt)
                           : std::string("in its first step");
      throw NumericalError(fmt::format("integrator {} failed at t = {:.6e} s ({}): {} ({}){}{}",
                                       name(), t_, done, flag_name(flag), flag,
                                       last_error_.empty() ? "" : ": ", last_error_));
    }
    t_solver_ = tret;
    const double t_new = reached(tret, t_target) ? t_target : tret;
    stats_.last_dt = t_new - t_;
    t_ = t_new;
    if (observer) observer->on_step(t_, stats_.last_dt, stats_.steps, sundials::const_view(y_.get()));
  }
  t_ = t_target;
}

namespace {
SundialsIntegrator& self_of(void* p) { return *static_cast<SundialsIntegrator*>(p); }
}  // namespace

// The callbacks are static members so that they reach the protected state; a C++ exception
// must not unwind through SUNDIALS' C frames: store it and return an unrecoverable error (-1).
int SundialsIntegrator::rhs_full(double t, N_Vector y, N_Vector ydot, void* p) {
  auto& s = self_of(p);
  try {
    throw_if_interrupted();
    s.d_->rhs(t, sundials::const_view(y), sundials::overwrite_view(ydot));
    return 0;
  } catch (...) {
    s.pending_ = std::current_exception();
    return -1;
  }
}

int SundialsIntegrator::rhs_nonstiff(double t, N_Vector y, N_Vector ydot, void* p) {
  auto& s = self_of(p);
  try {
    throw_if_interrupted();
    s.d_->rhs_term(t, sundials::const_view(y), sundials::overwrite_view(ydot), Discretisation::Term::nonstiff);
    return 0;
  } catch (...) {
    s.pending_ = std::current_exception();
    return -1;
  }
}

int SundialsIntegrator::rhs_stiff(double t, N_Vector y, N_Vector ydot, void* p) {
  auto& s = self_of(p);
  try {
    throw_if_interrupted();
    s.d_->rhs_term(t, sundials::const_view(y), sundials::overwrite_view(ydot), Discretisation::Term::stiff);
    return 0;
  } catch (...) {
    s.pending_ = std::current_exception();
    return -1;
  }
}

// After each accepted step: y is the transported V~ on entry, the corrected V^{n+1} on exit;
// y_prev_ holds V^n. The stop time is snapped to the output time (SUNDIALS may stop a few
// ulps short of it).
int SundialsIntegrator::post_process(double t, N_Vector y, void* p) {
  auto& s = self_of(p);
  try {
    const double t_new = reached(t, s.t_target_) ? s.t_target_ : t;
    auto yv = sundials::view(y);
    s.d_->post_step(t_new, t_new - s.t_prev_, sundials::const_view(s.y_prev_.get()), yv);
    if (s.d_->needs_post_step()) s.after_post_step(t, y);
    ++s.stats_.post_steps;
    // Adaptive steps keep V^n as a copy (fixed steps swap vectors in advance_to instead).
    if (s.opt_.adaptive) std::copy(yv.begin(), yv.end(), sundials::view(s.y_prev_.get()).begin());
    s.t_prev_ = t_new;
    return 0;
  } catch (...) {
    s.pending_ = std::current_exception();
    return -1;
  }
}

int SundialsIntegrator::stable_step(N_Vector y, double, double* hstab, void* p) {
  auto& s = self_of(p);
  try {
    *hstab = s.cfl_ * s.d_->max_stable_dt(sundials::const_view(y));
    return 0;
  } catch (...) {
    s.pending_ = std::current_exception();
    return -1;
  }
}

int SundialsIntegrator::stable_step_nonstiff(N_Vector y, double, double* hstab, void* p) {
  auto& s = self_of(p);
  try {
    *hstab = s.cfl_ * s.d_->max_stable_dt_nonstiff(sundials::const_view(y));
    return 0;
  } catch (...) {
    s.pending_ = std::current_exception();
    return -1;
  }
}

void SundialsIntegrator::error_handler(int code, const char* module, const char* function,
                                       char* msg, void* p) {
  if (code >= 0) return;  // warnings are not failures
  auto& s = self_of(p);
  s.last_error_ = fmt::format("[{} {}] {}", module ? module : "", function ? function : "",
                              msg ? msg : "");
}

}  // namespace fctlab
