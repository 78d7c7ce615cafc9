#include "core/integrator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/errors.hpp"
#include "core/integrators_arkode.hpp"
#include "core/integrators_cvode.hpp"
#include "core/integrators_petsc.hpp"
#include "core/simd.hpp"

namespace fctlab {

void FixedStepIntegrator::init(Discretisation& d, double t0, std::span<const double> y0) {
  d_ = &d;
  t_ = t0;
  y_.assign(y0.begin(), y0.end());
  y_old_.resize(y_.size());
  stats_ = {};
}

void FixedStepIntegrator::eval(double t, std::span<const double> y, std::span<double> dydt) {
  d_->rhs(t, y, dydt);
  ++stats_.rhs_evals;
}

double AdaptiveStepCap::next(const Discretisation& d, std::span<const double> y) {
  const double t_contact = d.time_to_contact(y);  // s
  if (t_contact < std::numeric_limits<double>::infinity()) {
    closing_ = true;
    return std::max(t_contact, d.max_stable_dt_nonstiff(y));
  }
  if (closing_) {
    closing_ = false;
    return d.max_stable_dt_nonstiff(y);
  }
  return std::numeric_limits<double>::infinity();
}

double next_fixed_step(double cfl, double dt_stable, double t, double t_target, long step) {
  double dt = cfl * dt_stable;  // Courant-number step rule
  if (!std::isfinite(dt) || dt <= 0) {
    throw NumericalError(fmt::format("step size collapse at t = {:.6e} s (step {}): stable step "
                                     "estimate {:.3e} s",
                                     t, step, dt_stable));
  }
  const double remaining = t_target - t;
  // Land exactly on t_target: take the remainder if it fits; otherwise the fewest equal steps
  // that reach it (n = ceil(remaining / dt)), each no longer than the Courant step. Those keep
  // the step size even through an output interval, where a full step and then a shorter
  // landing step before each output time made the step size jump at every output, and with
  // regular output times periodically (a sweep of unseen scenes, 2026-12-18: with the
  // leapfrog's mean-step kick alone, a bar at Courant 0.6 with an output every 0.7 us still
  // ended with 1.4x the velocity error of the same run without them; the Runge-Kutta methods
  // were not visibly affected). Within 1e-9 of the Courant step it is kept as it is, so that
  // an interval of whole steps (Courant 1 on the staggered grid, exact) takes them unchanged,
  // not steps a rounding error apart.
  if (remaining <= dt * (1 + 1e-9)) {
    dt = remaining;
  } else {
    const double even = remaining / std::ceil(remaining / dt * (1 - 1e-9));
    if (even < dt * (1 - 1e-9)) dt = even;
  }
  // A step too small to move the time is a collapse. A merely tiny one is not: it lands on
  // an output time the user placed a hair after another one (or at 1e-300 s), which these
  // steps resolve exactly (found by fuzzing: such scenes stopped with status 3). A collapsing
  // stable step is caught by its own test above and by the run loop's crawl test.
  if (!(t + dt > t)) {
    throw NumericalError(
        fmt::format("step size collapse at t = {:.6e} s (step {}): dt = {:.3e} s", t, step, dt));
  }
  return dt;
}

SolverOptions read_solver_options(Params& block, bool implicit, bool adaptive_default) {
  SolverOptions o;
  o.adaptive = block.get<bool>("adaptive", adaptive_default,
                               "true: error-controlled steps (rtol, atol); false: fixed step "
                               "cfl * stable step");
  // Below about 1e-15 no double-precision solver can meet it (SUNDIALS stops with "too much
  // accuracy requested", which read as a numerical failure, status 3: the contract audit of
  // 2026-12-17); above 1 it is no tolerance.
  o.rtol = block.get_number("rtol", o.rtol, 1e-15, 1.0,
                            "relative tolerance (adaptive steps; Newton test of implicit "
                            "methods), 1e-15 to 1");
  o.atol = block.get_positive("atol", o.atol,
                              "absolute tolerance, relative to each field's scale "
                              "(Discretisation::tolerance_scales)");
  if (implicit) {
    o.krylov_dim = block.get<int>("krylov_dim", o.krylov_dim,
                                  "GMRES subspace size of the Newton-Krylov solve "
                                  "(Jacobian-free, no preconditioner)");
    if (o.krylov_dim < 1 || o.krylov_dim > 500) block.fail("krylov_dim", "must be 1 to 500");
  }
  return o;
}

std::vector<double> absolute_tolerances(Discretisation& d, double t0, std::span<const double> y0,
                                        double atol) {
  std::vector<double> scale(y0.size(), 0.0), f(y0.size(), 0.0);
  d.tolerance_scales(y0, scale);
  const bool any_zero = std::any_of(scale.begin(), scale.end(), [](double s) { return !(s > 0); });
  if (any_zero) {
    d.rhs(t0, y0, f);
    const double h = d.max_stable_dt(y0);
    for (const FieldRange& fr : d.fields()) {
      double m = 0;
      for (std::size_t i = fr.offset; i < fr.offset + fr.size && i < f.size(); ++i)
        m = std::max(m, std::abs(f[i]));
      const double est = std::isfinite(h) && std::isfinite(m) ? m * h : 0.0;
      for (std::size_t i = fr.offset; i < fr.offset + fr.size && i < scale.size(); ++i)
        if (!(scale[i] > 0)) scale[i] = est > 0 ? est : 1.0;
    }
    for (double& s : scale)
      if (!(s > 0)) s = 1.0;  // components outside every field
  }
  for (double& s : scale) s *= atol;
  return scale;
}

bool reached(double t, double t_target) {
  // Relative tolerance for "already there": a few ulps of the time scale.
  const double eps =
      8 * std::numeric_limits<double>::epsilon() * std::max(std::abs(t_target), 1e-300);
  return !(t_target - t > eps);
}

void FixedStepIntegrator::advance_to(double t_target, StepObserver* observer) {
  while (!reached(t_, t_target)) {
    const double dt = next_fixed_step(cfl_, d_->max_stable_dt(y_), t_, t_target, stats_.steps);
    const double remaining = t_target - t_;
    step(dt);  // y_ = y^{n+1}, y_old_ = y^n (no copy for the Runge-Kutta methods)
    const double t_new = (remaining == dt) ? t_target : t_ + dt;
    d_->post_step(t_new, dt, y_old_, y_);
    ++stats_.post_steps;
    t_ = t_new;
    ++stats_.steps;
    stats_.rhs_evals_explicit = stats_.rhs_evals;
    stats_.last_dt = dt;
    if (observer) observer->on_step(t_, dt, stats_.steps, y_);
  }
  t_ = t_target;
}

namespace {

/// Forward Euler: y += dt f(t, y). First order, SSP with coefficient 1.
class ForwardEuler final : public FixedStepIntegrator {
 public:
  using FixedStepIntegrator::FixedStepIntegrator;
  std::optional<std::complex<double>> stability_function(std::complex<double> z) const override {
    return 1.0 + z;  // R(z) = 1 + z
  }
  std::string name() const override { return "forward_euler"; }
  IntegratorProperties properties() const override { return {1, 1, true, true, true, false}; }

 protected:
  void step(double dt) override {
    f_.resize(y_.size());
    eval(t_, y_, f_);
    for (std::size_t i = 0; i < y_.size(); ++i) y_old_[i] = y_[i] + dt * f_[i];
    y_.swap(y_old_);
  }

 private:
  std::vector<double> f_;
};

/// Symplectic Euler (kick-drift), the staggered leapfrog of Lagrangian hydrocodes:
///   v^{n+1} = v^n + dt a(x^n, sigma^n);  (x, sigma)^{n+1} = (x, sigma)^n + dt g(v^{n+1}, ...).
/// As an ODE method it is first order (velocities and stresses taken at the same time); read
/// with the stresses half a step behind, it is the second-order staggered leapfrog, which is
/// exact at Courant 1 on the 1-D staggered grid (DESIGN.md, Facts). Two partial right-hand-side
/// evaluations per step (kick part, then drift part), counted as one full evaluation.
/// Variable steps: the velocities live at the half steps t_{n+1/2} = (t_n + t_{n+1}) / 2, so the
/// kick between two of them spans (dt_{n-1} + dt_n) / 2 (the staggered leapfrog with variable
/// steps; e.g. Hairer, Lubich & Wanner, Geometric Numerical Integration, 2nd ed., ch. VIII.1),
/// and the drift dt_n:
///   v^{n+1/2} = v^{n-1/2} + (dt_{n-1} + dt_n) / 2 a(x^n, sigma^n);
///   (x, sigma)^{n+1} = (x, sigma)^n + dt_n g(v^{n+1/2}, ...),
/// with dt_{-1} = dt_0 (the first kick a whole step, as before). For a constant step the kick is
/// dt_n bit for bit (0.5 (a + a) = a); where the step changes (the landing step before an output
/// time, a changing stable step) it keeps the kicks and drifts in step. Kicking by dt_n there
/// instead put (dt_n - dt_{n-1}) / 2 too much or too little into the velocities at each change,
/// and regular output times, each with its shorter landing step, pumped energy in: a bar at
/// Courant 0.5 with an output every 0.7 us gained 11 % energy (status 0), at Courant 0.6 it grew
/// past the energy check (status 3; tests: FixedStep.LeapfrogKicksOverTheMeanOfTheStepsBesideIt,
/// FdLeapfrog.RegularOutputTimesLeaveTheResultAsItIs).
class Leapfrog final : public FixedStepIntegrator {
 public:
  using FixedStepIntegrator::FixedStepIntegrator;
  std::string name() const override { return "leapfrog"; }
  IntegratorProperties properties() const override { return {1, 2, true, false, true, false}; }
  void init(Discretisation& d, double t0, std::span<const double> y0) override {
    FixedStepIntegrator::init(d, t0, y0);
    dt_prev_ = 0.0;
    // The kick and drift ranges cut where y^n must be kept for the post-step and where not
    // (Discretisation::post_step_reads_old; e.g. no x and rho for SPH's FCT, nothing
    // without a post-step): the update loops copy only what is read.
    const std::size_t n = y_.size();
    std::vector<char> keep(n, 0);
    for (const FieldRange& f : d.post_step_reads_old()) {
      std::fill(keep.begin() + static_cast<std::ptrdiff_t>(std::min(f.offset, n)),
                keep.begin() + static_cast<std::ptrdiff_t>(std::min(f.offset + f.size, n)), 1);
    }
    const auto cut = [&](std::size_t b, std::size_t e, std::vector<Segment>& out) {
      for (std::size_t i = b; i < e;) {
        std::size_t j = i;
        while (j < e && keep[j] == keep[i]) ++j;
        out.push_back({i, j, keep[i] != 0});
        i = j;
      }
    };
    const FieldRange k = d.kick_range();
    kick_.clear();
    drift_.clear();
    cut(k.offset, k.offset + k.size, kick_);
    cut(0, k.offset, drift_);  // every field but the kicked one
    cut(k.offset + k.size, n, drift_);
  }

 protected:
  void step(double dt) override {
    const std::size_t n = y_.size();
    f_.resize(n);
    // Kick and drift update y in place (the drift reads the kicked velocities); each update
    // loop also copies the values it overwrites into y_old, y^n for the post-step: a field is
    // read once for both, where a copy of the whole state before the step read it twice
    // (BM_StepFd at N = 1e6 on the Zen 5 of 2026-12-17: the copy 15 %, and the drift loop, with
    // the kick range skipped inside it, scalar: the step's own loops 29 %). In the widest
    // vectors the CPU has (core/simd.hpp; the same rounding on every variant).
    double* __restrict y = y_.data();
    double* __restrict y0 = y_old_.data();
    const double* __restrict f = f_.data();
    // The kick's span (dt_{n-1} + dt_n) / 2 (s), dt_{n-1} = dt_n on the first step (class comment).
    const double dt_kick = dt_prev_ > 0.0 ? 0.5 * (dt_prev_ + dt) : dt;
    dt_prev_ = dt;
    const auto update = [&](const std::vector<Segment>& part, double h) {  // y += h f on the part
      for (const Segment& sg : part) {
        const std::size_t i0 = sg.begin, i1 = sg.end;
        if (sg.keep) {
          simd::dispatch([&]() FCTLAB_SIMD_INLINE {
            for (std::size_t i = i0; i < i1; ++i) {
              y0[i] = y[i];
              y[i] += h * f[i];
            }
          });
        } else {
          simd::dispatch([&]() FCTLAB_SIMD_INLINE {
            for (std::size_t i = i0; i < i1; ++i) y[i] += h * f[i];
          });
        }
      }
    };
    // A discretisation with a fused form makes each half itself (update_part: the same bits,
    // without writing dy/dt and reading it back).
    using Part = Discretisation::Part;
    if (d_->update_step(t_, dt_kick, dt, y_, y_old_, f_)) {  // both halves in one sweep
      ++stats_.rhs_evals;
      return;
    }
    if (!d_->update_part(t_, dt_kick, y_, y_old_, f_, Part::kick)) {
      d_->rhs_part(t_, y_, f_, Part::kick);
      update(kick_, dt_kick);
    }
    if (!d_->update_part(t_ + dt, dt, y_, y_old_, f_, Part::drift)) {
      d_->rhs_part(t_ + dt, y_, f_, Part::drift);
      update(drift_, dt);  // with the new velocities
    }
    ++stats_.rhs_evals;  // the kick and drift halves make one full right-hand side
  }

 private:
  struct Segment {
    std::size_t begin, end;
    bool keep;  ///< y^n of [begin, end) kept in y_old for the post-step
  };
  std::vector<double> f_;
  std::vector<Segment> kick_, drift_;  ///< the kick range, every other component (init)
  double dt_prev_ = 0.0;               ///< the last step's dt (s); 0 before the first
};

/// SSPRK2 (Heun; Shu & Osher 1988): y1 = y + dt f(y); y = (y + y1 + dt f(y1)) / 2.
class Ssprk2 final : public FixedStepIntegrator {
 public:
  using FixedStepIntegrator::FixedStepIntegrator;
  std::optional<std::complex<double>> stability_function(std::complex<double> z) const override {
    return 1.0 + z * (1.0 + 0.5 * z);  // R(z) = 1 + z + z^2/2 (two stages, order 2)
  }
  std::string name() const override { return "ssprk2"; }
  IntegratorProperties properties() const override { return {2, 2, true, true, true, false}; }

 protected:
  void step(double dt) override {
    const std::size_t n = y_.size();
    f_.resize(n);
    std::vector<double>& y1 = y_old_;  // the stage; y^n after the swap
    eval(t_, y_, f_);
    for (std::size_t i = 0; i < n; ++i) y1[i] = y_[i] + dt * f_[i];
    eval(t_ + dt, y1, f_);
    for (std::size_t i = 0; i < n; ++i) y1[i] = 0.5 * (y_[i] + y1[i] + dt * f_[i]);
    y_.swap(y1);
  }

 private:
  std::vector<double> f_;
};

/// SSPRK3 (Shu & Osher 1988, eq. 2.18):
///   y1 = y + dt f(y);  y2 = 3/4 y + 1/4 (y1 + dt f(y1));  y = 1/3 y + 2/3 (y2 + dt f(y2)).
class Ssprk3 final : public FixedStepIntegrator {
 public:
  using FixedStepIntegrator::FixedStepIntegrator;
  std::optional<std::complex<double>> stability_function(std::complex<double> z) const override {
    return 1.0 + z * (1.0 + z * (0.5 + z / 6.0));  // R(z) = 1 + z + z^2/2 + z^3/6 (three stages, order 3)
  }
  std::string name() const override { return "ssprk3"; }
  IntegratorProperties properties() const override { return {3, 3, true, true, true, false}; }

 protected:
  void step(double dt) override {
    const std::size_t n = y_.size();
    f_.resize(n);
    std::vector<double>& y1 = y_old_;  // the stages y1, y2, then y^{n+1}; y^n after the swap
    // The stage loops in the widest vectors the CPU has (core/simd.hpp; the same rounding on
    // every variant): the last one's division made them compute-bound in the baseline's SSE2
    // (BM_StepPairSsprk3 at N = 1e5 on the Zen 5 of 2026-12-17: 6.6-7.4 -> 5.8 ns per point).
    double* __restrict a = y1.data();
    const double* __restrict y = y_.data();
    const double* __restrict f = f_.data();
    eval(t_, y_, f_);
    simd::dispatch([&]() FCTLAB_SIMD_INLINE {
      for (std::size_t i = 0; i < n; ++i) a[i] = y[i] + dt * f[i];
    });
    eval(t_ + dt, y1, f_);
    simd::dispatch([&]() FCTLAB_SIMD_INLINE {
      for (std::size_t i = 0; i < n; ++i) a[i] = 0.75 * y[i] + 0.25 * (a[i] + dt * f[i]);
    });
    eval(t_ + 0.5 * dt, y1, f_);
    simd::dispatch([&]() FCTLAB_SIMD_INLINE {
      for (std::size_t i = 0; i < n; ++i) a[i] = (y[i] + 2.0 * (a[i] + dt * f[i])) / 3.0;
    });
    y_.swap(y1);
  }

 private:
  std::vector<double> f_;
};

template <class T>
IntegratorFactory builtin() {
  return [](Params&, double cfl) -> std::unique_ptr<Integrator> { return std::make_unique<T>(cfl); };
}

}  // namespace

Registry<IntegratorFactory>& integrators() {
  static Registry<IntegratorFactory> reg = [] {
    Registry<IntegratorFactory> r("integrator");
    r.add("forward_euler", "built-in forward Euler, order 1, SSP", builtin<ForwardEuler>());
    r.add("leapfrog", "built-in symplectic Euler / staggered leapfrog (kick velocities, then drift); "
                      "order 1 as an ODE method, the 2nd-order staggered scheme on FD",
          builtin<Leapfrog>());
    r.add("ssprk2", "built-in SSPRK2 (Heun, Shu-Osher), order 2, SSP", builtin<Ssprk2>());
    r.add("ssprk3", "built-in SSPRK3 (Shu-Osher), order 3, SSP", builtin<Ssprk3>());
    // Issue 4: SUNDIALS 6.4 ARKODE (ERK/DIRK tables by name, ssprk3_sundials, ark_imex, mri),
    // CVODE (cvode_bdf, cvode_adams) and PETSc TS (petsc).
    register_arkode_integrators(r);
    register_cvode_integrators(r);
    register_petsc_integrators(r);
    return r;
  }();
  return reg;
}

std::unique_ptr<Integrator> make_integrator(const std::string& name, double cfl) {
  Params empty(YAML::Node(YAML::NodeType::Undefined), "method.integrator",
               std::make_shared<ParamContext>());
  return integrators().at(name, "method.integrator.name").make(empty, cfl);
}

}  // namespace fctlab
