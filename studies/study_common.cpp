#include "studies/study_common.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "core/errors.hpp"
#include "core/run.hpp"

namespace fctlab::study {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::vector<std::string> read_text_list(Params& p, const std::string& key, const std::string& doc,
                                        const std::string& list_of, const std::string& item) {
  std::vector<std::string> v;
  YAML::Node n = p.raw(key, "[]", doc);
  if (!n.IsDefined() || n.IsNull()) return v;
  if (n.IsScalar()) n = YAML::Node(std::vector<std::string>{n.Scalar()});
  if (!n.IsSequence()) p.fail(key, "expected a list of " + list_of);
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) p.fail(key, fmt::format("item {} is not {}", i, item));
    v.push_back(n[i].Scalar());
  }
  p.set_resolved(key, n);
  return v;
}

StudyHeader read_study_header(Params& root, const std::string& file) {
  StudyHeader h;
  h.base = fs::path(file).parent_path();
  h.name = root.get<std::string>("study", fs::path(file).stem().string(),
                                 "study name (default output folder)");
  h.description =
      root.get<std::string>("description", "", "what the study measures and how to run it");
  return h;
}

std::string not_applicable_section(
    const std::vector<std::pair<std::string, std::string>>& not_applicable) {
  if (not_applicable.empty()) return "";
  std::string md = "## Combinations not applicable (not run)\n\n";
  for (const auto& [label, why] : not_applicable) md += fmt::format("- `{}`: {}\n", label, why);
  return md + "\n";
}

fs::path scene_file_at(Params& p, const std::string& key, const fs::path& base) {
  const fs::path f = base / p.require<std::string>(key, "scene file, relative to the study");
  // Found here, with the study file's line, not when the scene is first read (an outside
  // sweep of study files, 2026-12-18: "scenes/none.yaml: cannot open", no study line).
  if (!fs::is_regular_file(f)) {
    p.fail(key, fmt::format("no such scene file: {} (relative to the study file)", f.string()));
  }
  return f;
}

std::vector<Override> read_set_list(Params& p, const std::string& key) {
  std::vector<Override> sets;
  const std::vector<std::string> texts = read_text_list(
      p, key, "overrides PATH=VALUE, as with --set", "PATH=VALUE overrides", "a PATH=VALUE text");
  for (std::size_t i = 0; i < texts.size(); ++i) sets.push_back(set_from(p, key, i, texts[i]));
  return sets;
}

Override set_from(const Params& p, const std::string& key, std::size_t item,
                  const std::string& text) {
  return {text, fmt::format("{} item {}", p.where(key), item)};
}

std::vector<Override> join_sets(std::initializer_list<std::vector<Override>> lists) {
  std::vector<Override> all;
  for (const auto& l : lists) all.insert(all.end(), l.begin(), l.end());
  return all;
}

double transit_time(const Scene& s) {
  double t = 0;
  for (const auto& b : s.bodies) t += b.length() / s.material_of(b).wave_speed();
  return t;
}

std::string csv_escape(const std::string& s) {
  std::string t = s;
  std::replace(t.begin(), t.end(), '\n', ' ');
  if (t.find_first_of(",\"") == std::string::npos) return t;
  std::string q = "\"";
  for (char c : t) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string markdown_cell(const std::string& s) {
  std::string t;
  t.reserve(s.size());
  for (char c : s) {
    if (c == '|') {
      t += "\\|";
    } else {
      t += (c == '\n' || c == '\r') ? ' ' : c;
    }
  }
  return t;
}

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : ""; }

// ------------------------------------------------------------------------------------------
// Method grids

namespace {

enum class Axis { discretisation, stabilisation, integrator };

struct AxisItem {
  std::string label;
  std::vector<Override> sets;
  std::optional<YAML::Node> stabilisations, integrators;  ///< per-discretisation replacements
};

std::string scalar_list_text(const YAML::Node& n) {
  std::string t = "[";
  for (std::size_t i = 0; i < n.size(); ++i) t += (i ? ", " : "") + n[i].Scalar();
  return t + "]";
}

std::vector<AxisItem> parse_axis(const Params& p, const std::string& key, const YAML::Node& n,
                                 Axis axis) {
  std::vector<AxisItem> items;
  if (!n.IsDefined() || n.IsNull()) return items;
  if (!n.IsSequence()) p.fail(key, "expected a list of names or {label, set} mappings");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node it = n[i];
    AxisItem a;
    if (it.IsScalar()) {
      const std::string s = it.Scalar();
      a.label = s;
      switch (axis) {
        case Axis::discretisation:
          a.sets = {"method.discretisation=" + s};
          break;
        case Axis::integrator:
          a.sets = {"method.integrator.name=" + s};
          break;
        case Axis::stabilisation: {
          const auto slash = s.find('/');
          if (slash == std::string::npos) {
            a.sets = {"method.stabilisation=" + s};
          } else {
            const std::string st = s.substr(0, slash), lim = s.substr(slash + 1);
            if (st != "fct" || lim.empty())
              p.fail(key, fmt::format("item {} '{}': the shorthand is fct/LIMITER", i, s));
            a.sets = {"method.stabilisation=fct", "method.fct.limiter=" + lim};
          }
          break;
        }
      }
    } else if (it.IsSequence() && axis == Axis::stabilisation) {
      std::string label;
      for (std::size_t k = 0; k < it.size(); ++k) {
        if (!it[k].IsScalar()) p.fail(key, fmt::format("item {}: expected names", i));
        label += (k ? "+" : "") + it[k].Scalar();
      }
      a.label = label;
      a.sets = {"method.stabilisation=" + scalar_list_text(it)};
    } else if (it.IsMap()) {
      std::set<std::string> allowed = {"label", "set", "name"};
      if (axis == Axis::discretisation) allowed.insert({"stabilisations", "integrators"});
      for (auto kv = it.begin(); kv != it.end(); ++kv) {
        const std::string k = kv->first.Scalar();
        if (!allowed.count(k)) {
          std::string names;
          for (const auto& x : allowed) names += (names.empty() ? "" : ", ") + x;
          p.fail(key, fmt::format("item {}: unknown key '{}'; allowed: {}", i, k, names));
        }
      }
      if (it["name"]) {
        const std::string nm = it["name"].Scalar();
        a.label = nm;
        if (axis == Axis::discretisation) a.sets.push_back("method.discretisation=" + nm);
        if (axis == Axis::integrator) a.sets.push_back("method.integrator.name=" + nm);
        if (axis == Axis::stabilisation) a.sets.push_back("method.stabilisation=" + nm);
      }
      if (it["label"]) a.label = it["label"].Scalar();
      if (a.label.empty()) p.fail(key, fmt::format("item {}: needs a label (or a name)", i));
      if (const YAML::Node s = it["set"]) {
        if (s.IsScalar()) {
          a.sets.push_back(s.Scalar());
        } else if (s.IsSequence()) {
          for (std::size_t k = 0; k < s.size(); ++k) {
            if (!s[k].IsScalar())
              p.fail(key, fmt::format("item {}: set item {} is not a PATH=VALUE text", i, k));
            a.sets.push_back(s[k].Scalar());
          }
        } else {
          p.fail(key, fmt::format("item {}: set: expected a list of PATH=VALUE overrides", i));
        }
      }
      if (it["stabilisations"]) a.stabilisations.emplace(YAML::Clone(it["stabilisations"]));
      if (it["integrators"]) a.integrators.emplace(YAML::Clone(it["integrators"]));
    } else {
      p.fail(key, fmt::format("item {}: expected a name or a {{label, set}} mapping", i));
    }
    if (a.label.find('/') != std::string::npos && axis != Axis::stabilisation)
      p.fail(key, fmt::format("item {}: label '{}' may not contain '/'", i, a.label));
    for (auto& o : a.sets) o = set_from(p, key, i, o.text);  // messages name this item
    for (std::size_t j = 0; j < items.size(); ++j) {
      // Two items of one label would give two methods of one name: rows, curves and folders
      // of one overwriting the other's.
      if (items[j].label == a.label)
        p.fail(key, fmt::format("item {}: label '{}' is also item {}'s; each needs its own", i,
                                a.label, j));
    }
    items.push_back(a);
  }
  return items;
}

}  // namespace

std::vector<MethodVariant> read_method_grid(Params& block,
                                            const std::vector<std::string>& default_integrators) {
  YAML::Node dn = block.raw("discretisations", "[]",
                            "discretisation axis: names or {label, set, stabilisations, integrators}");
  YAML::Node sn = block.raw("stabilisations", "[none]",
                            "stabilisation axis: none, viscosity, fct, fct/LIMITER, [viscosity, fct] "
                            "or {label, set}");
  YAML::Node in = block.raw("integrators", "[]", "integrator axis: names or {label, set}");
  YAML::Node mn = block.raw("methods", "[]", "methods outside the cross product: {label, set}");
  {
    const std::pair<const char*, YAML::Node*> keys[] = {
        {"discretisations", &dn}, {"stabilisations", &sn}, {"integrators", &in}, {"methods", &mn}};
    for (const auto& [k, n] : keys) {
      if (n->IsDefined() && !n->IsNull()) block.set_resolved(k, YAML::Clone(*n));
    }
  }
  YAML::Node default_stab(YAML::NodeType::Sequence);
  default_stab.push_back("none");
  YAML::Node default_integ(YAML::NodeType::Sequence);
  for (const auto& s : default_integrators) default_integ.push_back(s);

  const auto discs = parse_axis(block, "discretisations", dn, Axis::discretisation);
  const auto stabs = parse_axis(block, "stabilisations",
                                (sn.IsDefined() && !sn.IsNull()) ? sn : default_stab,
                                Axis::stabilisation);
  const auto integs = parse_axis(block, "integrators",
                                 (in.IsDefined() && !in.IsNull()) ? in : default_integ,
                                 Axis::integrator);
  std::vector<MethodVariant> grid;
  for (const auto& d : discs) {
    const auto ds = d.stabilisations
                        ? parse_axis(block, "discretisations." + d.label + ".stabilisations",
                                     *d.stabilisations, Axis::stabilisation)
                        : stabs;
    const auto di = d.integrators
                        ? parse_axis(block, "discretisations." + d.label + ".integrators",
                                     *d.integrators, Axis::integrator)
                        : integs;
    // An empty axis (`integrators: []`) gives the discretisation no method, silently.
    if (ds.empty() || di.empty()) {
      const char* axis = ds.empty() ? "stabilisations" : "integrators";
      block.fail(d.stabilisations || d.integrators ? "discretisations" : axis,
                 fmt::format("discretisation '{}' gets no method: its {} list is empty",
                             d.label, ds.empty() ? "stabilisations" : "integrators"));
    }
    for (const auto& s : ds) {
      for (const auto& i : di) {
        MethodVariant m;
        m.discretisation = d.label;
        m.stabilisation = s.label;
        m.integrator = i.label;
        m.label = d.label + "/" + s.label + "/" + i.label;
        m.sets = join_sets({d.sets, s.sets, i.sets});
        grid.push_back(m);
      }
    }
  }
  if (mn.IsDefined() && !mn.IsNull()) {
    if (!mn.IsSequence()) block.fail("methods", "expected a list of {label, set} mappings");
    for (const auto& it : parse_axis(block, "methods", mn, Axis::integrator)) {
      if (it.stabilisations || it.integrators)
        block.fail("methods", "an extra method is {label, set} only");
      MethodVariant m;
      m.label = it.label;
      m.sets = it.sets;
      grid.push_back(m);
    }
  }
  if (grid.empty()) {
    block.fail("discretisations",
               "the method grid is empty: give discretisations (and stabilisations, integrators) "
               "or methods");
  }
  std::set<std::string> seen;
  for (const auto& m : grid) {
    if (!seen.insert(m.label).second)
      block.fail("methods", fmt::format("method label '{}' appears twice", m.label));
  }
  return grid;
}

void check_axes_applicable(const std::vector<MethodVariant>& grid,
                           const std::vector<bool>& applicable,
                           const std::vector<std::string>& reason, const std::string& where) {
  // axis label -> (applicable anywhere, first reason)
  std::map<std::string, std::pair<bool, std::string>> axes;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const auto& m = grid[k];
    std::vector<std::string> keys;
    if (m.discretisation.empty()) {
      keys = {"method '" + m.label + "'"};
    } else {
      keys = {"discretisation '" + m.discretisation + "'",
              "stabilisation '" + m.stabilisation + "'", "integrator '" + m.integrator + "'"};
    }
    for (const auto& key : keys) {
      auto& e = axes[key];
      if (applicable[k]) e.first = true;
      if (e.second.empty()) e.second = reason[k];
    }
  }
  for (const auto& [key, e] : axes) {
    if (!e.first) {
      throw InputError(fmt::format("{}: {} is applicable in no combination of the grid; the first "
                                   "reason: {}",
                                   where, key, e.second));
    }
  }
}

// ------------------------------------------------------------------------------------------
// Runs

RunRecord describe_method(const Simulation& sim) {
  RunRecord rec;
  const Scene& sc = sim.file.scene;
  const YAML::Node m = sim.file.method.resolved();
  rec.discretisation = sc.method.discretisation;
  rec.stabilisation = sc.method.stabilisation.text();
  rec.limiter = "-";
  if (sc.method.stabilisation.fct && m["fct"] && m["fct"]["limiter"]) {
    rec.limiter = m["fct"]["limiter"].Scalar();
  } else if (sc.method.discretisation == "fv" && m["fv"] && m["fv"]["limiter"]) {
    rec.limiter = "tvd:" + m["fv"]["limiter"].Scalar();
  }
  rec.integrator = sc.method.integrator.name;
  rec.cfl = sc.method.integrator.cfl;
  rec.spacing = sc.method.spacing;
  rec.points = std::lround(sc.reference_length() / sc.method.spacing);
  rec.end_time = sc.end_time;
  return rec;
}

RunRecord describe_run(const Simulation& sim, const RunResult& r, double error_time) {
  RunRecord rec = describe_method(sim);
  const Scene& sc = sim.file.scene;
  double t = error_time;
  if (!std::isfinite(t)) {
    for (const auto& e : r.errors) t = std::isfinite(t) ? std::max(t, e.time) : e.time;
  }
  for (const auto& e : r.errors) {
    if (!(std::abs(e.time - t) <= 1e-9 * std::max(std::abs(t), 1e-300))) continue;
    rec.time = e.time;
    rec.has_errors = true;
    if (e.field == Field::velocity) {
      rec.velocity = e;
      rec.L1_rel = e.L1 / sc.velocity_scale();
    } else {
      rec.stress = e;
      // The largest exact stress range up to that time (sampled at 32 times): the range at
      // the time itself can vanish (the flyer scene at exactly one transit has the reflected
      // pulse cancelling the incident one: zero stress everywhere but at one point).
      double scale = 0.0;
      if (sim.exact) {
        for (int k = 1; k <= 32; ++k) {
          const auto [lo, hi] = sim.exact->range(Field::stress, e.time * k / 32.0);
          scale = std::max(scale, hi - lo);
        }
      }
      if (!(scale > 0)) scale = 1.0;
      rec.stress_L1_rel = e.L1 / scale;
    }
  }
  const auto& c = r.summary["conservation"];
  rec.energy_rel_change = c["energy_relative_change"].get<double>();
  rec.momentum_rel_change = c["momentum_relative_change"].get<double>();
  rec.wall_seconds = r.wall_seconds;
  rec.steps = r.stats.steps;
  rec.rhs_evals = r.stats.rhs_evals;
  rec.reached_time = r.summary["reached_time"].get<double>();
  rec.status = r.status;
  rec.message = r.message;
  return rec;
}

RunResult run_with_budget(Simulation& sim, const RunOptions& options, double max_seconds,
                          bool& timed_out) {
  timed_out = false;
  if (!(max_seconds > 0) || !std::isfinite(max_seconds)) return run_simulation(sim, options);
  std::mutex mu;
  std::condition_variable cv;
  bool finished = false;
  std::atomic<bool> fired{false};
  std::thread watchdog([&] {
    std::unique_lock<std::mutex> lock(mu);
    if (!cv.wait_for(lock, std::chrono::duration<double>(max_seconds), [&] { return finished; })) {
      fired.store(true);
      request_interrupt();
    }
  });
  RunResult r;
  try {
    r = run_simulation(sim, options);
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(mu);
      finished = true;
    }
    cv.notify_one();
    watchdog.join();
    throw;
  }
  {
    std::lock_guard<std::mutex> lock(mu);
    finished = true;
  }
  cv.notify_one();
  watchdog.join();
  timed_out = fired.load() && r.status == "interrupted";
  return r;
}

namespace {
double proc_status_kb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string k = std::string(key) + ":";
  while (std::getline(in, line)) {
    if (line.rfind(k, 0) == 0) {
      std::istringstream ss(line.substr(k.size()));
      double v = 0;
      ss >> v;
      return v;
    }
  }
  return 0;
}
}  // namespace

double peak_rss_bytes() { return 1024.0 * proc_status_kb("VmHWM"); }
double current_rss_bytes() { return 1024.0 * proc_status_kb("VmRSS"); }
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  return static_cast<bool>(out);
}

// ------------------------------------------------------------------------------------------
// Progress

Progress::Progress(std::size_t total, bool quiet)
    : total_(total), quiet_(quiet), tty_(::isatty(::fileno(stderr)) != 0), start_(Clock::now()) {}

Progress::~Progress() { close(); }

void Progress::draw(const std::string& label) {
  if (quiet_ || !tty_) return;
  constexpr int kWidth = 28;
  const double frac = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  const int fill = static_cast<int>(std::lround(frac * kWidth));
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  std::string eta = "";
  if (done_ > 0 && done_ < total_) {
    const double rest = elapsed * static_cast<double>(total_ - done_) / static_cast<double>(done_);
    eta = rest >= 60 ? fmt::format(" eta {:.0f}m{:02.0f}s", std::floor(rest / 60), std::fmod(rest, 60))
                     : fmt::format(" eta {:.0f}s", rest);
  }
  std::string shown = label.size() > 60 ? label.substr(0, 57) + "..." : label;
  std::fprintf(stderr, "\r\033[K[%s%s] %zu/%zu %3.0f%%%s  %s", std::string(fill, '#').c_str(),
               std::string(kWidth - fill, '-').c_str(), done_, total_, 100 * frac, eta.c_str(),
               shown.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::update(const std::string& label) { draw(label); }

void Progress::done(const std::string& label, const std::string& info) {
  ++done_;
  if (quiet_) return;
  if (tty_) {
    draw(label + ": " + info);
  } else {
    std::fprintf(stderr, "[%zu/%zu] %s: %s\n", done_, total_, label.c_str(), info.c_str());
    std::fflush(stderr);
  }
}

void Progress::note(const std::string& line) {
  if (quiet_) return;
  if (tty_ && drawn_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  drawn_ = false;
}

void Progress::close() {
  if (!quiet_ && tty_ && drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

namespace {
/// A word for /bin/sh: single-quoted, with every ' written as '\'' (a path may hold one).
std::string shell_quote(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

void check_plot_script(Params& root, const fs::path& base, const std::string& plot) {
  // Before the runs, not after them: a missing script had been found only when every run was
  // done (an outside sweep of study files, 2026-12-18).
  if (!plot.empty() && !fs::is_regular_file(base / plot))
    root.fail("plot", fmt::format("no such file: {} (relative to the study file)",
                                  (base / plot).string()));
}

int run_plot_script(const fs::path& script, const std::string& out_dir, bool quiet,
                    const char* written) {
  const std::string py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string shown =
      fmt::format("{} {} {}", shell_quote(py), shell_quote(script.string()), shell_quote(out_dir));
  std::fflush(stdout);  // what this process printed comes before the script's lines
  // posix_spawn, not std::system: the script gets its own process group, so a Ctrl-C at the
  // terminal reaches fctlab alone (std::system's child took it too and printed Python's
  // KeyboardInterrupt traceback: the outside sweep of 2026-12-18), and fctlab, which holds
  // the study's InterruptScope, stops the script with SIGTERM (no traceback) and says so.
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  if (quiet) posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::string a0 = py, a1 = script.string(), a2 = out_dir;
  char* argv[] = {a0.data(), a1.data(), a2.data(), nullptr};
  pid_t pid = -1;
  const int err = posix_spawnp(&pid, py.c_str(), &files, &attr, argv, environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attr);
  std::string how;
  if (err != 0) {
    how = fmt::format("could not be started: {}", std::strerror(err));
  } else {
    bool stopped = false;
    int status = 0;
    for (;;) {
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid) break;
      if (r == -1 && errno != EINTR) {
        status = -1;
        break;
      }
      if (!stopped && interrupt_signalled()) {
        ::kill(pid, SIGTERM);
        stopped = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (stopped) {
      how = "stopped by the interrupt";
    } else if (status == -1) {
      how = "its status is lost";
    } else if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
      how = fmt::format("exit status {}", WEXITSTATUS(status));
    } else if (WIFSIGNALED(status)) {
      how = fmt::format("killed by signal {}", WTERMSIG(status));
    }
  }
  if (how.empty()) return 0;
  std::fprintf(stderr, "fctlab: error: plot script failed (%s: %s); %s\n", shown.c_str(),
               how.c_str(), written);
  return 1;
}

double fitted_rate(const std::vector<double>& h, const std::vector<double>& e) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < h.size() && i < e.size(); ++i) {
    if (!(h[i] > 0) || !(e[i] > 0) || !std::isfinite(h[i]) || !std::isfinite(e[i])) continue;
    const double x = std::log(h[i]), y = std::log(e[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++n;
  }
  if (n < 2) return kNaN;
  const double den = n * sxx - sx * sx;
  return den > 0 ? (n * sxy - sx * sy) / den : kNaN;
}

}  // namespace fctlab::study
