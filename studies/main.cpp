// fctlab: the command line of CONTRACT.md.
//   fctlab run SCENE.yaml [--set PATH=VALUE]... [--out DIR] [--quiet] [--progress-every S]
//              [--plot] [--timers]
//   fctlab study STUDY.yaml [--out DIR] [--set PATH=VALUE]... [--study-set PATH=VALUE]... [--quiet]
//   fctlab list
//   fctlab check SCENE.yaml [--set PATH=VALUE]...
// Exit status: 0 success, 2 bad input, 3 numerical failure, 1 anything else; every failure
// prints one message on stderr, never a stack trace.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>

#include "core/errors.hpp"
#include "core/run.hpp"
#include "studies/catalogue.hpp"
#include "studies/study.hpp"
#include "studies/study_common.hpp"

namespace {

using namespace fctlab;

/// One line per phase of the solve (--timers): seconds, share of the solve, calls.
void print_timers(const RunTimers& t, double solve) {
  const auto line = [solve](const char* name, double seconds, long calls) {
    std::printf("  %-12s %10.4g s  %5.1f %%", name, seconds,
                solve > 0 ? 100 * seconds / solve : 0.0);
    if (calls >= 0) std::printf("  %ld calls", calls);
    std::printf("\n");
  };
  std::printf("  solve time by phase:\n");
  line("rhs", t.phases.rhs.seconds, t.phases.rhs.calls);
  line("post-step", t.phases.post_step.seconds, t.phases.post_step.calls);
  line("stable step", t.phases.stable_step.seconds, t.phases.stable_step.calls);
  line("checks", t.checks.seconds, t.checks.calls);
  const double parts = t.phases.rhs.seconds + t.phases.post_step.seconds +
                       t.phases.stable_step.seconds + t.checks.seconds;
  line("integrator", std::max(0.0, solve - parts), -1);
  std::printf("  (output, outside the solve: %.4g s)\n", t.output_seconds);
}

/// plots/profiles.py, embedded at build time (studies/CMakeLists.txt).
int plot_profiles(const std::string& out, bool quiet) {
  std::string path =
      (std::filesystem::temp_directory_path() / "fctlab_profiles_XXXXXX.py").string();
  const int fd = ::mkstemps(path.data(), 3);
  if (fd < 0) {
    std::fprintf(stderr, "fctlab: error: cannot create a temporary file for the plot script "
                 "(%s); the run's files are written\n", path.c_str());
    return kExitOther;
  }
  const std::string script = study::kProfilesPlotScript;
  const bool ok = ::write(fd, script.data(), script.size()) == static_cast<ssize_t>(script.size());
  ::close(fd);
  const int rc = ok ? study::run_plot_script(path, out, quiet, "the run's files are written")
                    : -1;
  if (!ok) std::fprintf(stderr, "fctlab: error: cannot write %s\n", path.c_str());
  std::filesystem::remove(path);
  return rc == 0 ? 0 : kExitOther;
}

int cmd_run(const std::string& scene, const OverrideList& sets, std::string out, bool quiet,
            double progress_every, bool plot, bool timers) {
  // Signals are caught from the start (core/run.hpp): one during the set-up (a large scene's
  // takes seconds) ends the run "interrupted" at its first step, with its summary, where the
  // default action had ended the process with no message (an outside sweep, 2026-12-18).
  const InterruptScope signals;
  Simulation sim = build_simulation(read_scene_file(scene, sets));
  // Warnings go to stdout (and summary.json "warnings"), so that a run that fails leaves one
  // message on stderr, its failure (CONTRACT.md), and a batch log of stdout keeps them.
  if (!quiet) {
    for (const auto& w : sim.file.warnings()) std::printf("fctlab: warning: %s\n", w.c_str());
    std::fflush(stdout);
  }
  if (out.empty()) out = "out/" + sim.file.scene.name;
  RunResult r = run_simulation(sim, RunOptions{out, quiet, progress_every, timers});
  if (!quiet) {  // the run's own warnings, after the scene's printed above
    for (std::size_t k = sim.file.warnings().size(); k < r.warnings.size(); ++k)
      std::printf("fctlab: warning: %s: %s\n", scene.c_str(), r.warnings[k].c_str());
  }
  // --plot draws whatever profiles the run wrote, also those of a failed or interrupted run.
  const bool plotted = plot && std::filesystem::exists(std::filesystem::path(out) / "profiles.csv");
  if (r.exit_status != 0) {
    if (plotted) plot_profiles(out, quiet);
    std::fprintf(stderr, "fctlab: %s: %s (files so far are in %s)\n", scene.c_str(),
                 r.message.c_str(), out.c_str());
    return r.exit_status;
  }
  if (!quiet) {
    std::printf("%s: %s, %ld steps, %ld rhs evaluations, solve %.3f s -> %s\n",
                sim.file.scene.name.c_str(), r.status.c_str(), r.stats.steps, r.stats.rhs_evals,
                r.wall_seconds, out.c_str());
    for (const auto& e : r.errors) {
      std::printf("  t = %-9.3g %-8s L1 = %-10.4g Linf = %-10.4g over = %6.2f %%  under = %6.2f %%\n",
                  e.time, field_name(e.field), e.L1, e.Linf, 100 * e.overshoot, 100 * e.undershoot);
    }
    if (r.timers) print_timers(*r.timers, r.wall_seconds);
  }
  return plotted ? plot_profiles(out, quiet) : 0;
}

int cmd_check(const std::string& scene, const OverrideList& sets) {
  Simulation sim = build_simulation(read_scene_file(scene, sets));
  // The integrator's set-up reads what only it can check (PETSc's options string: an option
  // no PETSc object reads passed `check` and failed `run` with status 2; the contract audit
  // of 2026-12-17). It takes no step.
  std::vector<double> y0(sim.discretisation->size());
  sim.discretisation->initial_state(y0);
  sim.integrator->init(*sim.discretisation, 0.0, y0);
  check_step_budget(sim, y0);  // as run_simulation does
  std::printf("# %s: valid scene; resolved (every default filled in):\n", scene.c_str());
  std::printf("%s", sim.file.resolved_yaml().c_str());
  std::printf("\n# components this scene builds:\n");
  for (const auto& c : sim.components()) std::printf("#   %s\n", c.c_str());
  std::printf("\n# keys read (default; meaning):\n");
  for (const auto& d : sim.file.root.context()->docs) {
    std::printf("#   %-36s %-14s %s\n", d.path.c_str(),
                d.default_value.empty() ? "(required)" : d.default_value.c_str(), d.doc.c_str());
  }
  // As comments, so that the printed scene still reads as one (stderr stays for errors).
  for (const auto& w : sim.file.warnings()) std::printf("# warning: %s\n", w.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // A reader of stdout that goes away (`| head`, a closed log pipe) must not kill a long run
  // before it writes its files: with SIGPIPE ignored such writes only fail (EPIPE).
  std::signal(SIGPIPE, SIG_IGN);
  register_everything();
  CLI::App app{"fctlab: Flux-Corrected Transport on meshed (FD/FV) and meshfree (SPH) "
               "discretisations of 1-D stress waves"};
  app.require_subcommand(1);
  std::string scene, out, study;
  std::vector<std::string> sets;
  bool quiet = false;

  auto* run = app.add_subcommand("run", "run a scene and write profiles.csv, summary.json, resolved.yaml");
  run->add_option("scene", scene, "scene file (YAML)")->required();
  run->add_option("--set", sets, "override a key: PATH=VALUE (repeatable)");
  auto* run_out = run->add_option("--out", out, "output folder (default out/<scene name>)");
  run->add_flag("--quiet", quiet, "no progress line, no summary on stdout");
  bool timers = false;
  run->add_flag("--timers", timers,
                "time the solve's phases (rhs, post-step FCT, stable step, checks, integrator): "
                "printed and in summary.json \"timers\"; about 0.1 us per timed call");
  bool plot = false;
  run->add_flag("--plot", plot,
                "after the run, draw OUT/profiles.png (velocity and stress at every output time, "
                "exact dashed; needs python3-matplotlib)");
  double progress_every = 30;
  run->add_option("--progress-every", progress_every,
                  "when stderr is not a terminal: seconds between the progress lines on stdout "
                  "(default 30)");

  auto* chk = app.add_subcommand("check", "validate a scene and print it resolved; run nothing");
  chk->add_option("scene", scene, "scene file (YAML)")->required();
  chk->add_option("--set", sets, "override a key: PATH=VALUE (repeatable)");

  auto* lst = app.add_subcommand("list", "every registered kernel, limiter, integrator, model");

  auto* stu = app.add_subcommand("study", "run a study file (a set of runs, a table, plots)");
  stu->add_option("study", study, "study file (YAML)")->required();
  auto* study_out = stu->add_option("--out", out, "output folder (default out/<study name>)");
  stu->add_option("--set", sets, "override a key of every run: PATH=VALUE (repeatable)");
  std::vector<std::string> study_sets;
  stu->add_option("--study-set", study_sets,
                  "override a key of the study file itself: PATH=VALUE (repeatable), e.g. "
                  "'spacings=[1e-3, 5e-4]'");
  stu->add_flag("--quiet", quiet, "no progress display");

  if (argc > 1 && argv[1][0] != '-') {
    const std::string cmd = argv[1];
    if (cmd != "run" && cmd != "check" && cmd != "list" && cmd != "study") {
      std::fprintf(stderr, "fctlab: error: unknown command '%s'; expected run, check, list or study "
                   "(see fctlab --help)\n", cmd.c_str());
      return kExitInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "fctlab: error: %s (see fctlab --help)\n", e.what());
    return kExitInput;
  }

  // `--out ''` fell back to the default folder without a word (the contract audit).
  for (const auto* o : {run_out, study_out}) {
    if (o->count() > 0 && out.empty()) {
      std::fprintf(stderr, "fctlab: error: --out: empty path; expected a folder name\n");
      return kExitInput;
    }
  }
  // `check` and `list` print their whole result on stdout: a failed write (a full disk,
  // /dev/full) exited 0 with the output lost (the contract audit).
  // A reader that took what it wanted and left (`fctlab list | head`) is no failure: EPIPE
  // ends quietly with the command's own status, as a program killed by SIGPIPE would print
  // nothing (it had exited 1 with "Broken pipe"; outside sweep 10).
  const auto stdout_written = [](int rc) {
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      if (errno == EPIPE) return rc;
      std::fprintf(stderr, "fctlab: error: writing to stdout failed: %s\n", std::strerror(errno));
      return rc == 0 ? kExitOther : rc;
    }
    return rc;
  };
  try {
    if (run->parsed()) {
      if (!(progress_every >= 0) || !std::isfinite(progress_every)) {
        std::fprintf(stderr, "fctlab: error: --progress-every: got %g; expected a number of "
                     "seconds >= 0\n", progress_every);
        return kExitInput;
      }
      return cmd_run(scene, sets, out, quiet, progress_every, plot, timers);
    }
    if (chk->parsed()) return stdout_written(cmd_check(scene, sets));
    if (lst->parsed()) {
      print_catalogue(stdout);
      return stdout_written(0);
    }
    if (stu->parsed()) {
      StudyOptions o;
      o.out_dir = out;
      o.extra_sets.assign(sets.begin(), sets.end());
      for (const auto& t : study_sets) o.study_sets.emplace_back(t, "--study-set");
      o.quiet = quiet;
      return run_study(study, o);
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "fctlab: error: %s\n", e.what());
    return kExitInput;
  } catch (const NumericalError& e) {
    std::fprintf(stderr, "fctlab: numerical failure: %s\n", e.what());
    return kExitNumerical;
  } catch (const std::bad_alloc&) {
    // Before the run's stepping (building the scene's arrays): what the run loop says of its
    // own (core/run.cpp), with the scene's file.
    std::fprintf(stderr, "fctlab: error: %s: out of memory while setting up the run (the "
                 "machine, or a limit on the process, has less free memory than the scene "
                 "needs: expected a coarser method.spacing or fewer points)\n",
                 (stu->parsed() ? study : scene).c_str());
    return kExitOther;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fctlab: error: %s\n", e.what());
    return kExitOther;
  } catch (...) {
    std::fprintf(stderr, "fctlab: error: unknown failure\n");
    return kExitOther;
  }
  return kExitOther;
}
