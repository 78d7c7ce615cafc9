#include "core/run.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <optional>
#include <cstdio>
#include <cstring>

#include "core/build_info.hpp"
#include "core/errors.hpp"
#include "core/output.hpp"
#include "core/simd.hpp"

namespace fctlab {

namespace {

std::atomic<bool> g_interrupt{false};  ///< ends the run in progress (a signal, a watchdog)
std::atomic<bool> g_signalled{false};  ///< a signal arrived (InterruptScope)
std::atomic<int> g_signal{0};          ///< the last one (for the run's message)
int g_scope_depth = 0;                 ///< InterruptScopes alive (one thread: the run's)
extern "C" void on_signal(int sig) {
  g_signal.store(sig);
  g_signalled.store(true);
  g_interrupt.store(true);
}
/// "by SIGTERM" for the signals InterruptScope catches, "by signal N" otherwise; "" when the
/// run was stopped without a signal (request_interrupt).
std::string signal_words() {
  if (!g_signalled.load()) return "";
  switch (const int sig = g_signal.load()) {
    case SIGINT: return " by SIGINT";
    case SIGTERM: return " by SIGTERM";
    case SIGHUP: return " by SIGHUP";
    default: return fmt::format(" by signal {}", sig);
  }
}

using Interrupted = StepInterrupted;  // (core/integrator.hpp)

using Clock = std::chrono::steady_clock;

/// YAML scalar -> JSON number/bool/string; maps and lists recursively.
nlohmann::json to_json(const YAML::Node& n) {
  if (n.IsMap()) {
    nlohmann::json j = nlohmann::json::object();
    for (auto it = n.begin(); it != n.end(); ++it) j[it->first.Scalar()] = to_json(it->second);
    return j;
  }
  if (n.IsSequence()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& c : n) j.push_back(to_json(c));
    return j;
  }
  if (!n.IsScalar()) return nullptr;
  const std::string& s = n.Scalar();
  if (s == "true") return true;
  if (s == "false") return false;
  try {
    std::size_t pos = 0;
    const double v = std::stod(s, &pos);
    if (pos == s.size()) return v;
  } catch (const std::exception&) {
  }
  return s;
}

/// How a run shows its progress: not at all (--quiet, studies), one line rewritten in place on
/// a terminal (stderr), or, when stderr is not a terminal (a batch job's log), a full line on
/// stdout every RunOptions::log_interval seconds once the run has taken that long (stderr
/// stays free for the one message of a failure, CONTRACT.md).
enum class ProgressMode { none, terminal, log };

/// The run's exact solution while it is affordable: a scene whose waves reverberate past the
/// tracker's budget (ExactTooCostly) loses it, with the reason kept for the summary, and the
/// run goes on without errors from then on (the exact solution is a diagnostic, not the run).
struct ExactTracker {
  const ExactSolution* exact = nullptr;  ///< null: none, or abandoned
  std::string abandoned;                 ///< why and when it was dropped (empty: it was not)
  double abandoned_at = 0;               ///< run time at which it was dropped, s
  void abandon(const ExactTooCostly& e, double t) {
    exact = nullptr;
    abandoned = e.what();
    abandoned_at = t;
  }
};

/// The most steps a run may take (RunObserver's crawl test, check_step_budget).
constexpr double kMaxSteps = 1e9;

}  // namespace

bool all_finite(std::span<const double> y) { return simd::all_finite(y); }

namespace {

/// Per-step checks (always on, O(N)): finite state, interruption; and the progress line.
class RunObserver final : public StepObserver {
 public:
  RunObserver(const Discretisation& d, ExactTracker& exact, double e0, double t_end,
              ProgressMode progress, double log_interval)
      : d_(d), exact_(exact), e0_(e0), fields_(d.fields()), t_end_(t_end), progress_(progress),
        log_interval_(log_interval), start_(Clock::now()), last_(start_) {}

  void on_step(double t, double dt, long step, std::span<const double> y) override {
    const auto start = checks_ ? Clock::now() : Clock::time_point{};
    checks(t, dt, step, y);
    if (checks_) {
      checks_->seconds += std::chrono::duration<double>(Clock::now() - start).count();
      ++checks_->calls;
    }
  }
  /// The energy test at a stop of the run loop (each output time, the end): a blow-up in the
  /// steps since the last of the every-16-steps tests, or in a run of fewer than 16 steps, had
  /// ended "completed" (outside sweep 8: FD forward Euler, 15 steps, 8.1 x the exact energy,
  /// status 0; one step more and it was status 3).
  void check_stop(double t, long step, std::span<const double> y) { check_energy(t, step, y); }
  /// Times the per-step checks into `phase` (RunOptions::timers).
  void time_checks(PhaseTime* phase) { checks_ = phase; }
  /// Appended to the instability messages: what the user can change.
  void set_hint(std::string hint) { hint_ = std::move(hint); }
  /// Ends an open terminal progress line.
  void end_line() {
    if (shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  void checks(double t, double dt, long step, std::span<const double> y) {
    if (!all_finite(y)) {
      for (std::size_t i = 0; i < y.size(); ++i) {
        if (!std::isfinite(y[i])) fail_non_finite(t, dt, step, y, i);  // the first one
      }
    }
    try {
      d_.check_state(t, y);
    } catch (const NumericalError&) {
      check_energy(t, step, y);  // a blow-up that has also tangled the grid: name the blow-up
      throw;
    }
    if ((step & 15) == 0) check_energy(t, step, y);
    if ((step & (kCrawlWindow - 1)) == 0) check_crawl(t, step);
    if (g_interrupt.load()) throw Interrupted{};
    if (progress_ != ProgressMode::none && (step & 63) == 0) show_progress(t, dt, step);
  }

  void show_progress(double t, double dt, long step) {
    const auto now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double since = std::chrono::duration<double>(now - last_).count();
    const bool terminal = progress_ == ProgressMode::terminal;
    if (terminal ? (elapsed <= 1.0 || since <= 0.25) : since < log_interval_) return;
    last_ = now;
    const double frac = std::clamp(t / t_end_, 0.0, 1.0);
    const double eta = frac > 0 ? elapsed * (1 - frac) / frac : 0;
    if (terminal) {
      std::fprintf(stderr, "\r  t = %.4e s  %5.1f %%  step %ld  dt = %.3e s  eta %.0f s   ", t,
                   100 * frac, step, dt, eta);
      std::fflush(stderr);
      shown_ = true;
    } else {
      std::printf("  t = %.4e s  %5.1f %%  step %ld  dt = %.3e s  elapsed %.3g s  eta %.3g s\n",
                  t, 100 * frac, step, dt, elapsed, eta);
      std::fflush(stdout);
    }
  }

  [[noreturn]] void fail_non_finite(double t, double dt, long step, std::span<const double> y,
                                    std::size_t i) const {
    std::string field = "state", where;
    for (const auto& f : fields_) {
      if (i >= f.offset && i < f.offset + f.size) {
        field = f.name;
        where = fmt::format(" at index {} of {}", i - f.offset, f.size);
      }
    }
    throw NumericalError(fmt::format("non-finite {} ({}){} at t = {:.6e} s, step {}, dt = {:.3e} s "
                                     "(discretisation {}): the run is unstable{}",
                                     field, y[i], where, t, step, dt, d_.name(), hint_));
  }

  /// Instability test (cheap, every 16 steps): the total energy may not exceed twice the
  /// largest exact energy of the checks so far (the schemes here are conservative or
  /// dissipative; growth by a factor 2 is a blow-up), or 100 times the initial energy where no
  /// exact solution exists. The largest so far, not the exact energy at t: with an end driven
  /// at a prescribed velocity the exact energy returns to zero (a bar free at the other end is
  /// at rest and unstressed again every 4 transits), where any numerical solution, with its
  /// dispersion or diffusion, holds more than twice it.
  void check_energy(double t, long step, std::span<const double> y) {
    const double e = d_.totals(y).energy();
    if (exact_.exact) {
      try {
        exact_peak_ = std::max(exact_peak_, exact_.exact->energy(t));
      } catch (const ExactTooCostly& err) {
        exact_.abandon(err, t);
      }
    }
    // Without an exact solution (none, or dropped), 100 x the largest reference energy known.
    const bool exact_ref = exact_.exact != nullptr;
    const double ref = exact_ref ? 2.0 * std::max(exact_peak_, e0_)
                                 : 100.0 * std::max(exact_peak_, e0_);
    if (!(ref > 0) || e <= ref) return;
    const FieldRange v = d_.kick_range();
    std::size_t worst = v.offset;
    for (std::size_t i = v.offset; i < v.offset + v.size; ++i)
      if (std::abs(y[i]) > std::abs(y[worst])) worst = i;
    throw NumericalError(fmt::format(
        "instability detected at t = {:.6e} s, step {}: total energy {:.4e} J/m^2 exceeds {:.4e} "
        "({}); largest |{}| = {:.4e} at index {} of {} (discretisation {}){}",
        t, step, e, ref,
        exact_ref ? "twice the largest exact energy so far"
                  : (exact_peak_ > e0_ ? "100 x the largest exact energy before the exact "
                                         "solution was dropped"
                                       : "100 x the initial energy"),
        v.name,
        std::abs(y[worst]), worst - v.offset, v.size, d_.name(), hint_));
  }

  /// Step-size collapse (every kCrawlWindow steps): a run whose steps have shrunk so far that
  /// the rest of it would take more than kMaxSteps steps at the rate of the last window is
  /// stopped, rather than left to crawl for days. A single small step (one that lands on an
  /// output time) cannot trigger it: the test uses the mean step of the whole window.
  static constexpr long kCrawlWindow = 4096;  // a power of 2 (the mask above)
  void check_crawl(double t, long step) {
    const double mean_dt = (t - window_t_) / static_cast<double>(kCrawlWindow);
    const bool first = !window_started_;
    window_t_ = t;
    window_started_ = true;
    if (first) return;
    const double remaining = t_end_ - t;
    if (remaining <= 0 || mean_dt * kMaxSteps >= remaining) return;
    throw NumericalError(fmt::format(
        "step size collapse at t = {:.6e} s, step {}: the last {} steps averaged dt = {:.3e} s, "
        "so the remaining {:.3e} s would take more than {:.0e} steps (discretisation {})",
        t, step, kCrawlWindow, mean_dt, remaining, kMaxSteps, d_.name()));
  }

  const Discretisation& d_;
  ExactTracker& exact_;
  double e0_;
  double exact_peak_ = 0;  ///< largest exact energy at the checks so far, J/m^2
  std::vector<FieldRange> fields_;
  double t_end_;
  ProgressMode progress_;
  double log_interval_;  ///< s between progress lines in log mode
  PhaseTime* checks_ = nullptr;  ///< where the checks' time goes, if timed
  bool shown_ = false;  ///< a terminal progress line is open (end_line closes it)
  Clock::time_point start_, last_;
  std::string hint_;
  double window_t_ = 0;    ///< time at the start of the current crawl window, s
  bool window_started_ = false;  ///< false until the first window has begun
};

/// Relative growth of the total energy over a run without boundary work above which the
/// summary warns (a completed run; the stability study's default test.energy_growth).
constexpr double kEnergyGrowthWarning = 0.01;
/// A completed run whose final momentum differs from the exact solution's by more than this
/// fraction of the bodies' momenta is warned about (summary).
constexpr double kMomentumErrorWarning = 0.01;

/// An instability the energy test cannot see: one confined to a light body (a gas layer on
/// steel) carries too little energy to show in the total (found by fuzzing: |v| 1600 m/s in
/// a scene whose exact velocities stay within 0 .. 1 m/s, status 0). At every output time a
/// field that leaves the exact solution's range by more than kMaxExcursion times the scene's
/// scale of that field (velocity: the spread of the initial and prescribed velocities;
/// stress: the largest impedance times it, the stress of a rigid-wall impact) is a numerical
/// failure. Ringing of the unstabilised schemes stays near 0.3 of the largest jump, far below.
constexpr double kMaxExcursion = 10;
/// The scene's scale of a field (m/s, Pa): velocity the spread of the initial and prescribed
/// velocities, stress the largest impedance times it (the stress of a rigid-wall impact).
double field_scale(const Scene& s, Field f) {
  double z = 0;
  for (const auto& m : s.materials) z = std::max(z, m.model->impedance());
  return f == Field::velocity ? s.velocity_scale() : z * s.velocity_scale();
}
void check_excursion(const std::vector<ProfilePoint>& prof, const ExactSolution& exact, Field f,
                     double t, const Scene& s, long step) {
  const double scale = field_scale(s, f);
  const auto [lo, hi] = exact.range(f, t);
  double worst = 0, at = 0;
  for (const ProfilePoint& p : prof) {
    const double u = f == Field::velocity ? p.velocity : p.stress;
    if (!std::isfinite(u)) continue;  // (FD: the field is not defined at this point)
    const double out = std::max(u - hi, lo - u);
    if (out > worst) {
      worst = out;
      at = p.X;
    }
  }
  if (worst > kMaxExcursion * scale) {
    throw NumericalError(fmt::format(
        "instability detected at output time t = {:.6e} s, step {}: {} leaves the exact range "
        "[{:.4g}, {:.4g}] by {:.4g} at X = {:.6g} m, more than {} x the scene's {} scale {:.4g} "
        "(an instability in a light body, which the total energy does not show)",
        t, step, field_name(f), lo, hi, worst, at, kMaxExcursion, field_name(f), scale));
  }
}

nlohmann::json error_json(const FieldError& e) {
  auto num = [](double v) -> nlohmann::json { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
  return {{"time", e.time},           {"field", field_name(e.field)},
          {"L1", e.L1},               {"L2", e.L2},
          {"Linf", e.Linf},           {"overshoot", e.overshoot},
          {"undershoot", e.undershoot}, {"front_width", num(e.front_width)},
          {"total_variation", e.total_variation},
          {"exact_total_variation", e.exact_total_variation}};
}

/// The exact piecewise-constant field at time t as plot-ready breakpoints: each body's ends
/// and both sides of every jump (rows time,field,X,value; a blank X separates bodies).
std::string exact_breakpoints(const ExactSolution& exact, const Scene& s, Field f, double t) {
  std::string out;
  const auto jumps = exact.jumps(f, t);
  for (const auto& b : s.bodies) {
    auto row = [&](double X, double v) {
      out += fmt::format("{},{},{},{:.10g}\n", t, field_name(f), X, v);  // t and X exact
    };
    const double eps = 1e-9 * b.length();
    row(b.from, exact.value(f, b.from + eps, t));
    for (const auto& j : jumps) {
      if (j.X > b.from && j.X < b.to) {
        row(j.X, j.left);
        row(j.X, j.right);
      }
    }
    row(b.to, exact.value(f, b.to - eps, t));
    out += fmt::format("{},{},,\n", t, field_name(f));
  }
  return out;
}

}  // namespace

void create_output_folder(const std::filesystem::path& dir) {
  try {
    std::filesystem::create_directories(dir);
  } catch (const std::filesystem::filesystem_error& e) {
    const std::string what =
        fmt::format("output folder '{}' (--out): {}", dir.string(), e.code().message());
    // A path through or onto a file is a bad argument (status 2; found by a sweep of unseen
    // scenes, where it was 1, and for studies by a sweep of study files); a folder the system
    // refuses (permissions, a full or read-only disk) is not the input's fault (1).
    if (e.code() == std::errc::not_a_directory || e.code() == std::errc::file_exists) {
      throw InputError(what + "; expected a folder, or a path where one can be made");
    }
    throw std::runtime_error(what);
  }
}

void request_interrupt() { g_interrupt.store(true); }

void throw_if_interrupted() {
  if (g_interrupt.load(std::memory_order_relaxed)) throw StepInterrupted{};
}

bool interrupt_signalled() { return g_signalled.load(); }

InterruptScope::InterruptScope() {
  // A signal the caller has set to be ignored stays ignored (nohup ignores SIGHUP, a shell's
  // background job SIGINT), as POSIX programs do.
  const auto catch_unless_ignored = [](int sig) {
    auto old = std::signal(sig, on_signal);
    if (old == SIG_IGN) std::signal(sig, SIG_IGN);
    return old;
  };
  old_int_ = catch_unless_ignored(SIGINT);
  old_term_ = std::signal(SIGTERM, on_signal);
  old_hup_ = catch_unless_ignored(SIGHUP);
  ++g_scope_depth;
}

InterruptScope::~InterruptScope() {
  std::signal(SIGINT, old_int_);
  std::signal(SIGTERM, old_term_);
  std::signal(SIGHUP, old_hup_);
  if (--g_scope_depth == 0) g_signalled.store(false);  // the outermost scope has dealt with it
}

std::vector<std::string> Simulation::components() const {
  std::vector<std::string> c = discretisation->components();
  const auto p = integrator->properties();
  c.push_back(fmt::format("integrator: {} (order {}, {} stage{}, {}{}), cfl {}", integrator->name(),
                          p.order, p.stages, p.stages == 1 ? "" : "s",
                          p.is_explicit ? "explicit" : "implicit", p.ssp ? ", SSP" : "",
                          format_number(file.scene.method.integrator.cfl)));
  c.push_back(exact ? "exact solution: linear-elastic characteristics (errors reported)"
                    : "exact solution: none for these materials (errors omitted)");
  return c;
}

Simulation build_simulation(SceneFile file) {
  Simulation sim{std::move(file), nullptr, nullptr, std::nullopt};
  Scene& s = sim.file.scene;
  const auto& dentry =
      discretisations().at(s.method.discretisation, sim.file.method.where("discretisation"));
  // The integrator first (it allocates nothing until init): an implicit one's Newton-Krylov
  // vectors set how many points fit, checked before the discretisation allocates its own.
  const auto& ientry = integrators().at(s.method.integrator.name, sim.file.integrator.where("name"));
  sim.integrator = ientry.make(sim.file.integrator, s.method.integrator.cfl);
  if (!sim.integrator->properties().is_explicit)
    check_memory_fits(s, sim.file.method, kBytesPerPointImplicit, "an implicit run");
  sim.discretisation = dentry.make(s, sim.file.method);
  for (auto& w : sim.discretisation->integrator_warnings(*sim.integrator, s.method.integrator.cfl))
    sim.file.root.context()->warnings.push_back(std::move(w));
  sim.file.finish();  // unknown keys anywhere are errors now
  if (sim.discretisation->needs_post_step() && !sim.integrator->properties().post_step_hook) {
    std::vector<std::string> why;
    if (s.method.stabilisation.fct) why.push_back("FCT");
    if (s.interfaces == InterfaceKind::separable && s.bodies.size() > 1)
      why.push_back("separable contact");
    if (why.empty()) why.push_back("its constraints (e.g. held ends)");
    sim.file.integrator.fail(
        "name", fmt::format("integrator '{}' has no post-step hook, which this scene needs for {} "
                            "(discretisation {}); choose one that `fctlab list` marks post-step, "
                            "or use interfaces: bonded without FCT",
                            s.method.integrator.name, fmt::join(why, " and "),
                            s.method.discretisation));
  }
  if (ExactSolution::available(s)) sim.exact.emplace(s);
  return sim;
}

void check_step_budget(Simulation& sim, std::span<const double> y0) {
  // A scene whose end time needs more than the step budget at the initial stable step ran
  // until the crawl test stopped it as a "step size collapse" (status 3; end_time 1e3 s on
  // a 0.1 m bar, the contract audit of 2026-12-17): an out-of-range input, refused before
  // anything is written. (The multirate methods' steps follow the non-stiff estimate;
  // adaptive ones choose their own.)
  const Scene& s = sim.file.scene;
  const Discretisation& d = *sim.discretisation;
  const double dt0 = s.method.integrator.cfl * d.max_stable_dt_nonstiff(y0);  // s
  if (!(dt0 > 0) || !std::isfinite(dt0)) {  // (0 or inf: a wave speed or spacing beyond range)
    sim.file.root.fail("method", fmt::format("the initial stable step is {:.3g} s (cfl {} times "
                                             "the discretisation's estimate): expected a finite "
                                             "positive step; the materials' wave speeds or the "
                                             "spacing are out of range",
                                             dt0, format_number(s.method.integrator.cfl)));
  }
  const double steps = s.end_time / dt0;
  if (!sim.integrator->properties().adaptive && std::isfinite(steps) && steps > kMaxSteps) {
    sim.file.root.fail(
        "end_time", fmt::format("end time {:.4g} s needs about {:.2g} steps of {:.3g} s (cfl {} "
                                "times the initial stable step); at most {:.0e} are allowed: "
                                "expected a shorter end time or a coarser spacing",
                                s.end_time, steps, dt0, format_number(s.method.integrator.cfl),
                                kMaxSteps));
  }
}

RunResult run_simulation(Simulation& sim, const RunOptions& options) {
  RunResult r;
  const Scene& s = sim.file.scene;
  Discretisation& d = *sim.discretisation;
  Integrator& integ = *sim.integrator;
  const bool write = !options.out_dir.empty();
  std::vector<double> y0(d.size());
  d.initial_state(y0);
  check_step_budget(sim, y0);
  // With timers the integrator sees the discretisation through the timing decorator (the
  // same calls, the same numbers). Set up before the output folder is touched: the set-up's
  // own input checks (PETSc's unread options, status 2) had emptied the folder of an earlier
  // run and left a resolved.yaml of the refused scene (a sweep of unseen scenes, 2026-12-18).
  std::optional<TimedDiscretisation> timed;
  if (options.timers) timed.emplace(d);
  // (A request left from an earlier run must not stop the set-up's right-hand sides: the
  // adapters check for one in each, core/integrator.hpp; the time loop below re-arms it.)
  g_interrupt.store(false);
  integ.init(timed ? static_cast<Discretisation&>(*timed) : d, 0.0, y0);
  if (write) {
    create_output_folder(options.out_dir);
    try {
      // The files of an earlier run in the same folder go first: a run that fails before
      // its first output time must not leave another run's profiles beside its summary.
      for (const char* f : {"profiles.csv", "exact.csv", "summary.json"})
        std::filesystem::remove(options.out_dir / f);
      remove_stale_temporaries(options.out_dir, {"profiles.csv", "exact.csv", "summary.json",
                                                 "resolved.yaml", "profiles.spool"});
    } catch (const std::filesystem::filesystem_error& e) {
      throw std::runtime_error(fmt::format("output folder '{}' (--out): {}",
                                           options.out_dir.string(), e.code().message()));
    }
    write_atomic(options.out_dir / "resolved.yaml", sim.file.resolved_yaml());
  }
  std::vector<std::string> body_names;
  for (const auto& b : s.bodies) body_names.push_back(b.name);

  r.initial = d.totals(y0);

  const bool tty = ::isatty(::fileno(stderr)) != 0;
  const ProgressMode progress = options.quiet ? ProgressMode::none
                                : tty         ? ProgressMode::terminal
                                              : ProgressMode::log;
  ExactTracker exact;
  if (sim.exact) exact.exact = &*sim.exact;
  RunObserver observer(d, exact, r.initial.energy(), s.end_time, progress, options.log_interval);
  RunTimers timers;
  if (options.timers) observer.time_checks(&timers.checks);
  observer.set_hint(fmt::format(
      ". Integrator {} at cfl {}: {}; a smaller method.integrator.cfl, or a stabilisation, may run",
      s.method.integrator.name, format_number(s.method.integrator.cfl),
      integ.properties().is_explicit
          ? "every explicit method has its own stable Courant number on each discretisation "
            "(studies/stability.yaml measures them)"
          : "an implicit method is stable at large steps but not necessarily accurate there"));
  // The rows go to a spool file as each output time is done (output.hpp), none when the run
  // writes no files.
  std::optional<ProfileTable> table;
  if (write) table.emplace(options.out_dir / fmt::format(".profiles.spool.tmp.{}", ::getpid()));
  std::string exact_text = "time,field,X,value\n";
  // SIGINT, SIGTERM and SIGHUP (the terminal closed) end the run after the current step, its
  // finished files kept. A watchdog's request of an earlier run is forgotten, a signal that
  // arrived before this run (a study's, between its runs: InterruptScope) is not.
  g_interrupt.store(g_signalled.load());
  const InterruptScope signals;

  std::vector<double> stops = s.output_times;
  if (stops.back() < s.end_time) stops.push_back(s.end_time);
  double solve = 0;
  // profiles.csv and exact.csv are rewritten whole (atomically) after an output time when the
  // time since their last write is at least kWriteRatio times what that write took, and always
  // after the last output time and when the run ends early (failure, interruption): so that
  // writing them costs a bounded fraction of the run instead of growing with the square of
  // the number of output times (found by fuzzing: 2000 output times took 149 s for a 0.04 s
  // solve), while a run killed outright loses at most the outputs since the last write.
  constexpr double kWriteRatio = 10;
  bool unwritten = false;
  double last_write_cost = 0;  // s
  Clock::time_point last_write_end{};
  const auto write_outputs = [&] {
    if (!write || !unwritten) return;
    const auto w0 = Clock::now();
    table->publish(options.out_dir / "profiles.csv");
    if (sim.exact) write_atomic(options.out_dir / "exact.csv", exact_text);  // (so far)
    last_write_end = Clock::now();
    last_write_cost = std::chrono::duration<double>(last_write_end - w0).count();
    unwritten = false;
  };
  try {
    for (double T : stops) {
      const auto t0 = Clock::now();
      integ.advance_to(T, &observer);
      solve += std::chrono::duration<double>(Clock::now() - t0).count();
      observer.check_stop(integ.time(), integ.stats().steps, integ.state());
      const bool is_output =
          std::find(s.output_times.begin(), s.output_times.end(), T) != s.output_times.end();
      if (!is_output) continue;
      const auto out_start = Clock::now();
      const auto prof = d.profile(integ.state());
      if (table) table->append(T, prof, body_names);
      if (exact.exact) {
        try {
          std::vector<FieldError> errors;
          std::string breakpoints;
          for (Field f : {Field::velocity, Field::stress}) {
            errors.push_back(
                measure_error(prof, *exact.exact, f, T, s.method.spacing, field_scale(s, f)));
            breakpoints += exact_breakpoints(*exact.exact, s, f, T);
            check_excursion(prof, *exact.exact, f, T, s, integ.stats().steps);
          }
          r.errors.insert(r.errors.end(), errors.begin(), errors.end());
          exact_text += breakpoints;
        } catch (const ExactTooCostly& e) {
          exact.abandon(e, T);
        }
      }
      unwritten = true;
      const double since = std::chrono::duration<double>(Clock::now() - last_write_end).count();
      if (T >= s.output_times.back() || since >= kWriteRatio * last_write_cost) write_outputs();
      timers.output_seconds += std::chrono::duration<double>(Clock::now() - out_start).count();
    }
  } catch (const NumericalError& e) {
    r.status = "failed";
    r.message = e.what();
    r.exit_status = kExitNumerical;
  } catch (const Interrupted&) {
    r.status = "interrupted";
    r.message = fmt::format("interrupted{} at t = {:.6e} s", signal_words(), integ.time());
    r.exit_status = kExitOther;
  } catch (const std::bad_alloc&) {
    // Ends the run like a failure, with its summary (it had been "std::bad_alloc" alone, no
    // summary: an outside sweep under a memory limit). What was allocated for the step is
    // released as the exception leaves it, so the summary can still be written.
    r.status = "failed";
    r.message = fmt::format("out of memory at t = {:.6e} s (the machine, or a limit on the "
                            "process, has less free memory than {:.3g} points need at "
                            "method.spacing {} m: expected a coarser spacing or fewer points)",
                            integ.time(), s.reference_length() / s.method.spacing,
                            format_number(s.method.spacing));
    r.exit_status = kExitOther;
  } catch (...) {
    try {
      write_outputs();  // what the run finished, before the error goes on
    } catch (...) {
    }
    throw;
  }
  write_outputs();  // a failed or interrupted run's outputs not yet written
  observer.end_line();

  r.wall_seconds = solve;
  r.stats = integ.stats();
  if (timed) {
    timers.phases = timed->times();
    r.timers = timers;
  }
  r.final = d.totals(integ.state());

  nlohmann::json j;
  j["scene"] = s.name;
  j["status"] = r.status;
  if (!r.message.empty()) j["message"] = r.message;
  j["method"] = to_json(sim.file.method.resolved());
  j["components"] = sim.components();
  const BuildInfo& build = build_info();
  j["build"] = {{"version", build.version},
                {"commit", build.commit},
                {"compiler", build.compiler},
                {"build_type", build.build_type}};
  j["end_time"] = s.end_time;
  j["reached_time"] = integ.time();
  j["wall_seconds"] = r.wall_seconds;
  j["steps"] = r.stats.steps;
  j["rhs_evals"] = r.stats.rhs_evals;
  j["rhs_evals_explicit"] = r.stats.rhs_evals_explicit;
  j["rhs_evals_implicit"] = r.stats.rhs_evals_implicit;
  j["rejected_steps"] = r.stats.rejected_steps;
  j["nonlinear_iterations"] = r.stats.nonlinear_iterations;
  j["linear_iterations"] = r.stats.linear_iterations;
  j["fct_corrections"] = d.stats().corrections;
  if (r.timers) {
    // Seconds and calls per phase; "integrator" is the rest of the solve (stage combinations,
    // Newton and Krylov iterations, copies), "output" lies outside the solve time.
    const RunTimers& t = *r.timers;
    const auto phase = [](const PhaseTime& p) {
      return nlohmann::json{{"seconds", p.seconds}, {"calls", p.calls}};
    };
    const double timed_parts =
        t.phases.rhs.seconds + t.phases.post_step.seconds + t.phases.stable_step.seconds +
        t.checks.seconds;
    j["timers"] = {{"solve_seconds", r.wall_seconds},
                   {"rhs", phase(t.phases.rhs)},
                   {"post_step", phase(t.phases.post_step)},
                   {"stable_step", phase(t.phases.stable_step)},
                   {"checks", phase(t.checks)},
                   {"integrator_seconds", std::max(0.0, r.wall_seconds - timed_parts)},
                   {"output_seconds", t.output_seconds}};
  }
  if (sim.exact) {
    j["errors"] = nlohmann::json::array();
    for (const auto& e : r.errors) j["errors"].push_back(error_json(e));
  }
  // Changes relative to the initial value; a scene starting at rest and driven by a
  // boundary has initial momentum and energy 0 (or round-off), and the ratio read 1e305
  // (fuzzing of 2026-12-17): below 1e-12 of the final value the change is relative to the
  // final value instead, and "..._change_relative_to" says which.
  // A scene whose bodies all start at rest counts as at rest too: on FD a driven end's node
  // starts at the boundary's velocity, and its energy alone made the change relative to the
  // initial value read 3524 where SPH, whose driven end is a ghost set, read 1 (a sweep of
  // unseen scenes, 2026-12-18).
  const bool bodies_at_rest = std::all_of(s.bodies.begin(), s.bodies.end(),
                                          [](const Body& b) { return b.velocity == 0.0; });
  auto rel = [bodies_at_rest](double a, double b) {
    const bool at_rest = bodies_at_rest || std::abs(a) <= 1e-12 * std::abs(b);
    const double scale = at_rest ? std::abs(b) : std::abs(a);
    return std::pair{scale > 0 ? (b - a) / scale : 0.0, at_rest ? "final" : "initial"};
  };
  // Momentum against the sum of the bodies' initial momenta, sum_b rho_b L_b |v_b| (Pa s),
  // where the total is 0 or round-off beside it (a head-on impact of equal bodies: relative
  // to the total it read 1 on FD and 720 on SPH, conserved to round-off; outside sweep 7).
  double bodies_momentum = 0;
  for (const Body& b : s.bodies) {
    bodies_momentum += s.material_of(b).density() * b.length() * std::abs(b.velocity);
  }
  auto [dp, dp_to] = rel(r.initial.momentum, r.final.momentum);
  if (!bodies_at_rest && std::abs(r.initial.momentum) <= 1e-9 * bodies_momentum) {
    dp = (r.final.momentum - r.initial.momentum) / bodies_momentum;
    dp_to = "bodies";
  }
  const auto [de, de_to] = rel(r.initial.energy(), r.final.energy());
  j["conservation"] = {
      {"mass_initial", r.initial.mass},
      {"mass_final", r.final.mass},
      {"momentum_initial", r.initial.momentum},
      {"momentum_final", r.final.momentum},
      {"momentum_relative_change", dp},
      {"momentum_change_relative_to", dp_to},
      {"energy_initial", r.initial.energy()},
      {"energy_final", r.final.energy()},
      {"energy_relative_change", de},
      {"energy_change_relative_to", de_to},
      {"kinetic_energy_final", r.final.kinetic_energy},
      {"strain_energy_final", r.final.strain_energy},
  };
  std::optional<double> exact_momentum, exact_energy;  // Pa s, J/m^2, at the end of the run
  if (exact.exact) {
    try {
      const double p = exact.exact->momentum(integ.time()), e = exact.exact->energy(integ.time());
      exact_momentum = p;
      exact_energy = e;
      j["conservation"]["exact_momentum_final"] = p;
      j["conservation"]["exact_energy_final"] = e;
    } catch (const ExactTooCostly& err) {
      exact.abandon(err, integ.time());
    }
  }
  if (sim.exact) {
    // Whether the errors cover the whole run: "dropped" when the wave tracking became too
    // costly at some time (errors then cover the output times before it).
    j["exact_solution"] = exact.abandoned.empty()
                              ? nlohmann::json{{"status", "used"}}
                              : nlohmann::json{{"status", "dropped"},
                                               {"dropped_at", exact.abandoned_at},
                                               {"reason", exact.abandoned}};
    r.exact_dropped = exact.abandoned;
  } else {
    j["exact_solution"] = {{"status", "none"}};
  }
  // The scene's warnings (blocks the method does not use, step choices the solver warns
  // about) and the run's (the exact solution dropped), also printed by `fctlab run` on stdout.
  r.warnings = sim.file.warnings();
  if (!r.exact_dropped.empty()) {
    r.warnings.push_back(fmt::format("{}; the exact solution was dropped there, so the errors "
                                     "cover only the output times before it (summary.json "
                                     "exact_solution)",
                                     r.exact_dropped));
  }
  // Energy gained where nothing does work: the schemes here conserve or dissipate energy, so
  // a completed run whose total energy rose is unstable or past its method's limits, though
  // below the run loop's detector (twice the exact energy). Found by a sweep of unseen scenes
  // (2026-12-18): ssprk2 + viscosity on SPH ended with status 0 at +11 % of its energy, and
  // pure SPH gains energy at a stiffness jump. The threshold is the stability study's default
  // test (studies/stability.yaml, test.energy_growth), which calls such runs unstable.
  const auto does_work = [](const Boundary& b) {
    return b.prescribes_velocity() && b.prescribed_velocity() != 0.0;
  };
  if (r.status == "completed" && !does_work(s.left) && !does_work(s.right) &&
      de_to == std::string("initial") && de > kEnergyGrowthWarning) {
    r.warnings.push_back(fmt::format(
        "the total energy rose by {:.3g} % over the run (summary.json conservation), though no "
        "boundary does work on this scene: the schemes here conserve or dissipate energy, so "
        "the gain is numerical (integrator {} at cfl {} on {} with stabilisation {}); a smaller "
        "method.integrator.cfl or a stabilisation may help, and studies/stability.yaml "
        "measures where each method stays within {} %",
        100 * de, s.method.integrator.name, format_number(s.method.integrator.cfl),
        s.method.discretisation, s.method.stabilisation.text(),
        format_number(100 * kEnergyGrowthWarning)));
  }
  // Where a boundary does work, against the exact solution's energy, which counts that work:
  // uncorrected SPH on a bar driven from rest ended 1.5 % (with FCT) to 2.4 % (pure) above
  // it, unwarned (outside sweep 6), where FD and FV end below it (dissipation).
  if (r.status == "completed" && (does_work(s.left) || does_work(s.right)) && exact_energy &&
      *exact_energy > 0 && r.final.energy() > (1 + kEnergyGrowthWarning) * *exact_energy) {
    r.warnings.push_back(fmt::format(
        "the total energy ends {:.3g} % above the exact solution's ({:.6g} against {:.6g} J/m^2, "
        "which counts the work the driven boundaries do; summary.json conservation): the gain is "
        "numerical ({} at cfl {} on {} with stabilisation {})",
        100 * (r.final.energy() / *exact_energy - 1), r.final.energy(), *exact_energy,
        s.method.integrator.name, format_number(s.method.integrator.cfl),
        s.method.discretisation, s.method.stabilisation.text()));
  }
  // Momentum the scheme lost or made: the paper's SPH difference form (eq. 3) does not
  // conserve it, by 1e-4 to 1e-3 on the paper's flyer, but a sweep of unseen scenes
  // (2026-12-18) found a bonded steel | PMMA | copper stack losing 30 % with status 0 and no
  // warning (its energy fell). Against the exact solution's final momentum (the initial one),
  // in units of the bodies' initial momenta sum_b rho_b L_b |v_b|: the scale a head-on impact
  // of equal bodies, total momentum 0, still has.
  // Only where both ends are free: a held end's force changes the momentum, and then the
  // difference measures the waves' timing (uncorrected SPH's 2 % fast waves put a bar driven
  // against a fixed end 7 % low at 12 us) rather than conservation; the L1 errors report that.
  const bool free_ends =
      s.left.kind == Boundary::Kind::free && s.right.kind == Boundary::Kind::free;
  if (r.status == "completed" && exact_momentum && free_ends) {
    const double scale = std::max(std::abs(*exact_momentum), bodies_momentum);  // Pa s
    const double dp_exact = r.final.momentum - *exact_momentum;
    if (scale > 0 && std::abs(dp_exact) > kMomentumErrorWarning * scale) {
      const bool sph = s.method.discretisation == "sph";
      r.warnings.push_back(fmt::format(
          "the total momentum ends {:.3g} % (of the bodies' initial momenta) {} the exact "
          "solution's ({:.6g} against {:.6g} Pa s, summary.json conservation): the scheme "
          "does not conserve it here ({} with stabilisation {}){}",
          100 * std::abs(dp_exact) / scale, dp_exact < 0 ? "below" : "above", r.final.momentum,
          *exact_momentum, s.method.discretisation, s.method.stabilisation.text(),
          sph ? "; the SPH difference form (the paper's eq. 3) conserves it only "
                "approximately, worst where the solution rings at material interfaces, which a "
                "stabilisation (method.stabilisation) damps"
              : ""));
    }
  }
  j["warnings"] = r.warnings;
  r.summary = j;
  if (write) write_atomic(options.out_dir / "summary.json", j.dump(2) + "\n");
  return r;
}

}  // namespace fctlab
