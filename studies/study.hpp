#pragma once
// Study files: a scene, overrides common to all runs, a list of labelled runs (each its own
// overrides), and an optional plot script. `fctlab study FILE [--out DIR]` runs every run into
// DIR/<label>/ (profiles.csv, summary.json, resolved.yaml, exact.csv), then writes
// DIR/table.csv and DIR/table.md with one row per run, output time and field, then runs the
// plot script as `python3 SCRIPT DIR`. A run that fails numerically is recorded in the table
// (status column) and the study goes on.
//
//   study: paper_comparison
//   description: what it measures and how to run it
//   scene: scenes/flyer_impact.yaml        # relative to the study file
//   set: [method.integrator.cfl=0.5]       # common overrides (optional)
//   runs:
//     - {label: sph_none, title: "SPH, no stabilisation", set: [method.stabilisation=none]}
//   plot: paper/plot_paper.py              # optional, relative to the study file
//
// Other kinds of study (key `kind`, default runs) have their own drivers and formats:
//   kind: work_precision   studies/work_precision.hpp (error against run time, convergence)
//   kind: stability        studies/stability.hpp (largest stable Courant number, extreme cases)
// `fctlab study FILE --study-set KEY=VALUE` overrides a key of the study file itself (e.g.
// --study-set 'spacings=[1e-3, 5e-4]'), as --set does for every run's scene.
#include <string>
#include <vector>

#include "core/params.hpp"

namespace fctlab {

struct StudyRow {
  std::string label, title, discretisation, stabilisation, limiter, integrator, status;
  double cfl = 0, spacing = 0, time = 0;
  std::string field;
  double L1 = 0, L1_rel = 0, L2 = 0, Linf = 0, overshoot = 0, undershoot = 0, front_width = 0;
  double momentum_rel_change = 0, energy_rel_change = 0, wall_seconds = 0;
  long steps = 0, rhs_evals = 0;
  std::string message;  ///< why the run did not complete (empty if it did)
};

/// How a study is run (the command line of `fctlab study`).
struct StudyOptions {
  std::string out_dir;                  ///< empty: out/<study name>
  std::vector<Override> extra_sets;     ///< --set: applied to every run, after the study's own
  std::vector<Override> study_sets;  ///< --study-set (origin "--study-set"): the study file's keys
  bool quiet = false;                   ///< no progress display
};

/// Runs a study file of any kind (key `kind`: runs (default; the format above),
/// work_precision (studies/work_precision.hpp) or stability (studies/stability.hpp)); returns
/// the exit status (0; 2 for a bad study file; 1 if the plot script fails or the study was
/// interrupted). Individual run failures are rows with their status; the study goes on.
int run_study(const std::string& file, const StudyOptions& options);

/// The same with the options spelled out (kept for callers of the first version).
int run_study_file(const std::string& file, std::string out_dir,
                   const std::vector<Override>& extra_sets = {}, bool quiet = false);

/// The `kind: runs` study on its already-loaded file (root).
int run_runs_study(Params& root, const std::string& file, const StudyOptions& options);

/// The table as CSV and as Markdown.
std::string study_table_csv(const std::vector<StudyRow>& rows);
std::string study_table_markdown(const std::vector<StudyRow>& rows);

}  // namespace fctlab
