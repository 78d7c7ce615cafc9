#include "studies/study.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "core/errors.hpp"
#include "core/output.hpp"
#include "core/run.hpp"
#include "studies/stability.hpp"
#include "studies/study_common.hpp"
#include "studies/work_precision.hpp"

namespace fctlab {

namespace fs = std::filesystem;

namespace {

using study::csv_escape;
using study::read_set_list;

}  // namespace

std::string study_table_csv(const std::vector<StudyRow>& rows) {
  std::string t =
      "label,title,discretisation,stabilisation,limiter,integrator,cfl,spacing,time,field,L1,"
      "L1_rel,L2,Linf,overshoot,undershoot,front_width,momentum_rel_change,energy_rel_change,"
      "wall_seconds,steps,rhs_evals,status,message\n";
  for (const auto& r : rows) {
    // Every text field quoted where it needs it (a label "sph,wide" had shifted the row's
    // columns by one; outside sweep 9).
    t += fmt::format("{},{},{},{},{},{},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},"
                     "{:.6g},{:.6g},{:.6g},{},{},{},{}\n",
                     csv_escape(r.label), csv_escape(r.title), r.discretisation,
                     csv_escape(r.stabilisation), r.limiter, r.integrator, r.cfl, r.spacing, r.time,
                     r.field, r.L1, r.L1_rel, r.L2, r.Linf, r.overshoot, r.undershoot,
                     r.front_width, r.momentum_rel_change, r.energy_rel_change, r.wall_seconds,
                     r.steps, r.rhs_evals, r.status, csv_escape(r.message));
  }
  return t;
}

std::string study_table_markdown(const std::vector<StudyRow>& rows) {
  std::string t =
      "| run | t (us) | field | L1 (% of scale) | overshoot (%) | undershoot (%) | front width "
      "(dx) | momentum change | energy change | solve (s) | steps | status |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  // A number, or "-" where there is none (a run that ended before its first output time).
  const auto num = [](double v, const char* format) {
    return std::isfinite(v) ? fmt::format(fmt::runtime(format), v) : std::string("-");
  };
  std::string failed;
  const StudyRow* previous = nullptr;  // (a run's rows are consecutive)
  for (const auto& r : rows) {
    t += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3f} | {} | {} |\n",
                     study::markdown_cell(r.title.empty() ? r.label : r.title),
                     num(r.time * 1e6, "{:.3g}"), r.field.empty() ? "-" : r.field,
                     num(100 * r.L1_rel, "{:.3f}"), num(100 * r.overshoot, "{:.2f}"),
                     num(100 * r.undershoot, "{:.2f}"), num(r.front_width, "{:.1f}"),
                     num(r.momentum_rel_change, "{:.2e}"), num(r.energy_rel_change, "{:.2e}"),
                     r.wall_seconds, r.steps, r.status);
    if (!r.message.empty() && !(previous && previous->label == r.label)) {
      failed += fmt::format("- `{}`: {}\n", r.label, study::markdown_cell(r.message));
    }
    previous = &r;
  }
  if (!failed.empty()) t += "\nRuns that did not complete:\n\n" + failed;
  return t;
}

namespace {
int run_study_kind(const std::string& file, const StudyOptions& options);
}  // namespace

int run_study(const std::string& file, const StudyOptions& options) {
  // Signals are caught for the whole study (core/run.hpp): a run in progress ends
  // "interrupted", the study writes the tables of the runs so far and exits 1.
  const InterruptScope signals;
  const int status = run_study_kind(file, options);
  if (status == 0 && interrupt_signalled()) {  // after the last run: tables written, plots too
    std::fprintf(stderr, "fctlab: study interrupted after its runs; the tables are complete\n");
    return kExitOther;
  }
  return status;
}

namespace {
int run_study_kind(const std::string& file, const StudyOptions& options) {
  Params root = load_scene_file(file, options.study_sets, YamlDocument::study);
  const std::string kind = root.get_choice("kind", "runs", {"runs", "work_precision", "stability"},
                                           "study kind: runs (labelled runs), work_precision, "
                                           "stability");
  if (kind == "work_precision") return run_work_precision_study(root, file, options);
  if (kind == "stability") return run_stability_study(root, file, options);
  return run_runs_study(root, file, options);
}
}  // namespace

int run_study_file(const std::string& file, std::string out_dir,
                   const std::vector<Override>& extra_sets, bool quiet) {
  StudyOptions o;
  o.out_dir = std::move(out_dir);
  o.extra_sets = extra_sets;
  o.quiet = quiet;
  return run_study(file, o);
}

int run_runs_study(Params& root, const std::string& file, const StudyOptions& options) {
  std::string out_dir = options.out_dir;
  const std::vector<Override>& extra_sets = options.extra_sets;
  const bool quiet = options.quiet;
  const study::StudyHeader header = study::read_study_header(root, file);
  const fs::path& base = header.base;
  const std::string& name = header.name;
  const fs::path scene = study::scene_file_at(root, "scene", base);
  const auto common = read_set_list(root, "set");
  auto runs = root.list("runs", "labelled runs, each {label, title, set}", true);
  const std::string plot = root.get<std::string>("plot", "", "plot script run as python3 SCRIPT OUT");
  study::check_plot_script(root, base, plot);
  struct RunSpec {
    std::string label, title;
    std::vector<Override> sets;
  };
  std::vector<RunSpec> specs;
  for (auto& r : runs) {
    RunSpec s;
    s.label = r.require<std::string>("label", "folder name of the run");
    if (s.label.empty() || s.label.find('/') != std::string::npos)
      r.fail("label", "expected a plain folder name");
    // Each run writes its folder out/LABEL, beside the study's table.csv and table.md: two runs
    // of one label overwrote one another, and a run named after a table made it a folder.
    for (std::size_t j = 0; j < specs.size(); ++j) {
      if (specs[j].label == s.label)
        r.fail("label", fmt::format("'{}' is also the label of run {}: each run's folder needs "
                                    "its own name", s.label, j));
    }
    if (s.label == "table.csv" || s.label == "table.md" || s.label == "." || s.label == "..")
      r.fail("label", fmt::format("'{}' is a name the study writes itself (table.csv, table.md) "
                                  "or no folder name", s.label));
    s.title = r.get<std::string>("title", s.label, "legend text");
    s.sets = read_set_list(r, "set");
    specs.push_back(s);
  }
  root.finish();
  if (out_dir.empty()) out_dir = "out/" + name;
  create_output_folder(out_dir);

  // Validate every run before running any, so a typo fails fast (exit 2).
  for (const auto& s : specs) {
    std::vector<Override> sets = common;
    sets.insert(sets.end(), s.sets.begin(), s.sets.end());
    sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
    try {
      build_simulation(read_scene_file(scene.string(), sets));
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: run '{}': {}", file, s.label, e.what()));
    }
  }

  std::vector<StudyRow> rows;
  const bool tty = ::isatty(::fileno(stderr)) != 0;
  // A signal ends the run in progress "interrupted" (core/run.cpp); the study then stops
  // too, writes the tables of the runs so far and exits 1, as the stability and
  // work-precision studies do (it went on with the next run and exited 0: the contract
  // audit of 2026-12-17).
  bool interrupted = false;
  for (std::size_t k = 0; k < specs.size() && !interrupted; ++k) {
    const auto& s = specs[k];
    std::vector<Override> sets = common;
    sets.insert(sets.end(), s.sets.begin(), s.sets.end());
    sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
    Simulation sim = build_simulation(read_scene_file(scene.string(), sets));
    if (!quiet) {
      std::fprintf(stderr, "[%zu/%zu] %s ...%s", k + 1, specs.size(), s.label.c_str(), tty ? "\n" : "");
      std::fflush(stderr);
    }
    RunResult res = run_simulation(sim, RunOptions{fs::path(out_dir) / s.label, quiet});
    interrupted = res.status == "interrupted";
    if (!quiet) {
      std::fprintf(stderr, " %s, solve %.3f s\n", res.status.c_str(), res.wall_seconds);
    }
    const Scene& sc = sim.file.scene;
    const Params& m = sim.file.method;
    std::string limiter = "-";
    if (sc.method.stabilisation.fct) {
      YAML::Node fct = m.resolved()["fct"];
      if (fct && fct["limiter"]) limiter = fct["limiter"].Scalar();
    }
    const double vscale = sc.velocity_scale();
    // The run's columns, in every row of it; a run without errors (one that failed before
    // its first output time) is one row of them, its errors "-" (it had shown no method, 0
    // steps and no reason; outside sweep 9).
    StudyRow run_row;
    run_row.label = s.label;
    run_row.title = s.title;
    run_row.discretisation = sc.method.discretisation;
    run_row.stabilisation = sc.method.stabilisation.text();
    run_row.limiter = limiter;
    run_row.integrator = sc.method.integrator.name;
    run_row.cfl = sc.method.integrator.cfl;
    run_row.spacing = sc.method.spacing;
    run_row.wall_seconds = res.wall_seconds;
    run_row.steps = res.stats.steps;
    run_row.rhs_evals = res.stats.rhs_evals;
    run_row.status = res.status;
    if (res.status != "completed") run_row.message = res.message;
    const auto conservation = [&](const char* key) {
      const auto& c = res.summary["conservation"];
      return c.contains(key) && c[key].is_number() ? c[key].get<double>()
                                                   : std::numeric_limits<double>::quiet_NaN();
    };
    run_row.momentum_rel_change = conservation("momentum_relative_change");
    run_row.energy_rel_change = conservation("energy_relative_change");
    for (const auto& e : res.errors) {
      StudyRow row = run_row;
      row.time = e.time;
      row.field = field_name(e.field);
      row.L1 = e.L1;
      double scale = vscale;
      if (e.field == Field::stress && sim.exact) {
        const auto [lo, hi] = sim.exact->range(Field::stress, e.time);
        scale = hi - lo > 0 ? hi - lo : 1.0;
      }
      row.L1_rel = e.L1 / scale;
      row.L2 = e.L2;
      row.Linf = e.Linf;
      row.overshoot = e.overshoot;
      row.undershoot = e.undershoot;
      row.front_width = e.front_width;
      rows.push_back(row);
    }
    if (res.errors.empty()) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      for (double* v : {&run_row.time, &run_row.L1, &run_row.L1_rel, &run_row.L2, &run_row.Linf,
                        &run_row.overshoot, &run_row.undershoot, &run_row.front_width}) {
        *v = nan;
      }
      rows.push_back(run_row);
    }
  }
  write_atomic(fs::path(out_dir) / "table.csv", study_table_csv(rows));
  write_atomic(fs::path(out_dir) / "table.md",
               fmt::format("# {}\n\nScene: `{}`. L1 as % of the impact speed (velocity) or of the "
                           "exact stress range (stress); over/undershoot as % of the largest jump.\n\n{}",
                           name, scene.string(), study_table_markdown(rows)));
  if (!quiet) std::fprintf(stderr, "tables: %s/table.csv, %s/table.md\n", out_dir.c_str(), out_dir.c_str());
  if (interrupted) {
    std::fprintf(stderr, "fctlab: study interrupted; the tables hold the runs so far\n");
    return kExitOther;
  }
  if (!plot.empty() && study::run_plot_script(base / plot, out_dir, false) != 0) return kExitOther;
  return 0;
}

}  // namespace fctlab
