#include "studies/stability.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>

#include "core/errors.hpp"
#include "core/output.hpp"
#include "core/run.hpp"
#include "studies/study_common.hpp"

namespace fctlab {

namespace fs = std::filesystem;
using namespace study;

namespace {

struct Test {
  double transits = 5;
  double energy_growth = 0.01;
};

struct Bisection {
  double start = 0.5, min = 0.02, max = 10, tolerance = 0.01;
  int max_runs = 24;
};

/// An override the study computes (not one of the file's `set` items), named in messages.
Override chosen(std::string text, const char* what) {
  return {std::move(text), fmt::format("the stability study's {}", what)};
}

struct Case {
  std::string label, title, skip, mode = "bisect";
  fs::path scene;
  std::vector<Override> sets;
  std::vector<double> cfls;
  double transits = kNaN;
  std::string sweep_key, sweep_at;  ///< sweep_at: the study file's line of sweep.key
  std::vector<std::string> sweep_values;
  double invariance = kNaN;
  std::vector<MethodVariant> grid;
  double memory_fraction = 0.1;
  int steps = 20;
};

/// One row of stability.csv.
struct StabRow {
  std::string case_label, mode, parameter, value, method;
  RunRecord rec;  ///< the reference run: the largest stable one (bisect) or the run (fixed)
  double transits = kNaN, cfl = kNaN, max_stable = kNaN, min_unstable = kNaN;
  double bytes_per_point = kNaN;
  std::string outcome, message;
  int runs = 0;
};

/// One run judged by the stability test.
struct Trial {
  double cfl = kNaN;
  std::string verdict;  ///< stable | unstable | timeout | interrupted | invalid
  std::string why;
  RunRecord rec;
};

std::vector<std::string> read_scalar_list(Params& p, const std::string& key, const std::string& doc) {
  return read_text_list(p, key, doc, "values", "a scalar");
}

double to_number(const Params& p, const std::string& key, const std::string& s) {
  try {
    std::size_t pos = 0;
    const double v = std::stod(s, &pos);
    if (pos == s.size()) return v;
  } catch (const std::exception&) {
  }
  p.fail(key, fmt::format("'{}' is not a number", s));
}

std::string short_message(const std::string& m, std::size_t n = 160) {
  const std::string s = m.size() > n ? m.substr(0, n - 3) + "..." : m;
  return study::markdown_cell(s);  // (its '|' had become '/': "largest /velocity/")
}
std::string num3(double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : "-"; }
std::string pct(double v, int d = 2) { return std::isfinite(v) ? fmt::format("{:.{}f}", 100 * v, d) : "-"; }

class StabilityRunner {
 public:
  StabilityRunner(const StudyOptions& o, std::vector<Override> common, Test t, Bisection b,
                  double budget, Progress& progress)
      : opt_(o),
        common_(std::move(common)),
        test_(t),
        bis_(b),
        budget_(budget),
        progress_(progress) {}

  bool interrupted() const { return interrupted_; }

  /// The overrides of one run: case, sweep value, method, Courant number, and the run length.
  std::vector<Override> sets_for(const Case& c, const std::string& value, const MethodVariant& m,
                                 double cfl, double transits,
                                 const std::vector<Override>& more = {}) const {
    std::vector<Override> sets = join_sets({common_, c.sets});
    if (!c.sweep_key.empty() && c.sweep_key != "transits")
      sets.emplace_back(c.sweep_key + "=" + value, c.sweep_at);
    sets = join_sets(
        {sets,
         m.sets,
         more,
         {chosen("method.integrator.cfl=" + format_number(cfl), "Courant number under test")},
         opt_.extra_sets});
    const SceneFile sf = read_scene_file(c.scene.string(), sets);
    const double T = transits * transit_time(sf.scene);
    sets.push_back(chosen("end_time=" + format_number(T), "run length"));
    sets.push_back(chosen("output.times=[" + format_number(T) + "]", "run length"));
    return sets;
  }

  double transits_of(const Case& c, const std::string& value) const {
    if (c.sweep_key == "transits") return std::stod(value);
    return std::isfinite(c.transits) ? c.transits : test_.transits;
  }

  Trial trial(const Case& c, const std::string& value, const MethodVariant& m, double cfl,
              const std::string& item, const std::vector<Override>& more = {},
              double transits = kNaN) {
    Trial t;
    t.cfl = cfl;
    if (!std::isfinite(transits)) transits = transits_of(c, value);
    progress_.update(fmt::format("{} cfl={}", item, format_number(cfl)));
    std::optional<Simulation> sim;
    try {
      sim.emplace(build_simulation(read_scene_file(c.scene.string(), sets_for(c, value, m, cfl, transits, more))));
    } catch (const InputError& e) {
      t.verdict = "invalid";
      t.why = e.what();
      return t;
    }
    bool timed_out = false;
    RunResult r = run_with_budget(*sim, RunOptions{"", true}, budget_, timed_out);
    t.rec = describe_run(*sim, r);
    if (timed_out) {
      t.verdict = "timeout";
      t.why = fmt::format("stopped after {:.3g} s (budget.max_run_seconds) at t = {:.4g} of {:.4g} s",
                          budget_, t.rec.reached_time, t.rec.end_time);
    } else if (r.status == "interrupted") {
      t.verdict = "interrupted";
      interrupted_ = true;
    } else if (r.status != "completed") {
      t.verdict = "unstable";
      t.why = r.message;
    } else if (t.rec.energy_rel_change > test_.energy_growth) {
      t.verdict = "unstable";
      t.why = fmt::format("total energy grew by {:.3g} % over {} transits (test: <= {:.3g} %)",
                          100 * t.rec.energy_rel_change, format_number(transits),
                          100 * test_.energy_growth);
    } else {
      t.verdict = "stable";
    }
    return t;
  }

  StabRow bisect(const Case& c, const std::string& value, const MethodVariant& m, const std::string& item) {
    StabRow row = base_row(c, value, m);
    std::optional<Trial> lo, hi;
    int runs = 0;
    auto judge = [&](double cfl) -> bool {  // false: stop (timeout, interrupted, invalid)
      Trial t = trial(c, value, m, cfl, item);
      ++runs;
      if (t.verdict == "stable") {
        lo = t;
      } else if (t.verdict == "unstable") {
        hi = t;
      } else {
        row.outcome = t.verdict;
        row.message = t.why;
        return false;
      }
      return true;
    };
    double cfl = std::clamp(bis_.start, bis_.min, bis_.max);
    bool go = judge(cfl);
    if (go && lo) {
      while (go && !hi && cfl < bis_.max && runs < bis_.max_runs) {
        cfl = std::min(2 * cfl, bis_.max);
        go = judge(cfl);
      }
    } else if (go) {
      while (go && !lo && cfl > bis_.min && runs < bis_.max_runs) {
        cfl = std::max(cfl / 2, bis_.min);
        go = judge(cfl);
      }
    }
    while (go && lo && hi && hi->cfl - lo->cfl > bis_.tolerance * lo->cfl && runs < bis_.max_runs) {
      go = judge(0.5 * (lo->cfl + hi->cfl));
    }
    row.runs = runs;
    if (lo) {
      row.max_stable = lo->cfl;
      row.rec = lo->rec;
      row.cfl = lo->cfl;
    } else if (hi) {
      row.rec = hi->rec;
    }
    if (hi) {
      row.min_unstable = hi->cfl;
      if (row.message.empty()) row.message = hi->why;
    }
    if (row.outcome.empty()) {
      if (lo && hi) {
        row.outcome = "bracketed";
      } else if (lo) {
        row.outcome = lo->cfl >= bis_.max ? "stable_at_max" : "run_limit";
      } else {
        row.outcome = (hi && hi->cfl <= bis_.min) ? "unstable_at_min" : "run_limit";
      }
    }
    return row;
  }

  std::vector<StabRow> fixed(const Case& c, const std::string& value, const MethodVariant& m,
                             const std::string& item) {
    std::vector<StabRow> rows;
    for (double cfl : c.cfls) {
      StabRow row = base_row(c, value, m);
      Trial t = trial(c, value, m, cfl, item);
      row.cfl = cfl;
      row.rec = t.rec;
      row.outcome = t.verdict;
      row.message = t.why;
      row.runs = 1;
      rows.push_back(row);
      if (t.verdict == "interrupted") break;
    }
    return rows;
  }

  std::vector<StabRow> spacing_limits(const Case& c, const MethodVariant& m, const std::string& item) {
    std::vector<StabRow> rows;
    const double cfl = c.cfls.empty() ? 0.5 : c.cfls.front();
    const SceneFile sf = read_scene_file(c.scene.string(), join_sets({common_, c.sets, m.sets, opt_.extra_sets}));
    const Scene& s = sf.scene;
    double shortest = s.bodies.front().length(), cmax = 0;
    for (const auto& b : s.bodies) {
      shortest = std::min(shortest, b.length());
      cmax = std::max(cmax, s.material_of(b).wave_speed());
    }
    const double max_points = max_points_in_memory(kBytesPerPointExplicit);  // the guard
    const double length = s.reference_length();
    const double finest_accepted = length / max_points;

    // 1. The coarsest spacing a scene accepts (4 points in the shortest body), full test.
    {
      StabRow row = base_row(c, "coarsest", m);
      const double h = shortest / 4;
      Trial t = trial(c, "", m, cfl, item + " coarsest",
                      {chosen("method.spacing=" + format_number(h), "spacing under test")});
      row.cfl = cfl;
      row.rec = t.rec;
      row.rec.spacing = h;
      row.outcome = t.verdict;
      row.message = t.why;
      row.runs = 1;
      rows.push_back(row);
    }
    // 2. Beyond the memory guard: must be an input error (exit 2), not a crash.
    {
      StabRow row = base_row(c, "beyond_memory", m);
      const double h = finest_accepted / 1.5;
      row.cfl = cfl;
      row.rec.spacing = h;
      row.runs = 1;
      try {
        build_simulation(read_scene_file(
            c.scene.string(),
            join_sets({common_,
                       c.sets,
                       m.sets,
                       {chosen("method.spacing=" + format_number(h), "spacing under test")},
                       opt_.extra_sets})));
        row.outcome = "accepted";
        row.message = "expected an out-of-range input error";
      } catch (const InputError& e) {
        row.outcome = "rejected";
        row.message = e.what();
      }
      rows.push_back(row);
    }
    // 3. The finest run: memory_fraction of the guard's point count, for `steps` steps.
    {
      StabRow row = base_row(c, "finest", m);
      const double h = length / (c.memory_fraction * max_points);
      const double T = c.steps * cfl * h / cmax;
      row.cfl = cfl;
      row.runs = 1;
      const double before = current_rss_bytes();
      reset_peak_rss();
      progress_.update(fmt::format("{} finest h={}", item, format_number(h)));
      try {
        std::vector<Override> sets =
            join_sets({common_,
                       c.sets,
                       m.sets,
                       {chosen("method.spacing=" + format_number(h), "spacing under test"),
                        chosen("method.integrator.cfl=" + format_number(cfl),
                               "Courant number under test")},
                       opt_.extra_sets,
                       {chosen("end_time=" + format_number(T), "run length"),
                        chosen("output.times=[" + format_number(T) + "]", "run length")}});
        Simulation sim = build_simulation(read_scene_file(c.scene.string(), sets));
        bool timed_out = false;
        RunResult r = run_with_budget(sim, RunOptions{"", true}, budget_, timed_out);
        row.rec = describe_run(sim, r);
        row.outcome = timed_out ? "timeout" : r.status == "completed" ? "completed" : r.status;
        if (r.status == "interrupted" && !timed_out) interrupted_ = true;
        row.message = r.message;
        const double peak = peak_rss_bytes();
        if (peak > before && row.rec.points > 0)
          row.bytes_per_point = (peak - before) / static_cast<double>(row.rec.points);
        row.message = fmt::format("{}{}memory guard: finest accepted spacing {} m ({:.3g} points); "
                                  "this run {:.3g} points for {} steps, peak RSS {:.3g} GB",
                                  row.message, row.message.empty() ? "" : "; ",
                                  format_number(finest_accepted), max_points,
                                  static_cast<double>(row.rec.points), row.rec.steps, peak / 1e9);
      } catch (const InputError& e) {
        row.outcome = "invalid";
        row.message = e.what();
      } catch (const std::bad_alloc&) {
        row.outcome = "out_of_memory";
        row.message = "std::bad_alloc while building or running";
      }
      row.rec.spacing = h;
      rows.push_back(row);
    }
    return rows;
  }

 private:
  StabRow base_row(const Case& c, const std::string& value, const MethodVariant& m) const {
    StabRow row;
    row.case_label = c.label;
    row.mode = c.mode;
    row.parameter = c.mode == "spacing_limits" ? "probe" : c.sweep_key;
    row.value = value;
    row.method = m.label;
    row.transits = c.mode == "spacing_limits" && value == "finest" ? kNaN : transits_of(c, value);
    return row;
  }

  const StudyOptions& opt_;
  std::vector<Override> common_;
  Test test_;
  Bisection bis_;
  double budget_;
  Progress& progress_;
  bool interrupted_ = false;
};

// ------------------------------------------------------------------------------------------
// Tables

std::string stability_csv(const std::vector<StabRow>& rows) {
  std::string t =
      "case,mode,parameter,value,method,discretisation,stabilisation,limiter,integrator,spacing,"
      "points,transits,end_time,cfl,max_stable_cfl,min_unstable_cfl,outcome,runs,dt_seconds,"
      "steps,wall_seconds,energy_rel_change,L1_rel,overshoot,stress_L1_rel,bytes_per_point,"
      "message\n";
  for (const auto& w : rows) {
    const RunRecord& r = w.rec;
    const double dt = r.steps > 0 && std::isfinite(r.reached_time) ? r.reached_time / static_cast<double>(r.steps) : kNaN;
    t += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
        csv_escape(w.case_label), w.mode, csv_escape(w.parameter), csv_escape(w.value),
        csv_escape(w.method), r.discretisation, csv_escape(r.stabilisation), r.limiter, r.integrator,
        csv_number(r.spacing), r.points, csv_number(w.transits), csv_number(r.end_time),
        csv_number(w.cfl), csv_number(w.max_stable), csv_number(w.min_unstable), w.outcome, w.runs,
        csv_number(dt), r.steps, csv_number(r.wall_seconds), csv_number(r.energy_rel_change),
        r.has_errors ? csv_number(r.L1_rel) : "", r.has_errors ? csv_number(r.velocity.overshoot) : "",
        r.has_errors ? csv_number(r.stress_L1_rel) : "", csv_number(w.bytes_per_point),
        csv_escape(w.message));
  }
  return t;
}

std::string report(const std::string& name, const std::string& description, const Test& test,
                   const Bisection& bis, const std::vector<Case>& cases,
                   const std::vector<StabRow>& rows,
                   const std::vector<std::pair<std::string, std::string>>& not_applicable) {
  std::string md = fmt::format("# {}: stability on stiff and extreme cases\n\n", name);
  if (!description.empty()) md += description + "\n\n";
  md += fmt::format(
      "**The stability test.** A run of N wave transits (default N = {}; one transit = the sum "
      "over bodies of length / wave speed) at Courant number C is stable when it completes (no "
      "non-finite value; the run loop's instability detection, total energy above twice the "
      "largest exact energy so far checked every 16 steps, does not fire; no other numerical "
      "failure such as a nonlinear solver that does not converge) and its total energy at the "
      "end has not grown by "
      "more than {} % of the initial energy. The Courant number is relative to each "
      "discretisation's stable step estimate (`max_stable_dt`, which includes the viscous limit "
      "where artificial viscosity is on).\n\n"
      "**Bisection.** From C = {} doubling while stable (up to {}) or halving while unstable "
      "(down to {}), then halving the bracket to a relative width of {}. It finds the upper edge "
      "of the stability interval containing the start; the largest stable C is reported, with "
      "the smallest unstable one and the failure message of that run.\n\n",
      format_number(test.transits), format_number(100 * test.energy_growth), format_number(bis.start),
      format_number(bis.max), format_number(bis.min), format_number(bis.tolerance));
  for (const auto& c : cases) {
    md += fmt::format("## Case `{}`{}\n\n", c.label, c.title.empty() ? "" : ": " + c.title);
    if (!c.skip.empty()) {
      md += fmt::format("**Skipped:** {}\n\n", c.skip);
      continue;
    }
    std::vector<const StabRow*> cr;
    for (const auto& r : rows)
      if (r.case_label == c.label) cr.push_back(&r);
    if (c.mode == "bisect") {
      md += "| method | " + (c.sweep_key.empty() ? std::string() : c.sweep_key + " | ") +
            "max stable C | smallest unstable C | outcome | runs | dt at max (ns) | solve at max (s) "
            "| energy change at max (%) | L1 at max (%) | failure above |\n|---|" +
            (c.sweep_key.empty() ? "" : "---|") + "---|---|---|---|---|---|---|---|---|\n";
      for (const StabRow* r : cr) {
        const double dt = r->rec.steps > 0 ? r->rec.reached_time / static_cast<double>(r->rec.steps) : kNaN;
        md += fmt::format("| `{}` | {}{} | {} | {} | {} | {} | {} | {} | {} | {} |\n", r->method,
                          c.sweep_key.empty() ? "" : r->value + " | ", num3(r->max_stable),
                          num3(r->min_unstable), r->outcome, r->runs,
                          std::isfinite(r->max_stable) ? num3(dt * 1e9) : "-",
                          std::isfinite(r->max_stable) ? num3(r->rec.wall_seconds) : "-",
                          std::isfinite(r->max_stable) ? pct(r->rec.energy_rel_change, 3) : "-",
                          std::isfinite(r->max_stable) && r->rec.has_errors ? pct(r->rec.L1_rel) : "-",
                          short_message(r->message));
      }
      md += "\n";
    } else if (c.mode == "fixed") {
      md += "| method | " + (c.sweep_key.empty() ? std::string() : c.sweep_key + " | ") +
            "C | outcome | velocity L1 (%) | overshoot (%) | stress L1 (%) | energy change (%) | "
            "solve (s) | message |\n|---|" +
            (c.sweep_key.empty() ? "" : "---|") + "---|---|---|---|---|---|---|---|\n";
      for (const StabRow* r : cr) {
        md += fmt::format("| `{}` | {}{} | {} | {} | {} | {} | {} | {} | {} |\n", r->method,
                          c.sweep_key.empty() ? "" : r->value + " | ", num3(r->cfl), r->outcome,
                          r->rec.has_errors ? pct(r->rec.L1_rel, 3) : "-",
                          r->rec.has_errors ? pct(r->rec.velocity.overshoot) : "-",
                          r->rec.has_errors ? pct(r->rec.stress_L1_rel, 3) : "-",
                          pct(r->rec.energy_rel_change, 4), num3(r->rec.wall_seconds),
                          short_message(r->message));
      }
      md += "\n";
      if (std::isfinite(c.invariance) && !c.sweep_key.empty()) {
        md += fmt::format(
            "**Invariance check** (the model is linear, so relative errors should not depend on "
            "{}): spread = max/min - 1 of the velocity L1 relative to the impact speed over the "
            "values (every completed run, also those the energy test calls unstable), per method "
            "and Courant number; limit {} %.\n\n"
            "| method | C | L1 min (%) | L1 max (%) | spread (%) | within limit | spread without "
            "the last value (%) | within limit |\n|---|---|---|---|---|---|---|---|\n",
            c.sweep_key, format_number(100 * c.invariance));
        // (method, C) -> L1 in sweep order
        std::map<std::pair<std::string, double>, std::vector<double>> by;
        for (const StabRow* r : cr)
          if (r->rec.status == "completed" && r->rec.has_errors) by[{r->method, r->cfl}].push_back(r->rec.L1_rel);
        auto spread_of = [](const std::vector<double>& v) {
          if (v.empty()) return kNaN;
          const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
          return *hi / *lo - 1;
        };
        auto verdict = [&](double x) {
          return std::isfinite(x) ? (x <= c.invariance ? "yes" : "**no**") : "-";
        };
        for (const auto& [k, v] : by) {
          const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
          const double spread = spread_of(v);
          const double but_last = v.size() > 2 ? spread_of({v.begin(), v.end() - 1}) : kNaN;
          md += fmt::format("| `{}` | {} | {} | {} | {} | {} | {} | {} |\n", k.first, num3(k.second),
                            pct(*lo, 4), pct(*hi, 4), pct(spread, 3), verdict(spread),
                            pct(but_last, 3), verdict(but_last));
        }
        md += "\n";
      }
    } else {  // spacing_limits
      md += "| method | probe | spacing (m) | points | C | outcome | steps | solve (s) | bytes per "
            "point | message |\n|---|---|---|---|---|---|---|---|---|---|\n";
      for (const StabRow* r : cr) {
        md += fmt::format("| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", r->method, r->value,
                          num3(r->rec.spacing), r->rec.points, num3(r->cfl), r->outcome, r->rec.steps,
                          num3(r->rec.wall_seconds), num3(r->bytes_per_point),
                          short_message(r->message, 260));
      }
      md += "\n";
    }
  }
  std::vector<std::pair<std::string, std::string>> shortened;
  for (const auto& [label, why] : not_applicable) shortened.emplace_back(label, short_message(why, 300));
  return md + not_applicable_section(shortened);
}

}  // namespace

int run_stability_study(Params& root, const std::string& file, const StudyOptions& options) {
  const auto [base, name, description] = read_study_header(root, file);
  const auto common = read_set_list(root, "set");
  Test test;
  {
    Params t = root.child("test", "the stability test: transits, energy_growth");
    test.transits = t.get_number("transits", 5, 1e-6, 1e6, "run length in wave transits");
    test.energy_growth = t.get_number("energy_growth", 0.01, 0, 1e6,
                                      "largest allowed relative growth of the total energy");
  }
  Bisection bis;
  {
    Params b = root.child("bisection", "start, min, max, tolerance, max_runs");
    bis.start = b.get_number("start", 0.5, 1e-6, 10, "first Courant number tried");
    bis.min = b.get_number("min", 0.02, 1e-6, 10, "smallest Courant number tried");
    bis.max = b.get_number("max", 10, 1e-6, 10, "largest Courant number tried (the scene allows 10)");
    // (Its own range, then the order: "expected a number in [10, 10]" for max 0.05 under min 10
    // had said neither; an outside sweep of study files, 2026-12-18.)
    if (bis.max < bis.min)
      b.fail("max", fmt::format("{} is below min ({}); expected max >= min",
                                format_number(bis.max), format_number(bis.min)));
    bis.tolerance = b.get_number("tolerance", 0.01, 1e-6, 10, "relative width of the final bracket");
    bis.max_runs = static_cast<int>(b.get_number("max_runs", 24, 1, 1000, "runs per bisection at most"));
  }
  double budget = 60;
  {
    Params b = root.child("budget", "max_run_seconds");
    budget = b.get_number("max_run_seconds", 60, 0, 1e9, "a run beyond this is stopped (timeout); 0 = none");
  }
  std::vector<MethodVariant> default_grid;
  if (root.has("grid")) {
    Params g = root.child("grid", "the default method grid of every case");
    default_grid = read_method_grid(g, {"leapfrog"});
  }
  std::vector<Case> cases;
  for (auto& cp : root.list("cases", "the cases, each {label, scene, set, mode, ...}", true)) {
    Case c;
    c.label = cp.require<std::string>("label", "case name");
    if (c.label.empty() || c.label.find_first_of("/ ,") != std::string::npos)
      cp.fail("label", "expected a plain name (no '/', ' ' or ',')");
    for (std::size_t j = 0; j < cases.size(); ++j) {
      // The tables and plots are per case label: a second case of one label had crashed the
      // study (an outside sweep, 2026-12-18).
      if (cases[j].label == c.label)
        cp.fail("label", fmt::format("'{}' is also the label of case {}: each case needs its own",
                                     c.label, j));
    }
    c.title = cp.get<std::string>("title", "", "what the case is");
    c.skip = cp.get<std::string>("skip", "", "when given: the case is listed with this note, not run");
    c.scene = scene_file_at(cp, "scene", base);
    c.sets = read_set_list(cp, "set");
    c.mode = cp.get_choice("mode", "bisect", {"bisect", "fixed", "spacing_limits"},
                           "bisect: largest stable Courant number; fixed: run at cfls; "
                           "spacing_limits: coarsest and finest spacing");
    for (const auto& s : read_scalar_list(cp, "cfls", "Courant numbers of a fixed case"))
      c.cfls.push_back(to_number(cp, "cfls", s));
    if (cp.has("cfl")) c.cfls.push_back(cp.get_number("cfl", 0.5, 1e-6, 10, "Courant number"));
    if (c.mode == "fixed" && c.cfls.empty()) cp.fail("cfls", "a fixed case needs cfls (or cfl)");
    if (cp.has("transits"))
      c.transits = cp.get_number("transits", 1, 1e-6, 1e6, "run length in transits (default test.transits)");
    if (cp.has("sweep")) {
      Params sw = cp.child("sweep", "{key, values}");
      c.sweep_key = sw.require<std::string>("key", "scene key path, or transits");
      c.sweep_at = sw.where("key");
      c.sweep_values = read_scalar_list(sw, "values", "the values");
      if (c.sweep_values.empty()) sw.fail("values", "give at least one value");
      if (c.sweep_key == "transits")
        for (const auto& v : c.sweep_values) to_number(sw, "values", v);
    }
    if (cp.has("invariance"))
      c.invariance = cp.get_number("invariance", 0.01, 0, 1e6,
                                 "fixed + sweep: largest allowed relative spread of L1");
    c.memory_fraction = cp.get_number("memory_fraction", 0.1, 1e-9, 1,
                                      "spacing_limits: fraction of the memory guard's point count");
    c.steps = static_cast<int>(cp.get_number("steps", 20, 1, 1e6, "spacing_limits: steps of the finest run"));
    if (cp.has("grid")) {
      Params g = cp.child("grid", "this case's own method grid");
      c.grid = read_method_grid(g, {"leapfrog"});
    } else {
      if (default_grid.empty()) cp.fail("grid", "no method grid: give one here or at the top level");
      c.grid = default_grid;
    }
    if (c.mode == "spacing_limits" && !c.sweep_key.empty())
      cp.fail("sweep", "a spacing_limits case takes no sweep");
    if (c.sweep_values.empty()) c.sweep_values = {""};
    cases.push_back(c);
  }
  const std::string plot = root.get<std::string>("plot", "", "plot script run as python3 SCRIPT OUT");
  check_plot_script(root, base, plot);
  root.finish();
  std::string out_dir = options.out_dir.empty() ? "out/" + name : options.out_dir;
  create_output_folder(out_dir);

  // Validate every (case, value, method) at the first Courant number it would run.
  Progress progress(0, options.quiet);
  StabilityRunner runner(options, common, test, bis, budget, progress);
  std::vector<std::pair<std::string, std::string>> not_applicable;
  std::map<std::string, std::vector<std::vector<bool>>> ok;  // case -> [value][method]
  std::size_t total = 0;
  for (const auto& c : cases) {
    if (!c.skip.empty()) continue;
    auto& grid_ok = ok[c.label];
    grid_ok.assign(c.sweep_values.size(), std::vector<bool>(c.grid.size(), false));
    std::vector<bool> anywhere(c.grid.size(), false);
    std::vector<std::string> reason(c.grid.size());
    const double cfl0 = c.cfls.empty() ? bis.start : c.cfls.front();
    for (std::size_t v = 0; v < c.sweep_values.size(); ++v) {
      // A value the scene itself refuses (a wrong type, out of range) is bad input, whatever
      // the method: it had been listed as "not applicable" to every method and the study
      // ended with status 0 (an outside sweep of study files, 2026-12-18).
      if (!c.sweep_key.empty() && c.sweep_key != "transits") {
        try {
          read_scene_file(c.scene.string(),
                          join_sets({common, c.sets,
                                     {Override(c.sweep_key + "=" + c.sweep_values[v], c.sweep_at)},
                                     options.extra_sets}));
        } catch (const InputError& e) {
          throw InputError(fmt::format("{}: case '{}': sweep value '{}': {}", file, c.label,
                                       c.sweep_values[v], e.what()));
        }
      }
      for (std::size_t k = 0; k < c.grid.size(); ++k) {
        try {
          if (c.mode == "spacing_limits") {
            build_simulation(read_scene_file(c.scene.string(),
                                             join_sets({common, c.sets, c.grid[k].sets, options.extra_sets})));
          } else {
            build_simulation(read_scene_file(
                c.scene.string(), runner.sets_for(c, c.sweep_values[v], c.grid[k], cfl0,
                                                  runner.transits_of(c, c.sweep_values[v]))));
          }
          grid_ok[v][k] = anywhere[k] = true;
          ++total;
        } catch (const InputError& e) {
          if (reason[k].empty()) reason[k] = e.what();
          not_applicable.push_back(
              {c.label + (c.sweep_key.empty() ? "" : " " + c.sweep_key + "=" + c.sweep_values[v]) + ": " +
                   c.grid[k].label,
               e.what()});
        }
      }
    }
    check_axes_applicable(c.grid, anywhere, reason, fmt::format("{}: case '{}'", file, c.label));
  }

  Progress bar(total, options.quiet);
  StabilityRunner run(options, common, test, bis, budget, bar);
  std::vector<StabRow> rows;
  for (const auto& c : cases) {
    if (!c.skip.empty()) {
      bar.note(fmt::format("case {}: skipped ({})", c.label, c.skip));
      continue;
    }
    for (std::size_t v = 0; v < c.sweep_values.size() && !run.interrupted(); ++v) {
      for (std::size_t k = 0; k < c.grid.size() && !run.interrupted(); ++k) {
        if (!ok[c.label][v][k]) continue;
        const auto& m = c.grid[k];
        const std::string item =
            c.label + (c.sweep_key.empty() ? "" : " " + c.sweep_key + "=" + c.sweep_values[v]) + " " + m.label;
        if (c.mode == "bisect") {
          StabRow r = run.bisect(c, c.sweep_values[v], m, item);
          bar.done(item, fmt::format("max stable C {} ({}, {} runs)", num3(r.max_stable), r.outcome, r.runs));
          rows.push_back(r);
        } else if (c.mode == "fixed") {
          auto rs = run.fixed(c, c.sweep_values[v], m, item);
          std::string info;
          for (const auto& r : rs) info += fmt::format("{}C {}: {}", info.empty() ? "" : "; ", num3(r.cfl), r.outcome);
          bar.done(item, info);
          rows.insert(rows.end(), rs.begin(), rs.end());
        } else {
          auto rs = run.spacing_limits(c, m, item);
          std::string info;
          for (const auto& r : rs) info += fmt::format("{}{}: {}", info.empty() ? "" : "; ", r.value, r.outcome);
          bar.done(item, info);
          rows.insert(rows.end(), rs.begin(), rs.end());
        }
      }
    }
  }
  bar.close();
  write_atomic(fs::path(out_dir) / "stability.csv", stability_csv(rows));
  write_atomic(fs::path(out_dir) / "stability.md", report(name, description, test, bis, cases, rows, not_applicable));
  if (!options.quiet) std::fprintf(stderr, "tables: %s/stability.csv, stability.md\n", out_dir.c_str());
  if (run.interrupted()) {
    std::fprintf(stderr, "fctlab: study interrupted; the tables hold the runs so far\n");
    return kExitOther;
  }
  if (!plot.empty() && run_plot_script(base / plot, out_dir, options.quiet) != 0) return kExitOther;
  return 0;
}

}  // namespace fctlab
