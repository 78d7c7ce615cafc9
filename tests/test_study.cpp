// The study runner (studies/study) end to end: the paper comparison run small (coarse spacing)
// writes one table row per run, output time and field, the Markdown table and the figures,
// and its invariants hold (FCT removes most of pure SPH's overshoot). A bad study file is
// status 2.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <thread>

#include "study_files.hpp"

namespace fs = std::filesystem;

namespace {

using namespace fctlab::testing;

}  // namespace

TEST(Study, PaperComparisonRunsSmallAndWritesItsTableAndFigures) {
  const fs::path out = fs::temp_directory_path() / ("fctlab_test_study_" + std::to_string(::getpid()));
  const std::string study = std::string(FCTLAB_SOURCE_DIR) + "/studies/paper/paper.yaml";
  ASSERT_EQ(run("study '" + study + "' --quiet --set method.spacing=5e-4 --out '" + out.string() + "' >/dev/null"), 0);
  const auto rows = read_csv(out / "table.csv");
  // 13 runs x 2 output times x 2 fields
  ASSERT_EQ(rows.size(), 52u);
  std::map<std::string, double> over;  // velocity overshoot at 10 us by label
  for (const auto& r : rows) {
    EXPECT_EQ(r.at("status"), "completed") << r.at("label");
    if (r.at("field") == "velocity" && std::stod(r.at("time")) < 2e-5)
      over[r.at("label")] = std::stod(r.at("overshoot"));
  }
  EXPECT_GT(over.at("sph_none"), 0.10);  // the paper's Fig. 1 oscillations
  EXPECT_LT(over.at("sph_fct_wide_gc"), 0.5 * over.at("sph_none"));
  EXPECT_LT(over.at("fd_fct_wide"), 0.5 * over.at("fd_none"));
  EXPECT_TRUE(fs::exists(out / "table.md"));
  for (const char* run_dir : {"sph_none", "fd_fct_wide"}) {
    for (const char* f : {"profiles.csv", "summary.json", "resolved.yaml", "exact.csv"})
      EXPECT_TRUE(fs::exists(out / run_dir / f)) << run_dir << "/" << f;
  }
  if (have_matplotlib()) {
    for (const char* png : {"sph_velocity.png", "sph_stress.png", "fd_velocity.png", "fd_stress.png",
                            "fv_velocity.png", "l1_overshoot.png"})
      EXPECT_GT(fs::file_size(out / png), 10000u) << png;
  }
  fs::remove_all(out);
}

// A runs study's table.csv quotes its text fields (a label "sph,wide" had shifted its row by a
// column), table.md escapes a '|' of a title, and a run that failed before its first output
// time keeps its method, steps and reason in both tables (it had shown empty columns, 0 steps
// and no message; outside sweep 9).
TEST(Study, RunsTableQuotesLabelsAndKeepsAFailedRunsMethodAndReason) {
  const fs::path out = fs::temp_directory_path() / ("fctlab_study_quoting_" + std::to_string(::getpid()));
  const fs::path f = out.string() + ".yaml";
  const std::string scene = std::string(FCTLAB_SOURCE_DIR) + "/studies/scenes/flyer_impact.yaml";
  std::ofstream(f) << "study: quoting\nscene: " << scene
                   << "\nset: [method.discretisation=fd, method.spacing=1e-3, end_time=12e-6,"
                      " 'output.times=[10e-6]']\nruns:\n"
                      "  - {label: \"fd,wide\", title: \"FD | widened\", set: [method.stabilisation=fct]}\n"
                      "  - {label: fd_fe, title: blows up, set: [method.integrator.name=forward_euler]}\n";
  ASSERT_EQ(run("study '" + f.string() + "' --quiet --out '" + out.string() + "' >/dev/null 2>&1"), 0);
  const auto rows = read_csv(out / "table.csv");
  ASSERT_EQ(rows.size(), 3u);  // two fields of the first run, one row of the failed one
  EXPECT_EQ(rows[0].at("label"), "fd,wide");
  EXPECT_EQ(rows[0].at("title"), "FD | widened");
  EXPECT_EQ(rows[0].at("discretisation"), "fd");
  EXPECT_EQ(rows[0].at("status"), "completed");
  EXPECT_EQ(rows[0].at("message"), "");
  const auto& failed = rows[2];
  EXPECT_EQ(failed.at("label"), "fd_fe");
  EXPECT_EQ(failed.at("status"), "failed");
  EXPECT_EQ(failed.at("discretisation"), "fd");
  EXPECT_EQ(failed.at("integrator"), "forward_euler");
  EXPECT_EQ(failed.at("spacing"), "0.001");
  EXPECT_GT(std::stol(failed.at("steps")), 0);
  EXPECT_NE(failed.at("message").find("instability detected"), std::string::npos) << failed.at("message");
  std::ifstream md(out / "table.md");
  const std::string table(std::istreambuf_iterator<char>(md), {});
  EXPECT_NE(table.find("| FD \\| widened |"), std::string::npos) << table;
  EXPECT_NE(table.find("Runs that did not complete:\n\n- `fd_fe`: instability detected"),
            std::string::npos) << table;
  fs::remove_all(out);
  fs::remove(f);
}

TEST(Study, BadStudyFileIsStatus2) {
  const fs::path f = fs::temp_directory_path() / ("fctlab_bad_study_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(f) << "study: x\nscene: ../nope.yaml\nruns: [{label: a}]\n";
  EXPECT_EQ(run("study '" + f.string() + "' --quiet 2>/dev/null"), 2);
  std::ofstream(f) << "study: x\nscene: " << FCTLAB_SOURCE_DIR
                   << "/studies/scenes/flyer_impact.yaml\nruns: [{label: a, set: [method.nosuch=1]}]\n";
  EXPECT_EQ(run("study '" + f.string() + "' --quiet 2>/dev/null"), 2);
  fs::remove(f);
}

// A study file is read by the scene loader; its messages must call it a study file.
TEST(Study, UnreadableOrEmptyStudyFileIsNamedAStudy) {
  const fs::path dir = fs::temp_directory_path() / ("fctlab_study_msg_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto message = [&](const fs::path& study) {
    const fs::path err = dir / "stderr.txt";
    EXPECT_EQ(run("study '" + study.string() + "' --quiet 2>'" + err.string() + "'"), 2);
    std::ifstream in(err);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string missing = message(dir / "nosuch.yaml");
  EXPECT_NE(missing.find("cannot open the study file"), std::string::npos) << missing;
  std::ofstream(dir / "empty.yaml") << "";
  const std::string empty = message(dir / "empty.yaml");
  EXPECT_NE(empty.find("the study file is empty"), std::string::npos) << empty;
  EXPECT_EQ(empty.find("scene"), std::string::npos) << empty;
  fs::remove_all(dir);
}

// Labels name folders, table rows and plot files: a repeated label (or a run named after the
// study's own table) is bad input, status 2 naming the key, before any run; so are an empty
// method axis, an error time after the scene's end and a plot script that is not there. Before, a runs
// study's second run overwrote the first's folder, a stability study with a repeated case
// label crashed (SIGSEGV), and a run named table.csv ended with a raw filesystem error.
TEST(Study, RepeatedLabelsAreStatus2NamingTheKey) {
  const fs::path dir = fs::temp_directory_path() / ("fctlab_study_labels_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string scene = std::string(FCTLAB_SOURCE_DIR) + "/studies/scenes/flyer_impact.yaml";
  const auto message = [&](const std::string& text) {
    std::ofstream(dir / "s.yaml") << text;
    const fs::path err = dir / "stderr.txt";
    EXPECT_EQ(run("study '" + (dir / "s.yaml").string() + "' --out '" + (dir / "out").string() +
                  "' --quiet 2>'" + err.string() + "'"),
              2)
        << text;
    std::ifstream in(err);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  std::string m = message("study: x\nscene: " + scene +
                          "\nruns:\n  - {label: a, set: [method.discretisation=fd]}\n"
                          "  - {label: a, set: [method.discretisation=sph]}\n");
  EXPECT_NE(m.find("s.yaml:5: runs.1.label: 'a' is also the label of run 0"), std::string::npos) << m;
  m = message("study: x\nscene: " + scene + "\nruns: [{label: table.csv}]\n");
  EXPECT_NE(m.find("runs.0.label: 'table.csv' is a name the study writes itself"), std::string::npos) << m;
  m = message("study: x\nkind: stability\ngrid: {discretisations: [fd], integrators: [leapfrog]}\n"
              "cases:\n  - {label: c, scene: " + scene + ", mode: fixed, cfls: [0.5], sweep: "
              "{key: bodies.0.velocity, values: [5, 50]}}\n  - {label: c, scene: " + scene +
              ", mode: fixed, cfls: [0.5]}\n");
  EXPECT_NE(m.find("cases.1.label: 'c' is also the label of case 0"), std::string::npos) << m;
  m = message("study: x\nkind: work_precision\nscenes:\n  - {file: " + scene + ", label: s}\n"
              "  - {file: " + scene + ", label: s}\n");
  EXPECT_NE(m.find("scenes.1.label: 's' is also the label of scene 0"), std::string::npos) << m;
  m = message("study: x\nkind: stability\ngrid: {discretisations: [fd, fd], integrators: [leapfrog]}\n"
              "cases:\n  - {label: c, scene: " + scene + ", mode: fixed, cfls: [0.5]}\n");
  EXPECT_NE(m.find("label 'fd' is also item 0's"), std::string::npos) << m;
  // An axis given empty, and errors asked for after the scene's end, were runs with no rows.
  m = message("study: x\nkind: work_precision\nspacings: [2e-3]\nscene: " + scene +
              "\ngrid: {discretisations: [fd, sph], integrators: []}\n");
  EXPECT_NE(m.find("grid.integrators: discretisation 'fd' gets no method"), std::string::npos) << m;
  m = message("study: x\nkind: work_precision\nspacings: [2e-3]\nscene: " + scene +
              "\nerror_time: 1\ngrid: {discretisations: [fd]}\n");
  EXPECT_NE(m.find("s.yaml:5: error_time: 1 s is after the end_time"), std::string::npos) << m;
  // A plot script that is not there is found before the runs, not after them.
  m = message("study: x\nscene: " + scene + "\nruns: [{label: a}]\nplot: nosuch.py\n");
  EXPECT_NE(m.find("s.yaml:4: plot: no such file"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(dir / "out" / "a")) << "no run before the check";
  // One that fails is reported by its exit status (the raw wait status read 'status 768').
  std::ofstream(dir / "fail.py") << "import sys\nsys.exit(3)\n";
  std::ofstream(dir / "s.yaml") << "study: x\nscene: " << scene
                                << "\nset: [method.spacing=2e-3, end_time=2e-6, output.times=2e-6]"
                                   "\nruns: [{label: a}]\nplot: fail.py\n";
  EXPECT_EQ(run("study '" + (dir / "s.yaml").string() + "' --out '" + (dir / "out").string() +
                "' --quiet 2>'" + (dir / "err.txt").string() + "'"),
            1);
  std::ifstream in(dir / "err.txt");
  m = std::string(std::istreambuf_iterator<char>(in), {});
  EXPECT_NE(m.find("exit status 3"), std::string::npos) << m;
  fs::remove_all(dir);
}

// Errors of the overrides a study file asks for name the study file's line and key, not
// "(--set)" (an outside sweep of study files, 2026-12-18); --study-set errors say so; a missing
// scene file, an empty list and an output folder onto a file are status 2 naming the key.
TEST(Study, ErrorsOfTheStudysOwnOverridesNameItsLine) {
  const fs::path dir =
      fs::temp_directory_path() / ("fctlab_study_lines_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string scene = std::string(FCTLAB_SOURCE_DIR) + "/studies/scenes/flyer_impact.yaml";
  const auto message = [&](const std::string& text, const std::string& args = "",
                           const std::string& out = "out") {
    std::ofstream(dir / "s.yaml") << text;
    const fs::path err = dir / "stderr.txt";
    EXPECT_EQ(run("study '" + (dir / "s.yaml").string() + "' --out '" + (dir / out).string() +
                  "' --quiet " + args + " 2>'" + err.string() + "'"),
              2)
        << text;
    std::ifstream in(err);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  std::string m = message("study: x\nscene: " + scene +
                          "\nruns:\n  - {label: a}\n  - {label: b, set: [method.spacing=1e-3, "
                          "method.nosuch=1]}\n");
  EXPECT_NE(m.find("/s.yaml:5: runs.1.set item 1): method.nosuch: unknown key"), std::string::npos)
      << m;
  EXPECT_EQ(m.find("--set"), std::string::npos) << m;
  m = message("study: x\nscene: " + scene + "\nruns: [{label: a}]\n", "--set method.nosuch=1");
  EXPECT_NE(m.find("(--set): method.nosuch: unknown key"), std::string::npos) << m;
  m = message("study: x\nscene: " + scene + "\nruns: [{label: a}]\n", "--study-set nosuch=1");
  EXPECT_NE(m.find("s.yaml (--study-set): nosuch: unknown key"), std::string::npos) << m;
  m = message(
      "study: x\nkind: stability\ngrid: {discretisations: [fd], integrators: [leapfrog]}\n"
      "cases:\n  - {label: c, scene: " +
      scene +
      ", mode: fixed, cfls: [0.5],\n"
      "     sweep: {key: bodies.0.nosuch, values: [5]}}\n");
  EXPECT_NE(m.find("/s.yaml:6: cases.0.sweep.key): bodies.0.nosuch: unknown key"),
            std::string::npos)
      << m;
  m = message(
      "study: x\nkind: work_precision\nspacings: [2e-3]\nscenes:\n  - {file: nosuch.yaml}\n"
      "grid: {discretisations: [fd]}\n");
  EXPECT_NE(m.find("s.yaml:5: scenes.0.file: no such scene file"), std::string::npos) << m;
  m = message(
      "study: x\nkind: work_precision\nspacings: [2e-3]\nscenes: []\n"
      "grid: {discretisations: [fd]}\n");
  EXPECT_NE(m.find("s.yaml:4: scenes: an empty list; expected at least one item"),
            std::string::npos)
      << m;
  // A sweep value the scene refuses is bad input (it was "not applicable" to every method and
  // the study ended 0), and so is a bisection whose max is below its min.
  m = message("study: x\nkind: stability\ngrid: {discretisations: [fd], integrators: [leapfrog]}\n"
              "cases:\n  - {label: c, scene: " + scene + ", mode: fixed, cfls: [0.5],\n"
              "     sweep: {key: bodies.0.velocity, values: [5, fast]}}\n");
  EXPECT_NE(m.find("case 'c': sweep value 'fast'"), std::string::npos) << m;
  EXPECT_NE(m.find("bodies.0.velocity: expected a number"), std::string::npos) << m;
  m = message("study: x\nkind: stability\nbisection: {min: 10, max: 0.05}\n"
              "grid: {discretisations: [fd], integrators: [leapfrog]}\n"
              "cases:\n  - {label: c, scene: " + scene + "}\n");
  EXPECT_NE(m.find("bisection.max: 0.05 is below min (10)"), std::string::npos) << m;
  std::ofstream(dir / "afile") << "";
  m = message("study: x\nscene: " + scene + "\nruns: [{label: a}]\n", "", "afile");
  EXPECT_NE(m.find("(--out): Not a directory; expected a folder"), std::string::npos) << m;
  fs::remove_all(dir);
}

// Ctrl-C at a terminal signals the whole foreground process group. The plot script runs in a
// group of its own (studies/study_common.cpp, run_plot_script), so that only fctlab gets it and
// stops the script with SIGTERM: before, under std::system, the script took the SIGINT too and
// printed Python's KeyboardInterrupt traceback on stderr.
TEST(Study, ACtrlCDuringThePlotScriptStopsItWithoutATraceback) {
  const fs::path dir =
      fs::temp_directory_path() / ("fctlab_study_plotint_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string scene = std::string(FCTLAB_SOURCE_DIR) + "/studies/scenes/flyer_impact.yaml";
  std::ofstream(dir / "slow.py") << "import os, sys, time\n"
                                    "open(sys.argv[1] + '/started', 'w').write(str(os.getpid()))\n"
                                    "time.sleep(60)\n";
  std::ofstream(dir / "s.yaml") << "study: x\nscene: " << scene
                                << "\nset: [method.spacing=2e-3, end_time=2e-6, output.times=2e-6]"
                                   "\nruns: [{label: a}]\nplot: slow.py\n";
  const fs::path out = dir / "out";
  const std::string cmd = "exec '" + std::string(FCTLAB_EXE) + "' study '" +
                          (dir / "s.yaml").string() + "' --quiet --out '" + out.string() + "' 2>'" +
                          (dir / "err.txt").string() + "'";
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP);  // a group of its own, as a terminal's job
  posix_spawnattr_setpgroup(&attr, 0);
  std::string sh = "/bin/sh", c = "-c";
  char* argv[] = {sh.data(), c.data(), const_cast<char*>(cmd.c_str()), nullptr};
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, &attr, argv, environ), 0);
  posix_spawnattr_destroy(&attr);
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(out / "started") &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(out / "started"));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the script is asleep
  ASSERT_EQ(::kill(-pid, SIGINT), 0);                           // Ctrl-C: the whole group
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_LT(seconds, 30) << "the script was stopped, not waited for";
  std::ifstream in(dir / "err.txt");
  const std::string m(std::istreambuf_iterator<char>(in), {});
  EXPECT_EQ(m.find("Traceback"), std::string::npos) << m;
  EXPECT_NE(m.find("plot script failed"), std::string::npos) << m;
  EXPECT_NE(m.find("stopped by the interrupt"), std::string::npos) << m;
  EXPECT_TRUE(fs::exists(out / "table.csv"));
  std::ifstream pin(out / "started");
  pid_t script = 0;
  pin >> script;
  ASSERT_GT(script, 0);
  EXPECT_EQ(::kill(script, 0), -1) << "the script is not left running";
  fs::remove_all(dir);
}
