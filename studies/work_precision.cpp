#include "studies/work_precision.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "core/errors.hpp"
#include "core/output.hpp"
#include "core/run.hpp"
#include "studies/study_common.hpp"

namespace fctlab {

namespace fs = std::filesystem;
using namespace study;

namespace {

struct SceneSpec {
  std::string label;
  fs::path file;
  std::vector<Override> sets;
};

struct Timing {
  int min_repeats = 3, max_repeats = 10;
  double min_seconds = 0.5;
};

/// One row of work_precision.csv.
struct WpRow {
  std::string scene, method;
  RunRecord rec;
  double wall_min = kNaN, wall_median = kNaN;
  int repeats = 0;
};

std::vector<SceneSpec> read_scenes(Params& root, const fs::path& base) {
  std::vector<SceneSpec> scenes;
  if (root.has("scenes")) {
    for (auto& s : root.list("scenes", "scenes, each {label, file, set}", true)) {
      SceneSpec sp;
      sp.file = scene_file_at(s, "file", base);
      sp.label = s.get<std::string>("label", sp.file.stem().string(), "scene label");
      for (std::size_t j = 0; j < scenes.size(); ++j) {
        // Rows, reports and plot files are per scene label (work_precision_LABEL.png).
        if (scenes[j].label == sp.label)
          s.fail("label", fmt::format("'{}' is also the label of scene {} (a file's label is its "
                                      "name without .yaml): each scene needs its own",
                                      sp.label, j));
      }
      sp.sets = read_set_list(s, "set");
      scenes.push_back(sp);
    }
  } else {
    const fs::path f = scene_file_at(root, "scene", base);
    scenes.push_back({f.stem().string(), f, {}});
  }
  return scenes;
}

std::vector<double> read_spacings(Params& root) {
  std::vector<double> h;
  YAML::Node n = root.raw("spacings", "", "spacings, coarsest first: a list, or {coarsest, count, ratio}");
  if (!n.IsDefined() || n.IsNull()) root.fail("spacings", "missing required key (the spacings)");
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) {
      double v = 0;
      try {
        v = n[i].as<double>();
      } catch (const YAML::Exception&) {
        root.fail("spacings", fmt::format("item {} is not a number", i));
      }
      if (!(v > 0) || !std::isfinite(v)) root.fail("spacings", fmt::format("item {} must be positive", i));
      h.push_back(v);
    }
    root.set_resolved("spacings", n);
  } else if (n.IsMap()) {
    Params p = root.child("spacings", "{coarsest, count, ratio}");
    const double c = p.require_positive("coarsest", "the coarsest spacing, m");
    const int count = static_cast<int>(p.require_number("count", 1, 40, "how many spacings"));
    const double ratio = p.get_number("ratio", 2.0, 1.0001, 100, "each spacing is the last over ratio");
    for (int k = 0; k < count; ++k) h.push_back(c / std::pow(ratio, k));
  } else {
    root.fail("spacings", "expected a list of spacings or {coarsest, count, ratio}");
  }
  if (h.empty()) root.fail("spacings", "give at least one spacing");
  std::sort(h.begin(), h.end(), std::greater<>());
  return h;
}

std::vector<double> read_levels(Params& root) {
  std::vector<double> lv;
  YAML::Node n = root.raw("levels", "[0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001]",
                          "error levels (velocity L1 / impact speed) of the report");
  if (!n.IsDefined() || n.IsNull()) {
    lv = {0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001};
  } else {
    if (!n.IsSequence()) root.fail("levels", "expected a list of fractions");
    for (std::size_t i = 0; i < n.size(); ++i) {
      try {
        lv.push_back(n[i].as<double>());
      } catch (const YAML::Exception&) {
        root.fail("levels", fmt::format("item {} is not a number", i));
      }
      if (!(lv.back() > 0)) root.fail("levels", fmt::format("item {} must be positive", i));
    }
    root.set_resolved("levels", n);
  }
  std::sort(lv.begin(), lv.end(), std::greater<>());
  return lv;
}

std::string safe_name(std::string s) {
  for (char& c : s)
    if (c == '/' || c == ' ' || c == '[' || c == ']' || c == ',') c = '_';
  return s;
}

bool is_meshed(const std::string& disc) { return disc == "fd" || disc == "fv"; }

// ------------------------------------------------------------------------------------------
// Tables

std::string wp_csv(const std::vector<WpRow>& rows) {
  std::string t =
      "scene,method,discretisation,stabilisation,limiter,integrator,cfl,spacing,points,time,"
      "wall_seconds,wall_seconds_median,repeats,steps,rhs_evals,L1,L2,Linf,L1_rel,overshoot,"
      "undershoot,front_width,stress_L1,stress_L2,stress_Linf,stress_L1_rel,stress_overshoot,"
      "stress_undershoot,stress_front_width,energy_rel_change,momentum_rel_change,status,message\n";
  for (const auto& w : rows) {
    const RunRecord& r = w.rec;
    const bool e = r.has_errors;
    auto num = [&](double v) { return e ? csv_number(v) : std::string(); };
    t += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},"
                     "{},{},{},{},{},{}\n",
                     csv_escape(w.scene), csv_escape(w.method), r.discretisation,
                     csv_escape(r.stabilisation), r.limiter, r.integrator, csv_number(r.cfl),
                     csv_number(r.spacing), r.points, csv_number(r.time), csv_number(w.wall_min),
                     csv_number(w.wall_median), w.repeats, r.steps, r.rhs_evals, num(r.velocity.L1),
                     num(r.velocity.L2), num(r.velocity.Linf), num(r.L1_rel), num(r.velocity.overshoot),
                     num(r.velocity.undershoot), num(r.velocity.front_width), num(r.stress.L1),
                     num(r.stress.L2), num(r.stress.Linf), num(r.stress_L1_rel),
                     num(r.stress.overshoot), num(r.stress.undershoot), num(r.stress.front_width),
                     csv_number(r.energy_rel_change), csv_number(r.momentum_rel_change), r.status,
                     csv_escape(r.message));
  }
  return t;
}

bool usable(const WpRow& w) {
  return w.rec.status == "completed" && w.rec.has_errors && std::isfinite(w.wall_min) &&
         std::isfinite(w.rec.L1_rel);
}

/// Rows of one method on one scene, coarsest first (as run).
std::map<std::pair<std::string, std::string>, std::vector<const WpRow*>> by_method(
    const std::vector<WpRow>& rows) {
  std::map<std::pair<std::string, std::string>, std::vector<const WpRow*>> m;
  for (const auto& w : rows) m[{w.scene, w.method}].push_back(&w);
  return m;
}

double local_rate(double h0, double e0, double h1, double e1) {
  if (!(e0 > 0) || !(e1 > 0) || !(h0 > 0) || !(h1 > 0) || h0 == h1) return kNaN;
  return std::log(e0 / e1) / std::log(h0 / h1);
}

std::string convergence_csv(const std::vector<WpRow>& rows) {
  std::string t = "scene,method,discretisation,stabilisation,limiter,integrator,spacing,L1_rel,"
                  "rate,stress_L1_rel,stress_rate,overshoot,wall_seconds\n";
  for (const auto& [key, list] : by_method(rows)) {
    const WpRow* prev = nullptr;
    for (const WpRow* w : list) {
      if (!usable(*w)) continue;
      const RunRecord& r = w->rec;
      const double rate = prev ? local_rate(prev->rec.spacing, prev->rec.L1_rel, r.spacing, r.L1_rel) : kNaN;
      const double srate =
          prev ? local_rate(prev->rec.spacing, prev->rec.stress_L1_rel, r.spacing, r.stress_L1_rel) : kNaN;
      t += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_escape(key.first),
                       csv_escape(key.second), r.discretisation, csv_escape(r.stabilisation),
                       r.limiter, r.integrator, csv_number(r.spacing), csv_number(r.L1_rel),
                       csv_number(rate), csv_number(r.stress_L1_rel), csv_number(srate),
                       csv_number(r.velocity.overshoot), csv_number(w->wall_min));
      prev = w;
    }
  }
  return t;
}

std::string pct(double v, int digits = 2) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", 100 * v, digits) : "-";
}
std::string num3(double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : "-"; }
std::string mm(double h) { return fmt::format("{:.4g}", h * 1e3); }

std::string report_markdown(const std::string& name, const std::string& description,
                            const std::vector<SceneSpec>& scenes, const std::vector<WpRow>& rows,
                            const std::vector<double>& levels, double max_overshoot,
                            const Timing& timing,
                            const std::vector<std::pair<std::string, std::string>>& not_applicable) {
  std::string md = fmt::format("# {}: error against run time\n\n", name);
  if (!description.empty()) md += description + "\n\n";
  md += fmt::format(
      "Errors: velocity L1 at the row's output time as % of the impact speed (the spread of the "
      "initial velocities); overshoot as % of the largest jump. Time: solve only, in-process, the "
      "minimum of >= {} repeats (more until {:.2g} s were collected, at most {}) after a warm-up "
      "run. Files: `work_precision.csv`, `convergence.csv`, plots `work_precision_<scene>.png`, "
      "`convergence_<scene>.png`.\n\n",
      timing.min_repeats, timing.min_seconds, timing.max_repeats);
  const auto methods = by_method(rows);
  for (const auto& sc : scenes) {
    std::vector<const WpRow*> ok;
    for (const auto& w : rows)
      if (w.scene == sc.label && usable(w)) ok.push_back(&w);
    md += fmt::format("## Scene `{}` ({})\n\n", sc.label, sc.file.filename().string());
    if (ok.empty()) {
      md += "No completed runs.\n\n";
      continue;
    }
    md += "### Fastest method for each error level\n\n";
    md += fmt::format(
        "For each level, the run with the smallest solve time among those whose velocity L1 is at "
        "or below it; then the same among the non-oscillatory runs (overshoot <= {} %), and the "
        "fastest meshed (fd, fv) against the fastest meshfree (sph) run.\n\n",
        pct(max_overshoot, 1));
    md += "| L1 level (%) | fastest (any) | h (mm) | solve (s) | overshoot (%) | fastest with "
          "overshoot <= limit | solve (s) | fastest meshed | solve (s) | fastest SPH | solve (s) | "
          "SPH / meshed |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    struct Pick {
      const WpRow* w = nullptr;
    };
    std::vector<double> ratios;
    std::vector<std::string> only_meshed, only_sph;
    for (double lv : levels) {
      const WpRow *any = nullptr, *clean = nullptr, *meshed = nullptr, *sph = nullptr;
      for (const WpRow* w : ok) {
        if (w->rec.L1_rel > lv) continue;
        auto better = [&](const WpRow* cur) { return !cur || w->wall_min < cur->wall_min; };
        if (better(any)) any = w;
        if (w->rec.velocity.overshoot <= max_overshoot && better(clean)) clean = w;
        if (is_meshed(w->rec.discretisation) && better(meshed)) meshed = w;
        if (w->rec.discretisation == "sph" && better(sph)) sph = w;
      }
      auto name_of = [](const WpRow* w) { return w ? "`" + w->method + "`" : std::string("none reached it"); };
      auto time_of = [](const WpRow* w) { return w ? fmt::format("{:.3g}", w->wall_min) : std::string("-"); };
      std::string ratio = "-";
      if (meshed && sph) {
        const double q = sph->wall_min / meshed->wall_min;
        ratios.push_back(q);
        ratio = fmt::format("{:.3g}", q);
      } else if (meshed) {
        only_meshed.push_back(pct(lv, 2));
      } else if (sph) {
        only_sph.push_back(pct(lv, 2));
      }
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", pct(lv, 2),
                        name_of(any), any ? mm(any->rec.spacing) : "-", time_of(any),
                        any ? pct(any->rec.velocity.overshoot) : "-", name_of(clean),
                        time_of(clean), name_of(meshed), time_of(meshed), name_of(sph),
                        time_of(sph), ratio);
    }
    md += "\n**What this means for choosing between FD and SPH.** ";
    std::size_t sph_faster = 0;
    for (double q : ratios) sph_faster += q < 1 ? 1 : 0;
    if (ratios.size() == 1) {
      md += fmt::format("At the one error level that both reach, the fastest SPH run takes {:.3g} "
                        "times the solve time of the fastest meshed (FD/FV) run. ",
                        ratios.front());
    } else if (!ratios.empty()) {
      const auto [lo, hi] = std::minmax_element(ratios.begin(), ratios.end());
      md += fmt::format("At the {} error levels that both reach, the fastest SPH run takes {:.3g} "
                        "to {:.3g} times the solve time of the fastest meshed (FD/FV) run. ",
                        ratios.size(), *lo, *hi);
    }
    if (!only_meshed.empty()) {
      md += fmt::format("Only meshed methods reach L1 <= {} % within the spacings run. ",
                        fmt::join(only_meshed, " %, "));
    }
    if (!only_sph.empty()) {
      md += fmt::format("Only SPH reaches L1 <= {} % within the spacings run. ",
                        fmt::join(only_sph, " %, "));
    }
    // The most accurate run of each family, whatever the levels: the verdict below had said
    // that meshed schemes reach accuracies SPH does not where SPH's best run (2.91 %) was more
    // accurate than every meshed one (4.67 %), no level lying between them (outside sweep 9).
    constexpr double kNone = std::numeric_limits<double>::infinity();
    double best_meshed = kNone, best_sph = kNone;
    for (const WpRow* w : ok) {
      if (is_meshed(w->rec.discretisation)) best_meshed = std::min(best_meshed, w->rec.L1_rel);
      if (w->rec.discretisation == "sph") best_sph = std::min(best_sph, w->rec.L1_rel);
    }
    const bool sph_most_accurate = best_sph < best_meshed;
    if (sph_most_accurate && best_meshed < kNone && only_sph.empty()) {
      md += fmt::format("SPH's most accurate run (L1 {} %) is more accurate than every meshed "
                        "run (best {} %), at an error between the levels listed. ",
                        pct(best_sph, 2), pct(best_meshed, 2));
    }
    if (sph_faster == 0 && only_sph.empty() && !sph_most_accurate &&
        (!ratios.empty() || !only_meshed.empty())) {
      md += "So on this scene a user who only needs the 1-D wave should take a meshed scheme: it "
            "is faster at every accuracy that SPH reaches here";
      md += best_meshed < best_sph ? ", and reaches accuracies that SPH does not. " : ". ";
      md += "SPH's case rests on what 1-D cannot show (large deformation, "
            "fragmentation, free surfaces without remeshing); these numbers are its cost here.";
    } else if (sph_most_accurate && sph_faster == 0 && only_sph.empty()) {
      md += "Where both reach an accuracy the meshed schemes are faster; only SPH reaches its "
            "best accuracy here.";
    } else if (sph_faster > 0 || !only_sph.empty()) {
      md += fmt::format("SPH is the faster choice at {} of the shared levels{}; see the table for "
                        "which.",
                        sph_faster, only_sph.empty() ? "" : " and at the levels only it reaches");
    }
    md += "\n\n";

    // Convergence
    md += "### Convergence (velocity and stress L1 against spacing)\n\n";
    md += "Observed rate: least-squares slope of log L1 against log h over every completed "
          "spacing, and the local rate between the two finest. The elastic front is a linear "
          "discontinuity, so about p/(p+1) (0.5 to 0.7) is expected, not the formal order.\n\n";
    md += "| method | spacings | L1 coarsest (%) | L1 finest (%) | rate (fit) | rate (finest "
          "pair) | stress rate (fit) | overshoot finest (%) | ns per point and RHS evaluation |\n"
          "|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& [key, list] : methods) {
      if (key.first != sc.label) continue;
      std::vector<double> h, e, es;
      const WpRow *first = nullptr, *last = nullptr, *before = nullptr;
      for (const WpRow* w : list) {
        if (!usable(*w)) continue;
        h.push_back(w->rec.spacing);
        e.push_back(w->rec.L1_rel);
        es.push_back(w->rec.stress_L1_rel);
        if (!first) first = w;
        before = last;
        last = w;
      }
      if (!last) {
        std::string why = list.empty() ? "" : list.front()->rec.status;
        md += fmt::format("| `{}` | 0 | - | - | - | - | - | - | - ({}) |\n", key.second, why);
        continue;
      }
      const double lr = before ? local_rate(before->rec.spacing, before->rec.L1_rel, last->rec.spacing,
                                            last->rec.L1_rel)
                               : kNaN;
      const double per = last->wall_min /
                         (static_cast<double>(last->rec.points) * static_cast<double>(last->rec.rhs_evals)) * 1e9;
      md += fmt::format("| `{}` | {} | {} | {} | {} | {} | {} | {} | {} |\n", key.second, h.size(),
                        pct(first->rec.L1_rel, 3), pct(last->rec.L1_rel, 3), num3(fitted_rate(h, e)),
                        num3(lr), num3(fitted_rate(h, es)), pct(last->rec.velocity.overshoot),
                        num3(per));
    }
    md += "\n";
    // Failures
    std::string fails;
    for (const auto& w : rows) {
      if (w.scene != sc.label || w.rec.status == "completed") continue;
      fails += fmt::format("- `{}` at h = {} mm: {}{}\n", w.method, mm(w.rec.spacing), w.rec.status,
                           w.rec.message.empty() ? "" : " - " + w.rec.message);
    }
    if (!fails.empty()) md += "### Runs that did not complete\n\n" + fails + "\n";
  }
  return md + not_applicable_section(not_applicable);
}

}  // namespace

int run_work_precision_study(Params& root, const std::string& file, const StudyOptions& options) {
  const auto [base, name, description] = read_study_header(root, file);
  const auto scenes = read_scenes(root, base);
  const auto common = read_set_list(root, "set");
  Params grid_block = root.child("grid", "the method grid: discretisations, stabilisations, "
                                         "integrators, methods (studies/study_common.hpp)");
  const auto grid = read_method_grid(grid_block, {"leapfrog"});
  const auto spacings = read_spacings(root);
  const std::string spacings_at = root.where("spacings");  // the origin of method.spacing
  const double error_time =
      root.has("error_time")
          ? root.get_number("error_time", 0, 0, 1e300, "output time of the errors (default: the last)")
          : kNaN;
  const std::string error_time_where = root.has("error_time") ? root.where("error_time") : "";
  Timing timing;
  {
    Params t = root.child("timing", "repeats: min_repeats, max_repeats, min_seconds");
    timing.min_repeats = static_cast<int>(t.get_number("min_repeats", 3, 1, 1000, "timed repeats at least"));
    timing.max_repeats = static_cast<int>(
        t.get_number("max_repeats", 10, timing.min_repeats, 10000, "timed repeats at most"));
    timing.min_seconds = t.get_number("min_seconds", 0.5, 0, 1e6,
                                      "repeat until this much solve time was collected, s");
  }
  double max_run_seconds = 60;
  {
    Params b = root.child("budget", "max_run_seconds");
    max_run_seconds = b.get_number("max_run_seconds", 60, 0, 1e9,
                                   "a run beyond this is stopped (timeout); finer spacings of a "
                                   "method are skipped when their predicted solve exceeds it; 0 = none");
  }
  const auto levels = read_levels(root);
  const double max_overshoot =
      root.get_number("max_overshoot", 0.01, 0, 10, "overshoot limit of the report's clean column");
  const bool write_runs = root.get<bool>("write_runs", false, "write every warm-up run's files");
  const std::string plot = root.get<std::string>("plot", "", "plot script run as python3 SCRIPT OUT");
  check_plot_script(root, base, plot);
  root.finish();
  std::string out_dir = options.out_dir.empty() ? "out/" + name : options.out_dir;
  create_output_folder(out_dir);

  auto sets_for = [&](const SceneSpec& sc, const MethodVariant& m, double h) {
    return join_sets({common,
                      sc.sets,
                      m.sets,
                      {{"method.spacing=" + format_number(h), spacings_at}},
                      options.extra_sets});
  };

  // Validate: every spacing on every scene (core keys), then every method on every scene at
  // the coarsest spacing (applicable or not, with the reason).
  for (const auto& sc : scenes) {
    for (double h : spacings) {
      double end_time = 0;  // s
      try {
        end_time = read_scene_file(sc.file.string(),
                                   join_sets({common,
                                              sc.sets,
                                              {{"method.spacing=" + format_number(h), spacings_at}},
                                              options.extra_sets}))
                       .scene.end_time;
      } catch (const InputError& e) {
        throw InputError(fmt::format("{}: scene '{}' at spacing {}: {}", file, sc.label,
                                     format_number(h), e.what()));
      }
      // Errors after the end would be of no run: every row empty and the report saying "no
      // completed runs" of runs that all completed (an outside sweep, 2026-12-18).
      if (error_time > end_time * (1 + 1e-12)) {
        throw InputError(fmt::format("{}: {} s is after the end_time {} s of scene '{}': no run "
                                     "has errors then",
                                     error_time_where, format_number(error_time),
                                     format_number(end_time), sc.label));
      }
    }
  }
  std::vector<std::vector<bool>> applicable(scenes.size(), std::vector<bool>(grid.size(), false));
  std::vector<bool> anywhere(grid.size(), false);
  std::vector<std::string> reason(grid.size());
  std::vector<std::pair<std::string, std::string>> not_applicable;
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    for (std::size_t k = 0; k < grid.size(); ++k) {
      try {
        build_simulation(read_scene_file(scenes[s].file.string(), sets_for(scenes[s], grid[k], spacings.front())));
        applicable[s][k] = anywhere[k] = true;
      } catch (const InputError& e) {
        if (reason[k].empty()) reason[k] = e.what();
        not_applicable.push_back({scenes[s].label + ": " + grid[k].label, e.what()});
      }
    }
  }
  check_axes_applicable(grid, anywhere, reason, file);

  std::size_t total = 0;
  for (std::size_t s = 0; s < scenes.size(); ++s)
    for (std::size_t k = 0; k < grid.size(); ++k)
      if (applicable[s][k]) total += spacings.size();
  Progress progress(total, options.quiet);
  std::vector<WpRow> rows;
  bool interrupted = false;

  for (std::size_t s = 0; s < scenes.size() && !interrupted; ++s) {
    const SceneSpec& sc = scenes[s];
    for (std::size_t k = 0; k < grid.size() && !interrupted; ++k) {
      if (!applicable[s][k]) continue;
      const MethodVariant& m = grid[k];
      std::string skip_reason;
      for (std::size_t j = 0; j < spacings.size() && !interrupted; ++j) {
        const double h = spacings[j];
        const std::string item = fmt::format("{} {} h={}", sc.label, m.label, format_number(h));
        WpRow row;
        row.scene = sc.label;
        row.method = m.label;
        std::optional<Simulation> built;
        try {
          built.emplace(build_simulation(read_scene_file(sc.file.string(), sets_for(sc, m, h))));
        } catch (const InputError& e) {
          row.rec.spacing = h;
          row.rec.status = "invalid";
          row.rec.message = e.what();
          rows.push_back(row);
          progress.done(item, "invalid");
          continue;
        }
        Simulation& sim = *built;
        if (!skip_reason.empty()) {
          row.rec = describe_method(sim);
          row.rec.status = "skipped";
          row.rec.message = skip_reason;
          rows.push_back(row);
          progress.done(item, "skipped");
          continue;
        }
        progress.update(item + " (warm-up)");
        const fs::path run_dir = write_runs ? fs::path(out_dir) / "runs" / safe_name(sc.label) /
                                                  safe_name(m.label) / ("h" + format_number(h))
                                            : fs::path();
        bool timed_out = false;
        RunResult warm = run_with_budget(sim, RunOptions{run_dir, true}, max_run_seconds, timed_out);
        row.rec = describe_run(sim, warm, error_time);
        if (warm.status == "interrupted" && !timed_out) {
          interrupted = true;
          row.rec.status = "interrupted";
          rows.push_back(row);
          break;
        }
        if (timed_out) {
          row.rec.status = "timeout";
          row.rec.message = fmt::format("stopped after {:.3g} s (budget.max_run_seconds)", max_run_seconds);
          skip_reason = fmt::format("a coarser spacing exceeded budget.max_run_seconds = {:.3g} s",
                                    max_run_seconds);
          rows.push_back(row);
          progress.done(item, "timeout");
          continue;
        }
        if (warm.status != "completed") {
          rows.push_back(row);
          progress.done(item, warm.status);
          continue;
        }
        std::vector<double> times;
        double sum = 0;
        while (static_cast<int>(times.size()) < timing.max_repeats &&
               (static_cast<int>(times.size()) < timing.min_repeats || sum < timing.min_seconds)) {
          progress.update(fmt::format("{} (repeat {})", item, times.size() + 1));
          Simulation again = build_simulation(read_scene_file(sc.file.string(), sets_for(sc, m, h)));
          bool to = false;
          RunResult r = run_with_budget(again, RunOptions{"", true}, max_run_seconds, to);
          if (r.status != "completed") {
            if (r.status == "interrupted" && !to) interrupted = true;
            break;
          }
          times.push_back(r.wall_seconds);
          sum += r.wall_seconds;
        }
        if (times.empty()) times.push_back(warm.wall_seconds);
        std::sort(times.begin(), times.end());
        row.wall_min = times.front();
        row.wall_median = times[times.size() / 2];
        row.repeats = static_cast<int>(times.size());
        rows.push_back(row);
        progress.done(item, fmt::format("L1 {:.3g} %, solve {:.3g} s (min of {})", 100 * row.rec.L1_rel,
                                        row.wall_min, row.repeats));
        if (j + 1 < spacings.size() && max_run_seconds > 0) {
          const double q = spacings[j] / spacings[j + 1];
          const double predicted = std::max(warm.wall_seconds, row.wall_min) * q * q;
          if (predicted > max_run_seconds) {
            skip_reason = fmt::format("predicted solve {:.3g} s exceeds budget.max_run_seconds = {:.3g} s",
                                      predicted, max_run_seconds);
          }
        }
      }
    }
  }
  progress.close();

  write_atomic(fs::path(out_dir) / "work_precision.csv", wp_csv(rows));
  write_atomic(fs::path(out_dir) / "convergence.csv", convergence_csv(rows));
  write_atomic(fs::path(out_dir) / "work_precision.md",
               report_markdown(name, description, scenes, rows, levels, max_overshoot, timing,
                               not_applicable));
  if (!options.quiet) {
    std::fprintf(stderr, "tables: %s/work_precision.csv, convergence.csv, work_precision.md\n",
                 out_dir.c_str());
  }
  if (interrupted) {
    std::fprintf(stderr, "fctlab: study interrupted; the tables hold the runs so far\n");
    return kExitOther;
  }
  if (!plot.empty() && run_plot_script(base / plot, out_dir, options.quiet) != 0) return kExitOther;
  return 0;
}

}  // namespace fctlab
