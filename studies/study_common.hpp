#pragma once
// Plumbing shared by the study kinds of studies/study.hpp (runs, work_precision, stability):
// override lists, method grids (discretisation x stabilisation x integrator), one run measured
// as a record, a run with a time budget, the progress bar, and the plot-script call.
//
// A method grid, as the work-precision and stability study files write it (block `grid:`):
//
//   discretisations: [fd, sph]                        # a name = [method.discretisation=NAME]
//   stabilisations: [none, viscosity, fct/boris_book, fct/widened, fct/zalesak]
//                                                      # fct/L = [method.stabilisation=fct,
//                                                      #         method.fct.limiter=L]
//   integrators: [leapfrog, ssprk3]                    # a name = [method.integrator.name=NAME]
//   methods:                                           # more, outside the cross product
//     - {label: fv_mc, set: [method.discretisation=fv, method.integrator.name=forward_euler]}
//
// Every axis item is a name or a mapping {label: L, set: [PATH=VALUE, ...]}; a discretisation
// item may also carry its own `stabilisations:` and `integrators:` lists, which replace the
// study's for that discretisation (FV runs its one-step schemes under forward_euler only).
// A combination that the scene rejects (InputError, e.g. fv with viscosity) is "not
// applicable": it is listed in the report with the reason and not run. An axis item that is
// applicable in no combination at all is an input error (a typo must not pass silently).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/diagnostics.hpp"
#include "core/params.hpp"
#include "core/run.hpp"

namespace fctlab::study {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The keys every study file starts with: `study` (its name, default the file's stem: the
/// default output folder) and `description`; `base` is the file's folder, which the study's
/// relative paths (scenes, plot scripts) are taken from.
struct StudyHeader {
  std::filesystem::path base;
  std::string name, description;
};
StudyHeader read_study_header(Params& root, const std::string& file);

/// The report section "Combinations not applicable (not run)": one line per (label, reason);
/// empty when there are none.
std::string not_applicable_section(
    const std::vector<std::pair<std::string, std::string>>& not_applicable);

/// A list of scalars at `key` as texts (one scalar counts as a list of one); empty when
/// absent. Errors say "expected a list of <list_of>" and "item i is not <item>".
std::vector<std::string> read_text_list(Params& p, const std::string& key, const std::string& doc,
                                        const std::string& list_of, const std::string& item);
/// The scene file named at `key` (relative to the study file's folder `base`); Params::fail
/// when it is not a file, so that the message has the study file's line.
std::filesystem::path scene_file_at(Params& p, const std::string& key,
                                    const std::filesystem::path& base);

/// A list of PATH=VALUE overrides at `key` (a text or a list of texts); empty when absent.
/// Each override's origin is the study file's line and key, "FILE:LINE: KEY item I".
std::vector<Override> read_set_list(Params& p, const std::string& key);
/// The override `text` asked for by item `item` of `key` in the study file p reads.
Override set_from(const Params& p, const std::string& key, std::size_t item,
                  const std::string& text);

/// Concatenation of override lists, in order (later ones win).
std::vector<Override> join_sets(std::initializer_list<std::vector<Override>> lists);

/// One wave transit: the time a longitudinal wave takes to cross every body once,
/// sum over bodies of length / wave speed, s.
double transit_time(const Scene& s);

std::string csv_escape(const std::string& s);
/// `s` as the text of one Markdown table cell: every '|' escaped (\|), line breaks as spaces.
std::string markdown_cell(const std::string& s);
/// A number for CSV: 6 significant digits, empty for NaN.
std::string csv_number(double v);

/// One method of a grid: its label (DISC/STAB/INTEG), its axis labels and its overrides.
struct MethodVariant {
  std::string label;
  std::string discretisation, stabilisation, integrator;  ///< the axis labels
  std::vector<Override> sets;
};

/// Reads discretisations/stabilisations/integrators/methods from `block` (file header).
/// `default_integrators` apply when the block names none.
std::vector<MethodVariant> read_method_grid(Params& block,
                                            const std::vector<std::string>& default_integrators);

/// Throws InputError when some axis label of `grid` is applicable nowhere: `applicable[k]`
/// says whether grid[k] built on at least one scene, `reason[k]` why not.
void check_axes_applicable(const std::vector<MethodVariant>& grid,
                           const std::vector<bool>& applicable,
                           const std::vector<std::string>& reason, const std::string& where);

/// What one run measured, with its errors at one output time.
struct RunRecord {
  std::string discretisation, stabilisation, limiter, integrator;
  double cfl = kNaN, spacing = kNaN;
  long points = 0;
  double time = kNaN;  ///< the output time of the errors below (NaN: none measured)
  bool has_errors = false;
  FieldError velocity, stress;
  double L1_rel = kNaN;         ///< velocity L1 / impact-speed scale
  double stress_L1_rel = kNaN;  ///< stress L1 / the largest exact stress range up to that time
  double energy_rel_change = kNaN, momentum_rel_change = kNaN;
  double wall_seconds = kNaN;  ///< solve only (RunResult::wall_seconds)
  long steps = 0, rhs_evals = 0;
  double end_time = kNaN, reached_time = kNaN;
  std::string status, message;  ///< completed | failed | interrupted | timeout | invalid
  bool timed_out = false;
};

/// Describes a run. `error_time` selects the output time (NaN: the last one with errors).
RunRecord describe_run(const Simulation& sim, const RunResult& r, double error_time = kNaN);
/// The method columns (discretisation, stabilisation, limiter, integrator, cfl, spacing)
/// of a simulation that was built but not run.
RunRecord describe_method(const Simulation& sim);

/// run_simulation with a wall-clock budget (s; <= 0 or infinite: none): when it is exceeded,
/// a watchdog requests an interrupt and the run ends "interrupted"; `timed_out` says so.
RunResult run_with_budget(Simulation& sim, const RunOptions& options, double max_seconds,
                          bool& timed_out);

/// Peak resident memory of this process since the last reset, bytes (Linux VmHWM), and a
/// reset of that peak (writes 5 to /proc/self/clear_refs); 0 / false where unsupported.
double peak_rss_bytes();
double current_rss_bytes();
bool reset_peak_rss();

/// The progress display of a study: on a terminal a bar redrawn in place on stderr; else
/// one line per finished item on stderr; nothing at all when quiet.
class Progress {
 public:
  Progress(std::size_t total, bool quiet);
  ~Progress();
  /// The item now running (redraws the bar on a terminal).
  void update(const std::string& label);
  /// One item finished (a line when not a terminal).
  void done(const std::string& label, const std::string& info);
  /// A line of its own (on a terminal above the bar).
  void note(const std::string& line);
  void close();

 private:
  void draw(const std::string& label);
  std::size_t total_, done_ = 0;
  bool quiet_, tty_, drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

/// plots/profiles.py (one run's profiles.png), embedded in the executable at build time.
extern const char* const kProfilesPlotScript;

/// A study's `plot` key: the script base / plot must be a file (Params::fail otherwise).
void check_plot_script(Params& root, const std::filesystem::path& base, const std::string& plot);

/// Runs `python3 SCRIPT OUT` (/usr/bin/python3 when present); returns its status (0 = ok).
int run_plot_script(const std::filesystem::path& script, const std::string& out_dir, bool quiet,
                    const char* written = "tables are written");

/// Least-squares slope of log(e) against log(h) over the positive finite pairs (NaN if < 2).
double fitted_rate(const std::vector<double>& h, const std::vector<double>& e);

}  // namespace fctlab::study
