// PETSc 3.18 TS adapter (contract: core/integrators_petsc.hpp). References: the PETSc TS
// manual (Abhyankar et al., "PETSc/TS: a modern scalable ODE/DAE solver library", 2018) and
// the manual pages of TSSetPostStep, TSRestartStep, TSSetExactFinalTime.
#include "core/integrators_petsc.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <petscts.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <tuple>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/errors.hpp"

namespace fctlab {

namespace {

constexpr const char* kDefaultOptions = "-ts_type rk -ts_rk_type 3bs";
/// Jacobian-free Newton-Krylov for implicit types; the user's options come after and win.
constexpr const char* kSolverDefaults = "-snes_mf -ksp_type gmres -pc_type none";

std::string petsc_message(PetscErrorCode code) {
  const char* text = nullptr;
  char* specific = nullptr;
  PetscErrorMessage(static_cast<int>(code), &text, &specific);
  std::string s = text ? text : "PETSc error";
  if (specific && *specific) s += std::string(": ") + specific;
  return s;
}

/// PETSc is initialised once per process, on first use, with its signal handler off (the run
/// loop owns SIGINT/SIGTERM) and with errors returned, not printed: the adapter turns them
/// into exceptions.
void ensure_petsc() {
  PetscBool up = PETSC_FALSE;
  PetscInitialized(&up);
  if (up) return;
  static char a0[] = "fctlab", a1[] = "-no_signal_handler";
  static char* args[] = {a0, a1, nullptr};
  int argc = 2;
  char** argv = args;
  if (PetscInitialize(&argc, &argv, nullptr, nullptr) != 0)
    throw std::runtime_error("PetscInitialize failed");
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  std::atexit([] {
    PetscBool fin = PETSC_FALSE;
    PetscFinalized(&fin);
    if (!fin) PetscFinalize();
  });
}

bool petsc_alive() {
  PetscBool up = PETSC_FALSE, fin = PETSC_FALSE;
  PetscInitialized(&up);
  PetscFinalized(&fin);
  return up && !fin;
}

std::vector<std::string> tokens(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> t;
  for (std::string w; in >> w;) t.push_back(w);
  return t;
}

/// The value of `-key value` in an options string (last one wins, as in PETSc), or fallback.
std::string option_value(const std::string& options, const std::string& key,
                         const std::string& fallback) {
  const auto t = tokens(options);
  std::string v = fallback;
  for (std::size_t i = 0; i + 1 < t.size(); ++i)
    if (t[i] == key) v = t[i + 1];
  return v;
}

bool is_explicit_type(const std::string& type) {
  return type == "euler" || type == "rk" || type == "ssp" || type == "mprk" ||
         type == "basicsymplectic";
}

}  // namespace

IntegratorProperties petsc_properties_from_options(const std::string& options) {
  IntegratorProperties p;
  p.post_step_hook = true;
  const std::string type = option_value(options, "-ts_type", "rk");
  p.is_explicit = is_explicit_type(type);
  auto num = [&](const std::string& key, const std::string& fallback) {
    return std::atoi(option_value(options, key, fallback).c_str());
  };
  if (type == "euler" || type == "beuler") {
    p.order = 1;
    p.stages = 1;
    p.ssp = type == "euler";
  } else if (type == "rk") {
    // PETSc 3.18 TSRK tables: {order, stages} (stages as TSRKGetTableau reports them).
    static const std::map<std::string, std::pair<int, int>> rk = {
        {"1fe", {1, 1}}, {"2a", {2, 2}},  {"2b", {2, 2}},  {"3", {3, 3}},
        {"3bs", {3, 4}}, {"4", {4, 4}},   {"5f", {5, 6}},  {"5dp", {5, 7}},
        {"5bs", {5, 8}}, {"6vr", {6, 9}}, {"7vr", {7, 10}}, {"8vr", {8, 13}}};
    const auto it = rk.find(option_value(options, "-ts_rk_type", "3bs"));
    if (it != rk.end()) std::tie(p.order, p.stages) = it->second;
    p.ssp = it != rk.end() && (it->first == "1fe" || it->first == "2a");
  } else if (type == "ssp") {
    // Ketcheson's SSP Runge-Kutta methods (PETSc TSSSP): rks2, rks3, rk104.
    const std::string s = option_value(options, "-ts_ssp_type", "rks2");
    p.order = s == "rk104" ? 4 : s == "rks3" ? 3 : 2;
    p.stages = num("-ts_ssp_nstages", s == "rk104" ? "10" : s == "rks3" ? "9" : "5");
    p.ssp = true;
  } else if (type == "cn") {
    p.order = 2;
  } else if (type == "theta") {
    const double th = std::atof(option_value(options, "-ts_theta_theta", "0.5").c_str());
    p.order = th == 0.5 ? 2 : 1;
  } else if (type == "bdf") {
    p.order = num("-ts_bdf_order", "2");
  } else if (type == "arkimex") {
    static const std::map<std::string, int> ark = {
        {"1bee", 1}, {"a2", 2},  {"l2", 2},   {"ars122", 2}, {"2c", 2},  {"2d", 2}, {"2e", 2},
        {"prssp2", 2}, {"3", 3}, {"bpr3", 3}, {"ars443", 3}, {"4", 4},   {"5", 5}};
    const auto it = ark.find(option_value(options, "-ts_arkimex_type", "3"));
    p.order = it != ark.end() ? it->second : 1;
    p.stages = p.order + 1;
  } else if (type == "alpha" || type == "alpha2") {
    p.order = 2;
  } else if (type == "irk") {
    p.stages = num("-ts_irk_nstages", "2");
    p.order = 2 * p.stages;  // Gauss-Legendre
  } else if (type == "rosw") {
    p.order = 3;  // default ra34pw2
    p.stages = 4;
  }
  return p;
}

namespace {

/// PETSc 3.18 TS types this adapter cannot drive (a first-order system u' = f(t, u) with a
/// matrix-free Jacobian, fixed or adaptive steps, every step's state read back), refused at
/// set-up (`fctlab check` too) instead of crashing or failing in the first step (outside
/// sweep 8: alpha2, mimex and discgrad ended in a segmentation fault in TSStep, exit 139).
/// The registry's descriptions name them from here.
const std::map<std::string, std::string> kUnsupportedTypes = {
    {"alpha2", "it integrates second-order systems u'' = f(t, u, u') (TSSetI2Function); "
               "-ts_type alpha is the first-order generalised-alpha method"},
    {"mimex", "PETSc's implicit-midpoint IMEX type needs an IMEX splitting this adapter does "
              "not provide (it crashed in its first step); -ts_type arkimex is the IMEX family"},
    {"eimex", "the extrapolated IMEX method's implicit solve does not converge on this "
              "adapter's functions (DIVERGED_NONLINEAR_SOLVE in the first step on the steel "
              "flyer, bonded or separable, with or without viscosity or FCT); -ts_type "
              "arkimex is the IMEX family"},
    {"discgrad", "the discrete-gradient method needs the system's energy and its gradient "
                 "(TSDiscGradSetFormulation)"},
    {"basicsymplectic", "it needs the state split into positions and momenta "
                        "(TSRHSSplitSetIS), which this adapter does not set up"},
    {"mprk", "the multirate partitioned Runge-Kutta method needs fast and slow splits "
             "(TSRHSSplitSetIS); the ARKODE integrator mri is the multirate method here"},
    {"irk", "it needs an assembled Jacobian (MatKAIJ of an AIJ matrix); this adapter's "
            "Jacobian is matrix-free"},
    {"pseudo", "pseudo-transient continuation seeks a steady state, growing its own step "
               "whatever the fixed step says: not time-accurate"},
    {"glle", "its own step and order control ignores the fixed step (616 steps where 79 were "
             "set, then a non-finite state); -ts_type glee -ts_glee_type rk285ex is a general "
             "linear method that runs here (glee's default, 35, has a spurious root outside the "
             "unit circle on the imaginary axis: unstable on undamped waves at any Courant "
             "number)"},
};

class PetscIntegrator final : public Integrator {
 public:
  PetscIntegrator(std::string options, std::string where, double cfl, SolverOptions o)
      : options_(std::move(options)), where_(std::move(where)), cfl_(cfl), opt_(o),
        props_(petsc_properties_from_options(options_)) {
    props_.adaptive = opt_.adaptive;
  }
  ~PetscIntegrator() override { destroy(); }

  std::string name() const override { return "petsc"; }
  IntegratorProperties properties() const override { return props_; }
  double time() const override { return t_; }
  std::span<const double> state() const override { return y_; }
  IntegratorStats stats() const override { return stats_; }

  void init(Discretisation& d, double t0, std::span<const double> y0) override {
    destroy();
    ensure_petsc();
    d_ = &d;
    t_ = t_prev_ = target_ = t0;
    stats_ = {};
    step_cap_ = {};
    pending_ = nullptr;
    const auto n = static_cast<PetscInt>(y0.size());
    y_.assign(y0.begin(), y0.end());
    y_prev_.assign(y0.begin(), y0.end());
    scratch_.resize(y0.size());
    call(VecCreateSeq(PETSC_COMM_SELF, n, &u_), "VecCreateSeq");
    set_vec(u_, y0);
    call(VecDuplicate(u_, &vatol_), "VecDuplicate");
    set_vec(vatol_, absolute_tolerances(d, t0, y0, opt_.atol));
    call(PetscOptionsCreate(&opts_), "PetscOptionsCreate");
    call(PetscOptionsInsertString(opts_, kDefaultOptions), "PetscOptionsInsertString");
    call(PetscOptionsInsertString(opts_, kSolverDefaults), "PetscOptionsInsertString");
    user(PetscOptionsInsertString(opts_, options_.c_str()));
    call(TSCreate(PETSC_COMM_SELF, &ts_), "TSCreate");
    call(PetscObjectSetOptions(reinterpret_cast<PetscObject>(ts_), opts_), "PetscObjectSetOptions");
    validate_type();
    call(TSSetProblemType(ts_, TS_NONLINEAR), "TSSetProblemType");
    call(TSSetApplicationContext(ts_, this), "TSSetApplicationContext");
    call(TSSetTime(ts_, t0), "TSSetTime");
    const double h0 = cfl_ * (props_.is_explicit ? d.max_stable_dt(y0) : d.max_stable_dt_nonstiff(y0));
    call(TSSetTimeStep(ts_, std::isfinite(h0) && h0 > 0 ? h0 : 1e-6), "TSSetTimeStep");
    call(TSSetMaxSteps(ts_, PETSC_MAX_INT), "TSSetMaxSteps");
    call(TSSetExactFinalTime(ts_, TS_EXACTFINALTIME_MATCHSTEP), "TSSetExactFinalTime");
    call(TSSetErrorIfStepFails(ts_, PETSC_FALSE), "TSSetErrorIfStepFails");
    call(TSSetPreStep(ts_, pre_step), "TSSetPreStep");
    call(TSSetPostStep(ts_, post_step), "TSSetPostStep");
    call(TSSetTolerances(ts_, opt_.atol, vatol_, opt_.rtol, nullptr), "TSSetTolerances");
    user(TSSetFromOptions(ts_));
    TSType type = nullptr;
    call(TSGetType(ts_, &type), "TSGetType");
    type_ = type ? type : "";
    if (type_ == "arkimex") {
      call(TSSetIFunction(ts_, nullptr, ifunction_stiff, this), "TSSetIFunction");
      call(TSSetRHSFunction(ts_, nullptr, rhs_nonstiff, this), "TSSetRHSFunction");
    } else {
      call(TSSetRHSFunction(ts_, nullptr, rhs_full, this), "TSSetRHSFunction");
    }
    if (!opt_.adaptive) {
      TSAdapt adapt = nullptr;
      call(TSGetAdapt(ts_, &adapt), "TSGetAdapt");
      call(TSAdaptSetType(adapt, TSADAPTNONE), "TSAdaptSetType");
    }
    refine_properties();
    check_options_used();
    set_scaling(d, y0);
  }

  void advance_to(double t_target, StepObserver* observer) override {
    if (!ts_) throw std::logic_error("advance_to before init");
    if (reached(t_, t_target)) {
      t_ = t_target;
      return;
    }
    observer_ = observer;
    target_ = t_target;
    call(TSSetMaxTime(ts_, t_target), "TSSetMaxTime");
    const PetscErrorCode code = TSSolve(ts_, u_);
    observer_ = nullptr;
    if (pending_) {
      auto e = pending_;
      pending_ = nullptr;
      std::rethrow_exception(e);
    }
    if (code) {
      throw NumericalError(fmt::format("integrator petsc ({}) failed at t = {:.6e} s (step {}): {}",
                                       options_, t_, stats_.steps, petsc_message(code)));
    }
    TSConvergedReason reason = TS_CONVERGED_ITERATING;
    call(TSGetConvergedReason(ts_, &reason), "TSGetConvergedReason");
    if (reason < 0) {
      // Which step: before any was accepted, "last dt" read 0 (outside sweep 7); the step
      // tried is PETSc's current dt then.
      PetscReal h = 0;
      TSGetTimeStep(ts_, &h);
      const std::string step =
          stats_.steps == 0
              ? fmt::format("in its first step, dt = {:.3e} s", h)
              : fmt::format("after {} accepted steps, the last of dt = {:.3e} s", stats_.steps,
                            stats_.last_dt);
      throw NumericalError(fmt::format("integrator petsc ({}) failed at t = {:.6e} s ({}): {}",
                                       options_, t_, step, TSConvergedReasons[reason]));
    }
    if (!reached(t_, t_target)) {
      throw NumericalError(fmt::format("integrator petsc ({}) stopped at t = {:.6e} s before the "
                                       "output time {:.6e} s (reason {})",
                                       options_, t_, t_target, TSConvergedReasons[reason]));
    }
    t_ = t_target;
  }

 private:
  void destroy() {
    if (!petsc_alive()) return;
    if (ts_) TSDestroy(&ts_);
    if (u_) VecDestroy(&u_);
    if (vatol_) VecDestroy(&vatol_);
    if (opts_) PetscOptionsDestroy(&opts_);
    ts_ = nullptr;
    u_ = vatol_ = nullptr;
    opts_ = nullptr;
  }

  void call(PetscErrorCode code, const char* what) const {
    if (code) throw std::runtime_error(fmt::format("petsc: {} failed: {}", what, petsc_message(code)));
  }
  /// A failure caused by the user's options string: InputError at the options key.
  void user(PetscErrorCode code) const {
    if (code)
      throw InputError(fmt::format("{}: PETSc rejects the options '{}': {}", where_, options_,
                                   petsc_message(code)));
  }

  /// Every option of the user's string must have been read: the TS, its adaptor and its
  /// nonlinear and linear solvers read theirs in TSSetFromOptions, and PETSc ignores the rest
  /// silently (a misspelt option, or one of another type, as -ts_rk_type with -ts_type ssp).
  void check_options_used() const {
    check_options_syntax();
    check_options_not_ours();
    std::vector<std::string> unused;
    for (const std::string& w : tokens(options_)) {
      if (w.size() < 2 || w[0] != '-' || !std::isalpha(static_cast<unsigned char>(w[1]))) {
        continue;  // a value
      }
      PetscBool used = PETSC_FALSE;
      call(PetscOptionsUsed(opts_, w.c_str() + 1, &used), "PetscOptionsUsed");  // no dash
      if (!used) unused.push_back(w);
    }
    if (!unused.empty()) {
      throw InputError(fmt::format(
          "{}: PETSc did not read the option{} {} of '{}' (unknown to this PETSc, or not one of "
          "-ts_type {} or its solvers)",
          where_, unused.size() > 1 ? "s" : "", fmt::join(unused, ", "), options_, type_));
    }
  }

  /// The string must be `-name [value]` items: PETSc skips a word that follows an option's one
  /// value, and an option spelt with two dashes, without a word, so `-ts_type rk 4` (for
  /// -ts_rk_type 4), `-ts_type rk ts_rk_type 5dp` and `hello world` ran PETSc's default
  /// method (a sweep of unseen scenes, 2026-12-18). A word after `-`, then a letter, is an
  /// option; any other word (a number such as -1 included) is the value of the option before it.
  void check_options_syntax() const {
    const auto is_option = [](const std::string& w) {
      return w.size() >= 2 && w[0] == '-' && std::isalpha(static_cast<unsigned char>(w[1]));
    };
    std::string last_option, last_value;  // the option before, and its value if it has one
    for (const std::string& w : tokens(options_)) {
      if (w.rfind("--", 0) == 0 && w.size() > 2) {
        throw InputError(fmt::format("{}: the option '{}' of '{}' has two dashes; expected "
                                     "-name (one dash)",
                                     where_, w, options_));
      }
      if (is_option(w)) {
        last_option = w;
        last_value.clear();
        continue;
      }
      if (!last_option.empty() && last_value.empty()) {
        last_value = w;
        continue;
      }
      throw InputError(fmt::format(
          "{}: the word '{}' of '{}' is no option and no option's value ({}); expected -name "
          "value items, each option with at most one value",
          where_, w, options_,
          last_option.empty() ? "it comes before any option"
                              : fmt::format("{} already has the value '{}'", last_option,
                                            last_value)));
    }
  }

  /// Options of the time loop that fctlab sets itself after TSSetFromOptions, or that would cut
  /// its runs short: PETSc reads them, so check_options_used passed them, and they were then
  /// overridden without a word (-ts_dt, -ts_max_time, -ts_exact_final_time, -ts_adapt_type
  /// with fixed steps) or ended a run with status 3 as if it had failed (-ts_max_steps; found
  /// by a sweep of unseen scenes, 2026-12-18). Refused by name, with what sets them instead.
  void check_options_not_ours() const {
    const std::string step = "the step is method.integrator.cfl x the stable step, or with "
                             "adaptive: true PETSc's error control's";
    const std::string end = "the run ends at the scene's output times and end_time";
    const std::pair<const char*, std::string> ours[] = {
        {"-ts_dt", step},
        {"-ts_time_step", step},
        {"-ts_max_time", end},
        {"-ts_final_time", end},
        {"-ts_init_time", "runs start at t = 0"},
        {"-ts_max_steps", "a run takes the steps its output times need, within the run "
                          "loop's step budget"},
        {"-ts_exact_final_time", "every output time is reached exactly"},
        {"-ts_adapt_type", "steps are fixed unless adaptive: true"},
        // They had replaced integrator.rtol / atol silently, resolved.yaml still showing the
        // keys' values (outside sweep 8: 431 steps instead of 3669 at rtol 1e-6).
        {"-ts_rtol", "the relative tolerance is method.integrator.rtol"},
        {"-ts_atol", "the absolute tolerance is method.integrator.atol"},
    };
    for (const std::string& w : tokens(options_)) {
      for (const auto& [name, instead] : ours) {
        if (w != name) continue;
        if (w == "-ts_adapt_type" && opt_.adaptive) continue;  // PETSc's to choose then
        throw InputError(fmt::format("{}: the option {} of '{}' is set by fctlab ({}); remove it",
                                     where_, w, options_, instead));
      }
    }
  }

  void validate_type() const {
    char buf[256] = {0};
    PetscBool set = PETSC_FALSE;
    call(PetscOptionsGetString(opts_, nullptr, "-ts_type", buf, sizeof buf, &set), "PetscOptionsGetString");
    if (!set) return;
    const char** names = nullptr;
    int n = 0;
    call(PetscFunctionListGet(TSList, &names, &n), "PetscFunctionListGet");
    std::vector<std::string> known;
    for (int i = 0; i < n; ++i)
      if (names[i]) known.emplace_back(names[i]);
    PetscFree(names);
    if (std::find(known.begin(), known.end(), std::string(buf)) == known.end()) {
      throw InputError(fmt::format("{}: unknown -ts_type '{}'; this PETSc has: {}", where_, buf,
                                   fmt::join(known, ", ")));
    }
    const auto it = kUnsupportedTypes.find(buf);
    if (it != kUnsupportedTypes.end()) {
      throw InputError(fmt::format("{}: -ts_type {} cannot run here: {}", where_, buf, it->second));
    }
  }

  /// Order and stages of RK from the tableau PETSc actually uses.
  void refine_properties() {
    props_.is_explicit = is_explicit_type(type_);
    if (type_ == "rk") {
      PetscInt s = 0, order = 0, pinterp = 0;
      const PetscReal *A = nullptr, *b = nullptr, *c = nullptr, *bemb = nullptr, *binterp = nullptr;
      PetscBool fsal = PETSC_FALSE;
      if (TSRKGetTableau(ts_, &s, &A, &b, &c, &bemb, &pinterp, &binterp, &fsal) == 0) props_.stages = static_cast<int>(s);
      if (TSRKGetOrder(ts_, &order) == 0) props_.order = static_cast<int>(order);
    } else if (type_ == "bdf") {
      PetscInt order = 0;
      if (TSBDFGetOrder(ts_, &order) == 0) props_.order = static_cast<int>(order);
    } else if (type_ == "ssp") {
      PetscInt s = 0;
      if (TSSSPGetNumStages(ts_, &s) == 0) props_.stages = static_cast<int>(s);
      // PETSc takes any count: 0 stages gave NaN, -5 an "instability", 1e9 a step that never
      // ended (an outside sweep, 2026-12-18). An out-of-range value is bad input.
      constexpr PetscInt kMaxSspStages = 1000;
      if (s < 1 || s > kMaxSspStages) {
        throw InputError(fmt::format("{}: -ts_ssp_nstages {} in '{}': expected a number of "
                                     "stages from 1 to {}",
                                     where_, s, options_, kMaxSspStages));
      }
    }
  }

  /// Implicit types solve for u = (y - y_ref) / w: w the discretisation's tolerance scales
  /// (a spacing for positions, the velocity scale, Z times it for stresses), y_ref the initial
  /// positions (0 for the other fields), so that every component of u and of its changes is
  /// of order one. PETSc's Newton-Krylov with -snes_mf differences f along Krylov directions
  /// with one step size for the whole vector; on y itself, whose stresses (1e9 Pa) dwarf its
  /// velocities and displacements, that step moved the positions by far more than their
  /// scale, and -ts_type cn and beuler failed in their first step (DIVERGED_NONLINEAR_SOLVE)
  /// on a bar driven at 10 or 100 m/s from rest, though not at 30 (outside sweep 7).
  /// Explicit types keep y (their arithmetic, and so their results, unchanged).
  void set_scaling(Discretisation& d, std::span<const double> y0) {
    scaled_ = !props_.is_explicit;
    if (!scaled_) return;
    const std::size_t n = y0.size();
    w_ = absolute_tolerances(d, t_, y0, 1.0);  // the scales themselves (atol 1)
    y_ref_.assign(n, 0.0);
    for (const FieldRange& f : d.fields()) {
      if (f.name != "position") continue;
      for (std::size_t i = f.offset; i < f.offset + f.size && i < n; ++i) y_ref_[i] = y0[i];
    }
    phys_.resize(n);
    std::vector<double> u(n), atol(n);
    PetscScalar* v = nullptr;
    call(VecGetArray(vatol_, &v), "VecGetArray");
    for (std::size_t i = 0; i < n; ++i) atol[i] = v[i] / w_[i];
    call(VecRestoreArray(vatol_, &v), "VecRestoreArray");
    set_vec(vatol_, atol);
    to_scaled(y0, u.data());
    set_vec(u_, u);
  }
  /// y = y_ref + w u (scaled_), or u itself.
  void to_physical(const double* u, std::span<double> y) const {
    if (!scaled_) {
      std::copy(u, u + y.size(), y.begin());
      return;
    }
    for (std::size_t i = 0; i < y.size(); ++i) y[i] = y_ref_[i] + w_[i] * u[i];
  }
  /// u = (y - y_ref) / w (scaled_), or y itself.
  void to_scaled(std::span<const double> y, double* u) const {
    if (!scaled_) {
      std::copy(y.begin(), y.end(), u);
      return;
    }
    for (std::size_t i = 0; i < y.size(); ++i) u[i] = (y[i] - y_ref_[i]) / w_[i];
  }

  static void set_vec(Vec v, std::span<const double> a) {
    PetscScalar* p = nullptr;
    VecGetArray(v, &p);
    std::copy(a.begin(), a.end(), p);
    VecRestoreArray(v, &p);
  }

  static PetscIntegrator& self(TS ts) {
    void* ctx = nullptr;
    TSGetApplicationContext(ts, &ctx);
    return *static_cast<PetscIntegrator*>(ctx);
  }

  /// Evaluates one term (or all of f) into F: the discretisation sees spans over the arrays.
  PetscErrorCode eval(PetscReal t, Vec U, Vec F, int which) {
    const PetscScalar* u = nullptr;
    PetscScalar* f = nullptr;
    PetscErrorCode code = VecGetArrayRead(U, &u);
    if (code) return code;
    code = VecGetArray(F, &f);
    if (code) return code;
    std::span<const double> us(u, y_.size());
    const std::span<double> fs(f, y_.size());
    bool ok = true;
    try {
      throw_if_interrupted();
      if (scaled_) {  // f(y_ref + w u) / w: du/dt
        to_physical(u, phys_);
        us = phys_;
      }
      if (which == 0) {
        d_->rhs(t, us, fs);
      } else {
        d_->rhs_term(t, us, fs,
                     which == 1 ? Discretisation::Term::nonstiff : Discretisation::Term::stiff);
      }
      if (scaled_) {
        for (std::size_t i = 0; i < fs.size(); ++i) fs[i] /= w_[i];
      }
    } catch (...) {
      pending_ = std::current_exception();
      ok = false;
    }
    VecRestoreArray(F, &f);
    VecRestoreArrayRead(U, &u);
    if (which == 2) {
      ++stats_.rhs_evals_implicit;
    } else {
      ++stats_.rhs_evals_explicit;
    }
    ++stats_.rhs_evals;
    return ok ? 0 : PETSC_ERR_USER;
  }

  static PetscErrorCode rhs_full(TS, PetscReal t, Vec U, Vec F, void* ctx) {
    return static_cast<PetscIntegrator*>(ctx)->eval(t, U, F, 0);
  }
  static PetscErrorCode rhs_nonstiff(TS, PetscReal t, Vec U, Vec F, void* ctx) {
    return static_cast<PetscIntegrator*>(ctx)->eval(t, U, F, 1);
  }
  /// IFunction of the IMEX split: F = udot - f_stiff(t, u).
  static PetscErrorCode ifunction_stiff(TS, PetscReal t, Vec U, Vec Udot, Vec F, void* ctx) {
    auto& s = *static_cast<PetscIntegrator*>(ctx);
    PetscErrorCode code = s.eval(t, U, F, 2);
    if (code) return code;
    return VecAYPX(F, -1.0, Udot);  // F = udot - F
  }

  void read_counters(PetscInt& snes, PetscInt& ksp, PetscInt& rej) const {
    TSGetSNESIterations(ts_, &snes);
    TSGetKSPIterations(ts_, &ksp);
    TSGetStepRejections(ts_, &rej);
  }

  /// Before each step: V^n for the post-step, the fixed step, and counter baselines.
  static PetscErrorCode pre_step(TS ts) {
    auto& s = self(ts);
    try {
      PetscReal t = 0;
      TSGetTime(ts, &t);
      Vec U = nullptr;
      TSGetSolution(ts, &U);
      const PetscScalar* u = nullptr;
      VecGetArrayRead(U, &u);
      s.to_physical(u, s.y_prev_);
      VecRestoreArrayRead(U, &u);
      s.t_prev_ = t;
      if (!s.opt_.adaptive) {
        const double stable = s.props_.is_explicit ? s.d_->max_stable_dt(s.y_prev_)
                                                   : s.d_->max_stable_dt_nonstiff(s.y_prev_);
        TSSetTimeStep(ts, next_fixed_step(s.cfl_, stable, t, s.target_, s.stats_.steps));
      } else {
        // A contact that closes caps this step and the ones TSAdapt chooses after it
        // (AdaptiveStepCap; PETSC_MAX_REAL, TSAdapt's default: no limit).
        const double cap = s.step_cap_.next(*s.d_, s.y_prev_);
        TSAdapt adapt = nullptr;
        PetscReal hmin = 0, hmax = 0, h = 0;
        TSGetAdapt(ts, &adapt);
        TSAdaptGetStepLimits(adapt, &hmin, &hmax);
        TSAdaptSetStepLimits(adapt, hmin, std::isfinite(cap) ? cap : PETSC_MAX_REAL);
        TSGetTimeStep(ts, &h);
        if (h > cap) TSSetTimeStep(ts, cap);
      }
      s.read_counters(s.snes0_, s.ksp0_, s.rej0_);
      return 0;
    } catch (...) {
      s.pending_ = std::current_exception();
      TSSetConvergedReason(ts, TS_CONVERGED_USER);
      return PETSC_ERR_USER;
    }
  }

  /// After each accepted step: FCT (d.post_step on V^n and V~), TSRestartStep if it changed
  /// the state, counters, observer.
  static PetscErrorCode post_step(TS ts) {
    auto& s = self(ts);
    // TSSolve calls the post-step after a step that failed too (its reason set, the time not
    // advanced): that is no accepted step, and the run ends with the failure.
    TSConvergedReason reason = TS_CONVERGED_ITERATING;
    TSGetConvergedReason(ts, &reason);
    if (reason < 0) return 0;
    try {
      PetscReal t = 0;
      TSGetTime(ts, &t);
      const double t_new = reached(t, s.target_) ? s.target_ : t;
      Vec U = nullptr;
      TSGetSolution(ts, &U);
      const std::span<double> us(s.y_);  // the physical state, post-processed in place
      {
        const PetscScalar* ur = nullptr;
        VecGetArrayRead(U, &ur);
        s.to_physical(ur, us);
        VecRestoreArrayRead(U, &ur);
      }
      std::copy(us.begin(), us.end(), s.scratch_.begin());
      s.d_->post_step(t_new, t_new - s.t_prev_, s.y_prev_, us);
      const bool changed = !std::equal(us.begin(), us.end(), s.scratch_.begin());
      // The solution is written only when the post-step changed it: a write access
      // (VecGetArray / VecRestoreArray) raises the Vec's state, and PETSc then restarts the
      // method as after TSRestartStep. Taken every step, it had restarted -ts_type bdf every
      // step (its BDF1 half step and BDF2 start: orders 2 to 6 bitwise the same, first-order
      // convergence; outside sweep 8) and cost the FSAL Runge-Kutta tables one right-hand side
      // per step (rk 3bs: 4 instead of 3). Compared whatever needs_post_step() says (a copy of
      // the state per step), so a post-step that changes the state is never lost.
      if (changed) {
        PetscScalar* u = nullptr;
        VecGetArray(U, &u);
        s.to_scaled(us, u);
        VecRestoreArray(U, &u);
        TSRestartStep(ts);
      }
      PetscInt snes = 0, ksp = 0, rej = 0;
      s.read_counters(snes, ksp, rej);
      s.stats_.nonlinear_iterations += std::max<PetscInt>(0, snes - s.snes0_);
      s.stats_.linear_iterations += std::max<PetscInt>(0, ksp - s.ksp0_);
      s.stats_.rejected_steps += std::max<PetscInt>(0, rej - s.rej0_);
      ++s.stats_.steps;
      ++s.stats_.post_steps;
      s.stats_.last_dt = t_new - s.t_prev_;
      s.t_ = t_new;
      if (s.observer_) s.observer_->on_step(s.t_, s.stats_.last_dt, s.stats_.steps, s.y_);
      return 0;
    } catch (...) {
      s.pending_ = std::current_exception();
      TSSetConvergedReason(ts, TS_CONVERGED_USER);  // stops TSSolve; advance_to rethrows
      return 0;
    }
  }

  std::string options_, where_;
  double cfl_;
  AdaptiveStepCap step_cap_;  ///< adaptive steps: the contact cap (core/integrator.hpp)
  SolverOptions opt_;
  IntegratorProperties props_;
  std::string type_;
  Discretisation* d_ = nullptr;
  StepObserver* observer_ = nullptr;
  double t_ = 0, t_prev_ = 0, target_ = 0;
  std::vector<double> y_, y_prev_, scratch_;  ///< state copy (state()), V^n, change check
  bool scaled_ = false;                        ///< implicit types: set_scaling
  std::vector<double> w_, y_ref_, phys_;       ///< scales, offsets, y of the eval's u
  IntegratorStats stats_;
  PetscInt snes0_ = 0, ksp0_ = 0, rej0_ = 0;
  std::exception_ptr pending_;
  TS ts_ = nullptr;
  Vec u_ = nullptr, vatol_ = nullptr;
  PetscOptions opts_ = nullptr;
};

}  // namespace

void register_petsc_integrators(Registry<IntegratorFactory>& r) {
  std::vector<std::string> refused;
  for (const auto& [type, why] : kUnsupportedTypes) refused.push_back(type);
  const std::string but = fmt::format("{}", fmt::join(refused, ", "));
  r.add("petsc",
        "PETSc TS by options string (options: \"-ts_type rk -ts_rk_type 3bs\"; any -ts_type but " +
            but + ", refused with the reason; implicit types Newton-Krylov with -snes_mf); FCT "
                  "through TSSetPostStep",
        [but](Params& block, double cfl) -> std::unique_ptr<Integrator> {
          const std::string options = block.get<std::string>(
              "options", kDefaultOptions,
              "PETSc TS options, e.g. \"-ts_type ssp -ts_ssp_type rks3\" (any -ts_type of this "
              "PETSc but " + but + "; implicit types get -snes_mf -ksp_type gmres -pc_type none "
              "unless set)");
          const SolverOptions o = read_solver_options(block, false);
          return std::make_unique<PetscIntegrator>(options, block.where("options"), cfl, o);
        });
}

}  // namespace fctlab
