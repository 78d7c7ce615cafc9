#pragma once
// The run loop: build the components a scene asks for, advance to each output time, measure
// errors against the exact solution, write profiles.csv / summary.json / resolved.yaml.
//
// Algorithm (each step timed):
//   1. build   discretisation and integrator from the scene (registries), reject unknown keys;
//   2. write   resolved.yaml (the scene with every default filled in);
//   3. for each output time T: advance_to(T) (solve time measured alone), sample the profile,
//              measure errors, rewrite profiles.csv with every profile so far;
//   4. write   summary.json, also when the run fails or is interrupted (status says how).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/diagnostics.hpp"
#include "core/discretisation.hpp"
#include "core/exact.hpp"
#include "core/integrator.hpp"
#include "core/scene.hpp"
#include "core/timed_discretisation.hpp"

namespace fctlab {

/// The components built for one scene.
struct Simulation {
  SceneFile file;
  std::unique_ptr<Discretisation> discretisation;
  std::unique_ptr<Integrator> integrator;
  std::optional<ExactSolution> exact;  ///< when the scene has one
  /// What `fctlab check` prints: the components this scene builds.
  std::vector<std::string> components() const;
};

/// Builds every component of a scene and validates all keys (InputError on any problem).
Simulation build_simulation(SceneFile file);

struct RunOptions {
  std::filesystem::path out_dir;  ///< created if missing; empty = write no files
  bool quiet = false;             ///< no progress line
  /// When stderr is not a terminal: seconds between the progress lines written to stdout (the
  /// first after that long), so that a batch job's log shows how far a long run has got.
  double log_interval = 30.0;
  /// Time the solve's phases (core/timed_discretisation.hpp): RunResult::timers and
  /// summary.json "timers". Off by default: it costs about 0.1 us per timed call, which the
  /// studies' timed repeats must not pay.
  bool timers = false;
};

/// Where the solve time went (RunOptions::timers), s and calls per phase.
struct RunTimers {
  PhaseTimes phases;  ///< the discretisation's: rhs, post_step, stable_step
  PhaseTime checks;   ///< the run loop's per-step checks (finite, state, energy, interruption)
  double output_seconds = 0;  ///< profiles, error norms and file writes at the output times
};

struct RunResult {
  std::string status = "completed";  ///< completed | interrupted | failed
  std::string message;
  double wall_seconds = 0;           ///< time inside the integrator only, s
  IntegratorStats stats;
  std::vector<FieldError> errors;
  Totals initial, final;
  nlohmann::json summary;
  std::optional<RunTimers> timers;  ///< with RunOptions::timers
  /// Non-empty when the exact solution was dropped during the run (too costly to track; the
  /// errors then cover only the output times before it): why and when.
  std::string exact_dropped;
  std::vector<std::string> warnings;  ///< the scene's and the run's (summary.json "warnings")
  int exit_status = 0;  ///< CONTRACT.md: 0, 1 (interrupted/other), 3 (numerical failure)
};

/// Throws InputError at `end_time` when a fixed-step run would need more than 1e9 steps at
/// the stable step of its initial state y0 (run_simulation and `fctlab check` call it).
void check_step_budget(Simulation& sim, std::span<const double> y0);

/// Runs the simulation to its end time. Never throws for numerical failure or interruption:
/// those end the run with the files written so far and a summary that says how it ended.
RunResult run_simulation(Simulation& sim, const RunOptions& options);

/// The flag the SIGINT/SIGTERM handler sets while a run is in progress.
void request_interrupt();

/// Creates the output folder `dir` (and its parents) if missing: InputError (status 2) when
/// the path runs through or onto a file, std::runtime_error when the system refuses it.
void create_output_folder(const std::filesystem::path& dir);

/// While one is alive, SIGINT, SIGTERM and SIGHUP (unless ignored) are caught: the run in
/// progress ends "interrupted" after its step, and so does every later run_simulation at its
/// first step. run_simulation holds one; a study holds one for its whole length, so that a
/// signal between its runs, during its checks or its plot script neither kills it without its
/// tables nor is lost (an outside sweep, 2026-12-18: of 12 signals to a study, 8 had killed it
/// and 3 been lost).
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  void (*old_int_)(int) = nullptr;
  void (*old_term_)(int) = nullptr;
  void (*old_hup_)(int) = nullptr;
};

/// Whether a signal arrived while the outermost InterruptScope alive now was (it forgets it
/// when it ends).
bool interrupt_signalled();

/// Whether every value of y is finite (std::isfinite of each), the run loop's per-step test
/// of the state: simd::all_finite (core/simd.cpp).
bool all_finite(std::span<const double> y);

}  // namespace fctlab
