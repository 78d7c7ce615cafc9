// End-to-end tests of the fctlab command line (CONTRACT.md): exit statuses, messages, the
// output files, reproducibility from resolved.yaml, and interruption.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("fctlab_test_cli_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

Result fctlab(const std::string& args) {
  const fs::path d = scratch("io");
  const std::string cmd = std::string("'") + FCTLAB_EXE + "' " + args + " >'" +
                          (d / "out").string() + "' 2>'" + (d / "err").string() + "'";
  const int raw = std::system(cmd.c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = slurp(d / "out");
  r.err = slurp(d / "err");
  return r;
}

const std::string kScene = std::string(FCTLAB_SOURCE_DIR) + "/studies/scenes/flyer_impact.yaml";

/// A time as YAML reads it back exactly (shortest round-trip form).
std::string fmt_time(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", t);
  return buf;
}

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path p = scratch("scenes") / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

/// A small, fast variant of the flyer scene (coarse spacing).
const std::string kSmall = R"(scene: small
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: flyer,  material: steel, from: -0.02, to: 0.0, velocity: 50}
  - {name: target, material: steel, from: 0.0,   to: 0.10}
output: {times: [10e-6, 28e-6]}
method: {discretisation: fd, spacing: 1e-3}
)";

/// An aluminium bar at rest driven at 10 m/s against a fixed end (boundary work, held ends).
const std::string kDrivenBar = R"(scene: driven
materials:
  aluminium: {model: linear_elastic, density: 2700, bulk_modulus: 76e9, shear_modulus: 26e9}
bodies:
  - {name: bar, material: aluminium, from: 0.0, to: 0.05}
boundaries: {left: {velocity: 10}, right: fixed}
end_time: 12e-6
method: {discretisation: sph, spacing: 2.5e-4, stabilisation: none}
)";

}  // namespace

TEST(Cli, CheckPrintsTheResolvedSceneAndItsComponents) {
  const Result r = fctlab("check '" + kScene + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("spacing: 0.000125"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("components this scene builds"), std::string::npos);
  EXPECT_NE(r.out.find("integrator: leapfrog"), std::string::npos) << r.out;
}

TEST(Cli, FvRunsWithItsOneStepIntegratorWhenTheSceneNamesNone) {
  const auto scene = write_file("fv.yaml", kSmall);  // names no integrator
  const Result r = fctlab("check '" + scene.string() + "' --set method.discretisation=fv");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("integrator: forward_euler"), std::string::npos) << r.out;
  // Naming a multi-stage integrator with the one-step scheme is an input error that says why.
  const Result bad = fctlab("check '" + scene.string() +
                            "' --set method.discretisation=fv --set method.integrator.name=ssprk3");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("semi_discrete"), std::string::npos) << bad.err;
}

TEST(Cli, ListShowsEveryFamily) {
  const Result r = fctlab("list");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* name : {"linear_elastic", "sph", "fd", "leapfrog", "ssprk3", "widened", "boris_book",
                           "zalesak"}) {
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
  }
}

TEST(Cli, BadInputExitsWithStatus2AndOneClearMessage) {
  struct Case {
    std::string args, mention;
  };
  const auto bad_yaml = write_file("bad.yaml", "materials: {\n");
  const auto binary = write_file("bin.yaml", std::string("\x7f" "ELF\x02\x01\x01\0\0\0", 10));
  const auto empty = write_file("empty.yaml", "");
  const auto unknown = write_file("unknown.yaml", kSmall + "colour: red\n");
  // Latin-1, not UTF-8: passed `check`, then its run failed with status 1 when summary.json was
  // written (a sweep of unseen scenes, 2026-12-18).
  const auto latin1 =
      write_file("latin1.yaml", "scene: sm\xe4ll\n" + kSmall.substr(kSmall.find('\n') + 1));
  const std::vector<Case> cases = {
      {"check /nonexistent/scene.yaml", "cannot open"},
      {"check '" + bad_yaml.string() + "'", "YAML syntax error"},
      {"check '" + binary.string() + "'", "binary"},
      {"check '" + empty.string() + "'", "empty"},
      {"check '" + unknown.string() + "'", "colour"},
      {"run '" + unknown.string() + "'", "colour"},
      {"check '" + latin1.string() + "'", "latin1.yaml:1: byte 0xE4 is not UTF-8"},
      {"run '" + latin1.string() + "'", "latin1.yaml:1: byte 0xE4 is not UTF-8"},
      {"check '" + kScene + "' --set 'bodies.0.name=fl\xfc" "er'", "is not UTF-8"},
      {"check '" + kScene + "' --set method.integrator.name=nosuch", "method.integrator.name"},
      {"check '" + kScene + "' --set method.discretisation=mesh", "method.discretisation"},
      {"check '" + kScene + "' --set bodies.0.velocity=fast", "bodies.0.velocity"},
      {"frobnicate", "frobnicate"},
      {"run", "scene"},
  };
  for (const auto& c : cases) {
    const Result r = fctlab(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.mention), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("terminate"), std::string::npos) << r.err;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
  }
}

// `check` sets the integrator up (no step): an option no PETSc object reads passed `check`
// and failed `run` (the contract audit of 2026-12-17).
TEST(Cli, CheckRejectsWhatOnlyTheIntegratorsSetUpSees) {
  const auto f = write_file("petsc_check.yaml", kSmall);
  const std::string petsc = "' --set method.integrator.name=petsc --set "
                            "'method.integrator.options=-ts_type rk";
  Result r = fctlab("check '" + f.string() + petsc + " -ts_bogus 3'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("PETSc did not read the option -ts_bogus"), std::string::npos) << r.err;
  r = fctlab("check '" + f.string() + petsc + "'");
  EXPECT_EQ(r.status, 0) << r.err;
}

// The integrator's set-up checks input too (PETSc's unread options): a run refused there had
// emptied the folder of an earlier run, leaving a resolved.yaml of the refused scene (a sweep
// of unseen scenes, 2026-12-18). Like every other bad input, it now leaves the folder as it was.
TEST(Cli, ARunRefusedAtTheIntegratorsSetUpLeavesTheFolderAsItWas) {
  const auto f = write_file("petsc_folder.yaml", kSmall);
  const fs::path out = scratch("petsc_folder");
  Result r = fctlab("run '" + f.string() + "' --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string summary = slurp(out / "summary.json"), resolved = slurp(out / "resolved.yaml");
  r = fctlab("run '" + f.string() +
             "' --set method.integrator.name=petsc --set 'method.integrator.options=-ts_type rk "
             "-ts_bogus 3' --quiet --out '" +
             out.string() + "'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("PETSc did not read the option -ts_bogus"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  EXPECT_EQ(slurp(out / "resolved.yaml"), resolved);
  EXPECT_TRUE(fs::exists(out / "profiles.csv"));
}

// `check` and `list` exited 0 when their output could not be written; `--out ''` fell back
// to the default folder (the contract audit of 2026-12-17).
TEST(Cli, LostOutputAndEmptyOutFolderAreErrors) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  const fs::path err = scratch("full") / "err";
  for (const std::string& args : {"check '" + kScene + "'", std::string("list")}) {
    const std::string cmd = std::string("'") + FCTLAB_EXE + "' " + args + " >/dev/full 2>'" +
                            err.string() + "'";
    const int raw = std::system(cmd.c_str());
    EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 1) << args;
    EXPECT_NE(slurp(err).find("writing to stdout failed"), std::string::npos) << slurp(err);
  }
  // A reader that leaves early (`| head`) is no lost output: status 0, nothing on stderr (it
  // was status 1 with "Broken pipe"; outside sweep 10). `| true` has left before fctlab writes
  // (with `| head` the outcome depends on which process runs first).
  for (const std::string& args : {"check '" + kScene + "'", std::string("list")}) {
    const std::string cmd = "bash -c \"'" + std::string(FCTLAB_EXE) + "' " + args + " 2>'" +
                            err.string() + "' | true; exit \\${PIPESTATUS[0]}\"";
    const int raw = std::system(cmd.c_str());
    EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 0) << args;
    EXPECT_EQ(slurp(err), "") << args;
  }
  const Result r = fctlab("run '" + kScene + "' --out ''");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--out: empty path"), std::string::npos) << r.err;
  // A file where the folder should be, or on its path: bad input too (it was status 1).
  const fs::path file = write_file("not_a_folder", "x\n");
  for (const fs::path& out : {file, file / "sub"}) {
    const Result f = fctlab("run '" + kScene + "' --set method.spacing=1e-3 --out '" +
                            out.string() + "'");
    EXPECT_EQ(f.status, 2) << out << "\n" << f.err;
    EXPECT_NE(f.err.find("(--out)"), std::string::npos) << f.err;
  }
}

// An end time beyond the step budget at the initial stable step ran until the crawl test
// called it a step size collapse (status 3); it is an out-of-range input (the contract audit).
TEST(Cli, EndTimeBeyondTheStepBudgetIsBadInput) {
  const auto f = write_file("too_long.yaml", kSmall);
  for (const std::string cmd : {"check", "run"}) {
    const std::string out = cmd == "run" ? " --out '" + scratch("too_long").string() + "'" : "";
    const Result r = fctlab(cmd + " '" + f.string() + "' --set end_time=1e4 --set "
                            "'output.times=[1e4]'" + out);
    EXPECT_EQ(r.status, 2) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find("end_time: end time 1e+04 s needs about"), std::string::npos) << r.err;
  }
}

TEST(Cli, UnusedMethodBlockIsAWarningNotAnError) {
  const auto f = write_file("extra.yaml", kSmall + "  # \n");
  const Result r = fctlab("check '" + f.string() + "' --set method.sph.h_over_dx=1.5");
  EXPECT_EQ(r.status, 0) << r.err;
  // On stdout as a YAML comment: the printed scene still reads as one.
  EXPECT_NE(r.out.find("\n# warning: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("method.sph: block ignored"), std::string::npos) << r.out;
  EXPECT_EQ(r.err, "");
  // Ignored, but still checked by the reader of the component that would use it: an unknown
  // key or a bad value in an unused block was only the warning (the contract audit).
  for (const auto& [set, mention] : std::vector<std::pair<std::string, std::string>>{
           {"method.sph.kernl=cubic_spline", "method.sph.kernl: unknown key"},
           {"method.sph.kernel=gauss", "method.sph.kernel: unknown name 'gauss'"},
           {"method.fct.limitr=widened", "method.fct.limitr: unknown key"},
           {"method.fct.diffusion=0.9", "method.fct.diffusion: value 0.9 is out of range"},
           {"method.fv.limiter=smooth", "method.fv.limiter: unknown name 'smooth'"},
           {"method.viscosity.beta=-2", "method.viscosity.beta: value -2 is out of range"}}) {
    const Result bad = fctlab("check '" + f.string() + "' --set " + set);
    EXPECT_EQ(bad.status, 2) << set << "\n" << bad.err;
    EXPECT_NE(bad.err.find(mention), std::string::npos) << set << "\n" << bad.err;
  }
}

// A run's warnings go to stdout and summary.json, so that a failing run leaves one message on
// stderr (CONTRACT.md); a warning and a failure were two lines there.
TEST(Cli, WarningsGoToStdoutAndTheSummaryAFailureIsOneLineOnStderr) {
  const auto f = write_file("warn.yaml", kSmall);
  const fs::path out = scratch("scene_notes");  // (no "warning" in the path: it is in messages)
  Result r = fctlab("run '" + f.string() + "' --set method.sph.h_over_dx=1.5 --out '" +
                    out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("fctlab: warning: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("method.sph: block ignored"), std::string::npos) << r.out;
  EXPECT_EQ(r.err, "");
  auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  ASSERT_EQ(j["warnings"].size(), 1u) << j.dump();
  EXPECT_NE(j["warnings"][0].get<std::string>().find("method.sph"), std::string::npos);
  // The same warning, and a failure (FD cells inverted by an impact at twice the wave speed).
  r = fctlab("run '" + f.string() + "' --set method.sph.h_over_dx=1.5 --set "
             "bodies.0.velocity=12000 --out '" + out.string() + "'");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["status"], "failed");
  EXPECT_EQ(j["warnings"].size(), 1u) << j.dump();
}

TEST(Cli, RunWritesTheContractFilesAndReproducesFromResolved) {
  const auto scene = write_file("small.yaml", kSmall);
  const fs::path out1 = scratch("run1"), out2 = scratch("run2");
  Result r = fctlab("run '" + scene.string() + "' --quiet --out '" + out1.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string prof = slurp(out1 / "profiles.csv");
  EXPECT_EQ(prof.rfind("time,body,X,x,velocity,stress,density\n", 0), 0u);
  const auto j = nlohmann::json::parse(slurp(out1 / "summary.json"));
  for (const char* key : {"scene", "method", "wall_seconds", "steps", "rhs_evals", "errors", "conservation"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["status"], "completed");
  // Which code made the result: a commit (or "unknown" outside a git checkout), compiler.
  for (const char* key : {"version", "commit", "compiler", "build_type"}) {
    ASSERT_TRUE(j["build"].contains(key)) << key;
    EXPECT_FALSE(j["build"][key].get<std::string>().empty()) << key;
  }
  ASSERT_EQ(j["errors"].size(), 4u);  // 2 times x 2 fields
  EXPECT_EQ(j["errors"][0]["field"], "velocity");
  EXPECT_GT(j["errors"][0]["L1"].get<double>(), 0.0);
  // Re-running the resolved scene gives the identical result.
  r = fctlab("run '" + (out1 / "resolved.yaml").string() + "' --quiet --out '" + out2.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(slurp(out2 / "profiles.csv"), prof);
  EXPECT_EQ(slurp(out2 / "resolved.yaml"), slurp(out1 / "resolved.yaml"));
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(out1))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// --plot draws OUT/profiles.png from the run's files with the embedded plot script, and
// leaves no temporary script behind; the plot's line comes after the run's summary.
TEST(Cli, PlotFlagWritesTheProfilesFigure) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") != 0)
    GTEST_SKIP() << "python3-matplotlib is not installed";
  const auto scene = write_file("small.yaml", kSmall);
  const fs::path out = scratch("it's plotted");  // a quote in the path, for the shell
  fs::remove(out / "profiles.png");
  const auto temporaries = [] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
      n += e.path().filename().string().rfind("fctlab_profiles_", 0) == 0;
    return n;
  };
  const int before = temporaries();
  Result r = fctlab("run '" + scene.string() + "' --plot --out \"" + out.string() + "\"");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string png = slurp(out / "profiles.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(temporaries(), before);
  EXPECT_LT(r.out.find("completed"), r.out.find("plot: ")) << r.out;
}

// --timers: summary.json says where the solve time went, per phase, with the calls each phase
// must have had, and the numbers are bitwise those of an untimed run.
TEST(Cli, TimersSplitTheSolveTimeByPhase) {
  std::string scene_text = kSmall;
  scene_text.replace(scene_text.find("spacing: 1e-3}"), 14, "spacing: 1e-3, stabilisation: fct}");
  const auto scene = write_file("small_fct.yaml", scene_text);
  const fs::path timed = scratch("timed"), plain = scratch("untimed");
  Result r = fctlab("run '" + scene.string() + "' --timers --out '" + timed.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("solve time by phase"), std::string::npos) << r.out;
  ASSERT_EQ(fctlab("run '" + scene.string() + "' --quiet --out '" + plain.string() + "'").status, 0);
  EXPECT_EQ(slurp(timed / "profiles.csv"), slurp(plain / "profiles.csv"));
  const auto j = nlohmann::json::parse(slurp(timed / "summary.json"));
  EXPECT_FALSE(nlohmann::json::parse(slurp(plain / "summary.json")).contains("timers"));
  ASSERT_TRUE(j.contains("timers"));
  const auto& t = j["timers"];
  const long steps = j["steps"].get<long>();
  ASSERT_GT(steps, 10);
  // Leapfrog: two half right-hand sides per step; one FCT post-step, one stable-step estimate
  // and one round of checks per step.
  EXPECT_EQ(t["rhs"]["calls"].get<long>(), 2 * steps);
  EXPECT_EQ(t["post_step"]["calls"].get<long>(), steps);
  EXPECT_EQ(t["stable_step"]["calls"].get<long>(), steps);
  EXPECT_EQ(t["checks"]["calls"].get<long>(), steps);
  const double solve = t["solve_seconds"].get<double>();
  EXPECT_EQ(solve, j["wall_seconds"].get<double>());
  double parts = t["integrator_seconds"].get<double>();
  for (const char* phase : {"rhs", "post_step", "stable_step", "checks"}) {
    const double sec = t[phase]["seconds"].get<double>();
    EXPECT_GT(sec, 0.0) << phase;
    parts += sec;
  }
  EXPECT_GE(t["integrator_seconds"].get<double>(), 0.0);
  EXPECT_NEAR(parts, solve, 1e-9 * std::max(1.0, solve));  // the phases add up to the solve
  EXPECT_GT(t["output_seconds"].get<double>(), 0.0);
}

// Bonded steel / PMMA / steel layers reverberate: tracking the exact waves for thousands of
// transits passes the tracker's budget (5e6 fronts) at about 6.6 ms. The exact solution is a
// diagnostic: the run completes, the errors cover the output times before that, summary.json
// says where and why it was dropped, and stderr warns (found by fuzzing: the run failed with
// status 3 and no summary after 10 s and 0.8 GB).
TEST(Cli, ExactSolutionTooCostlyIsDroppedNotAFailure) {
  const auto scene = write_file("sandwich.yaml", R"(scene: sandwich
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  pmma: {model: linear_elastic, density: 1190, bulk_modulus: 5.1e9, shear_modulus: 1.7e9}
bodies:
  - {name: a, material: steel, from: 0.0, to: 0.01, velocity: 10}
  - {name: b, material: pmma, from: 0.01, to: 0.02}
  - {name: c, material: steel, from: 0.02, to: 0.03}
interfaces: bonded
output: {times: [1e-3, 1e-2]}
method: {discretisation: fd, spacing: 1e-3}
)");
  const fs::path out = scratch("sandwich");
  Result r = fctlab("run '" + scene.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("warning"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("exact solution was dropped"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  ASSERT_EQ(j["warnings"].size(), 1u) << j.dump();
  EXPECT_NE(j["warnings"][0].get<std::string>().find("exact solution was dropped"),
            std::string::npos);
  EXPECT_EQ(j["status"], "completed");
  ASSERT_TRUE(j.contains("exact_solution"));
  EXPECT_EQ(j["exact_solution"]["status"], "dropped");
  const double at = j["exact_solution"]["dropped_at"].get<double>();
  EXPECT_GT(at, 1e-3);
  EXPECT_LT(at, 1e-2);
  ASSERT_EQ(j["errors"].size(), 2u);  // velocity and stress at 1 ms only
  EXPECT_EQ(j["errors"][0]["time"].get<double>(), 1e-3);
  EXPECT_FALSE(j["conservation"].contains("exact_energy_final"));
  // Both output times are written.
  const std::string prof = slurp(out / "profiles.csv");
  EXPECT_NE(prof.find("\n0.01,"), std::string::npos);
  // A scene the tracker affords says so.
  const auto small = write_file("small.yaml", kSmall);
  ASSERT_EQ(fctlab("run '" + small.string() + "' --quiet --out '" + out.string() + "'").status, 0);
  EXPECT_EQ(nlohmann::json::parse(slurp(out / "summary.json"))["exact_solution"]["status"], "used");
}

// Many output times: the files are rewritten at a bounded rate, not after every output time,
// and must still end up holding every one of them.
TEST(Cli, ManyOutputTimesAreAllWritten) {
  std::string times = "[";
  for (int i = 1; i <= 300; ++i) times += (i > 1 ? ", " : "") + fmt_time(28e-6 * i / 300);
  times += "]";
  std::string text = kSmall;
  text.replace(text.find("times: [10e-6, 28e-6]"), 21, "times: " + times);
  const auto scene = write_file("many_times.yaml", text);
  const fs::path out = scratch("many_times");
  Result r = fctlab("run '" + scene.string() + "' --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* file : {"profiles.csv", "exact.csv"}) {
    std::istringstream lines(slurp(out / file));
    std::string line, last;
    std::getline(lines, line);  // header
    int distinct = 0;
    while (std::getline(lines, line)) {
      const std::string t = line.substr(0, line.find(','));
      if (t != last) ++distinct;
      last = t;
    }
    EXPECT_EQ(distinct, 300) << file;
  }
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["errors"].size(), 600u);
}

// A body far from the origin, finely resolved: X and x keep every digit (10 significant digits
// merged neighbouring particles and wrote x = X for the moving flyer; found by fuzzing).
TEST(Cli, PositionsFarFromTheOriginKeepTheirDigits) {
  const auto scene = write_file("offset.yaml", R"(scene: offset
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: flyer, material: steel, from: 1000.0, to: 1000.0001, velocity: 10}
  - {name: target, material: steel, from: 1000.0001, to: 1000.0004}
output: {times: [1e-8]}
method: {discretisation: sph, spacing: 1e-6, stabilisation: fct}
)");
  const fs::path out = scratch("offset");
  Result r = fctlab("run '" + scene.string() + "' --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(slurp(out / "profiles.csv"));
  std::string line;
  std::getline(lines, line);
  std::set<double> xs;
  int rows = 0, moved = 0;
  while (std::getline(lines, line)) {
    std::istringstream cells(line);
    std::string t, body, X, x;
    std::getline(cells, t, ',');
    std::getline(cells, body, ',');
    std::getline(cells, X, ',');
    std::getline(cells, x, ',');
    ++rows;
    xs.insert(std::stod(X));
    if (body == "flyer" && std::stod(x) != std::stod(X)) ++moved;
  }
  EXPECT_EQ(rows, 400);
  EXPECT_EQ(static_cast<int>(xs.size()), rows);  // every particle its own X
  EXPECT_GE(moved, 90);  // the flyer's particles (100) moved by about 1e-7 m
}

// Output times at 0 (the initial state), at 1e-300 s and a hair (1e-19 s) after another are
// resolved by a tiny landing step, not refused as a step-size collapse (found by fuzzing).
TEST(Cli, OutputTimesAtZeroAndCloseTogetherAreResolved) {
  std::string text = kSmall;
  text.replace(text.find("times: [10e-6, 28e-6]"), 21,
               "times: [0, 1e-300, 1e-6, 1.0000000000001e-6, 2e-6]");
  for (const std::string disc : {"fd", "sph"}) {
    SCOPED_TRACE(disc);
    const auto scene = write_file("close_times.yaml", text);
    const fs::path out = scratch("close_times_" + disc);
    Result r = fctlab("run '" + scene.string() + "' --quiet --set method.discretisation=" + disc +
                      " --out '" + out.string() + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
    ASSERT_EQ(j["errors"].size(), 10u);
    EXPECT_EQ(j["errors"][0]["time"].get<double>(), 0.0);
    // At t = 0 the flyer still moves at its initial 50 m/s.
    std::istringstream lines(slurp(out / "profiles.csv"));
    std::string header, first;
    std::getline(lines, header);
    std::getline(lines, first);
    EXPECT_EQ(first.rfind("0,flyer,", 0), 0u) << first;
    const auto X = first.find(',', 8), x = first.find(',', X + 1), v = first.find(',', x + 1);
    EXPECT_EQ(first.substr(x + 1, v - x - 1), "50") << first;
  }
}

// With stderr not a terminal (a batch log), a run writes full progress lines on stdout every
// --progress-every seconds (0: every check, 64 steps) and nothing on stderr; --quiet none.
TEST(Cli, RunInALogShowsProgressLinesOnStdout) {
  const auto scene = write_file("small.yaml", kSmall);
  const fs::path out = scratch("progress");
  Result r = fctlab("run '" + scene.string() + "' --progress-every 0 --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  std::istringstream lines(r.out);
  std::string line;
  int progress = 0;
  double last_percent = -1;
  while (std::getline(lines, line)) {
    if (line.rfind("  t = ", 0) != 0 || line.find(" step ") == std::string::npos) continue;
    ++progress;
    const auto pct = line.find(" %");
    ASSERT_NE(pct, std::string::npos) << line;
    const double percent = std::stod(line.substr(pct - 5, 5));
    EXPECT_GT(percent, last_percent) << line;  // the lines go forward in time
    EXPECT_LE(percent, 100.0) << line;
    last_percent = percent;
  }
  // 28 us at cfl 0.5 on 1 mm cells: about 144 steps, a line at steps 64 and 128.
  EXPECT_GE(progress, 2) << r.out;
  r = fctlab("run '" + scene.string() + "' --progress-every 0 --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");
  r = fctlab("run '" + scene.string() + "' --progress-every -1 --out '" + out.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--progress-every"), std::string::npos) << r.err;
}

TEST(Cli, InterruptedRunKeepsFinishedFilesAndSaysHowItEnded) {
  // A long run (fine spacing, many outputs) interrupted with SIGTERM, and with SIGHUP (the
  // terminal of an interactive run closed).
  std::string long_scene = kSmall;
  long_scene.replace(long_scene.find("spacing: 1e-3"), 13, "spacing: 2e-6");
  long_scene.replace(long_scene.find("times: [10e-6, 28e-6]"), 21,
                     "times: [1e-7, 2e-7, 3e-7, 4e-7, 5e-7, 28e-6]");
  const auto scene = write_file("long.yaml", long_scene);
  for (const std::string signal : {"TERM", "HUP"}) {
    SCOPED_TRACE("SIG" + signal);
    const fs::path out = scratch("interrupted_" + signal);
    const std::string cmd = std::string("exec '") + FCTLAB_EXE + "' run '" + scene.string() +
                            "' --quiet --out '" + out.string() + "' 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    // Wait until the first profiles are written, then interrupt.
    for (int i = 0; i < 600 && !fs::exists(out / "profiles.csv"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(fs::exists(out / "profiles.csv"));
    std::system(("pkill -" + signal + " -f '" + out.string() + "'").c_str());
    const int raw = pclose(p);
    const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    EXPECT_EQ(status, 1);
    const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
    EXPECT_EQ(j["status"], "interrupted");
    EXPECT_NE(j["message"].get<std::string>().find("interrupted by SIG" + signal + " at t ="),
              std::string::npos)
        << j["message"];  // which signal (it had said "a signal"; outside sweep 8)
    EXPECT_LT(j["reached_time"].get<double>(), 28e-6);
    const std::string prof = slurp(out / "profiles.csv");
    EXPECT_NE(prof.find("\n1e-07,"), std::string::npos);
  }
}

// A signal stops a study of labelled runs too: it ended the run in progress, went on with
// the next ones and exited 0 (the contract audit of 2026-12-17).
TEST(Cli, InterruptedRunsStudyStopsAndExitsOne) {
  std::string long_scene = kSmall;
  long_scene.replace(long_scene.find("spacing: 1e-3"), 13, "spacing: 2e-6");
  long_scene.replace(long_scene.find("times: [10e-6, 28e-6]"), 21, "times: [1e-7, 28e-6]");
  write_file("long_study_scene.yaml", long_scene);
  const auto study = write_file("long_study.yaml",
                                "study: long\nscene: long_study_scene.yaml\nruns:\n"
                                "  - {label: a, set: [method.discretisation=fd]}\n"
                                "  - {label: b, set: [method.discretisation=fd]}\n");
  const fs::path out = scratch("interrupted_study");
  const std::string cmd = std::string("exec '") + FCTLAB_EXE + "' study '" + study.string() +
                          "' --out '" + out.string() + "' 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  for (int i = 0; i < 600 && !fs::exists(out / "a" / "profiles.csv"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(out / "a" / "profiles.csv"));
  std::system(("pkill -TERM -f '" + out.string() + "'").c_str());
  const int raw = pclose(p);
  EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw), 1);
  EXPECT_FALSE(fs::exists(out / "b")) << "the study went on after the signal";
  const std::string table = slurp(out / "table.csv");  // the runs so far
  EXPECT_NE(table.find("interrupted"), std::string::npos) << table;
}

// A scene at rest driven by a boundary starts with momentum and energy 0: the relative
// changes read 1e305 (fuzzing of 2026-12-17); they are relative to the final values there.
TEST(Cli, ConservationChangesOfASceneStartingAtRestAreFinite) {
  std::string rest = kSmall;
  rest.erase(rest.find(", velocity: 50}"), 14);  // the flyer at rest too
  rest += "boundaries: {left: fixed, right: {velocity: 10}}\n";
  const auto scene = write_file("at_rest.yaml", rest);
  const fs::path out = scratch("at_rest");
  // (SPH: its driven end is a ghost set, so the particles start with exactly 0; FD's end node
  // starts at the boundary's velocity.)
  Result r = fctlab("run '" + scene.string() + "' --set method.discretisation=sph --quiet --out '" +
                    out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  auto c = nlohmann::json::parse(slurp(out / "summary.json"))["conservation"];
  EXPECT_EQ(c["energy_initial"].get<double>(), 0.0);
  EXPECT_GT(c["energy_final"].get<double>(), 0.0);
  EXPECT_EQ(c["energy_relative_change"].get<double>(), 1.0);  // (E - 0) / E
  EXPECT_EQ(c["energy_change_relative_to"], "final");
  EXPECT_EQ(c["momentum_change_relative_to"], "final");
  // FD: the same, though its driven node carries energy from t = 0 (the change was relative
  // to that node's energy alone and read 3524; a sweep of unseen scenes, 2026-12-18).
  r = fctlab("run '" + scene.string() + "' --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  c = nlohmann::json::parse(slurp(out / "summary.json"))["conservation"];
  EXPECT_GT(c["energy_initial"].get<double>(), 0.0);
  EXPECT_EQ(c["energy_change_relative_to"], "final");
  EXPECT_LE(c["energy_relative_change"].get<double>(), 1.0);
  EXPECT_EQ(c["momentum_change_relative_to"], "final");
  const auto flyer = write_file("flyer_moving.yaml", kSmall);
  r = fctlab("run '" + flyer.string() + "' --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  c = nlohmann::json::parse(slurp(out / "summary.json"))["conservation"];
  EXPECT_EQ(c["energy_change_relative_to"], "initial");
  EXPECT_LT(std::abs(c["energy_relative_change"].get<double>()), 1e-2);  // (1.4e-3 measured)
  // A head-on impact of equal bodies has total momentum 0: the change is relative to the sum of
  // the bodies' momenta (it was relative to the round-off total and read 1 on FD and 720 on
  // SPH, though both conserve momentum to round-off; outside sweep 7).
  std::string headon = kSmall;
  headon.replace(headon.find("velocity: 50}"), 13, "velocity: 25}");
  const std::string target = "to: 0.10}";
  headon.replace(headon.find(target), target.size(), "to: 0.02, velocity: -25}");
  const auto headon_file = write_file("headon.yaml", headon);
  for (const char* d : {"fd", "sph"}) {
    r = fctlab("run '" + headon_file.string() + "' --quiet --set method.discretisation=" + d +
               " --out '" + out.string() + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    c = nlohmann::json::parse(slurp(out / "summary.json"))["conservation"];
    EXPECT_EQ(c["momentum_change_relative_to"], "bodies") << d;
    EXPECT_LT(std::abs(c["momentum_relative_change"].get<double>()), 1e-12) << d;
  }
}

// A completed run whose total energy rose by more than 1 % where no boundary does work says
// so (summary.json warnings and stdout); status 0 stays (a sweep of unseen scenes,
// 2026-12-18: ssprk2 + viscosity on SPH ended with status 0 at +10 % of its energy).
TEST(Cli, EnergyGainedWithoutBoundaryWorkIsWarned) {
  const std::string soft = R"(scene: soft
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  foam:  {model: linear_elastic, density: 300, bulk_modulus: 0.2e9, shear_modulus: 0.1e9}
bodies:
  - {name: flyer,  material: steel, from: -0.02, to: -0.002, velocity: 10}
  - {name: layer,  material: foam,  from: -0.002, to: 0.0}
  - {name: target, material: steel, from: 0.0,    to: 0.04}
interfaces: bonded
output: {times: [10e-6]}
method: {discretisation: sph, spacing: 5e-4, stabilisation: viscosity, integrator: {name: ssprk2}}
)";
  const auto scene = write_file("soft_gain.yaml", soft);
  const fs::path out = scratch("energy_gain");
  const auto run = [&](const std::string& sets) {
    Result r = fctlab("run '" + scene.string() + "' " + sets + " --out '" + out.string() + "'");
    EXPECT_EQ(r.status, 0) << r.err;
    return std::pair{r, nlohmann::json::parse(slurp(out / "summary.json"))};
  };
  const auto warned = [](const nlohmann::json& j) {
    for (const auto& w : j["warnings"])
      if (w.get<std::string>().find("total energy rose by") != std::string::npos) return true;
    return false;
  };
  auto [r, j] = run("");
  EXPECT_GT(j["conservation"]["energy_relative_change"].get<double>(), 0.05);  // (+10.5 %)
  EXPECT_TRUE(warned(j)) << j["warnings"].dump();
  EXPECT_NE(r.out.find("fctlab: warning:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("integrator ssprk2 at cfl 0.5"), std::string::npos) << r.out;
  // The same scene under the leapfrog loses energy to the viscosity: no warning.
  std::tie(r, j) = run("--set method.integrator.name=leapfrog");
  EXPECT_LT(j["conservation"]["energy_relative_change"].get<double>(), 0.0);
  EXPECT_FALSE(warned(j)) << j["warnings"].dump();
  // A driven end does work: the energy it brings in is not a gain of the method.
  std::tie(r, j) = run("--set method.integrator.name=leapfrog --set 'boundaries.right={velocity: -5}'");
  EXPECT_GT(j["conservation"]["energy_relative_change"].get<double>(), 0.01);
  EXPECT_FALSE(warned(j)) << j["warnings"].dump();
  // Beyond that work, it is (against the exact solution's energy, which counts it): pure,
  // uncorrected SPH on a bar driven from rest ends 2.4 % above it (outside sweep 6), FD 1.4 %
  // below (dissipation).
  const auto driven_file = write_file("driven_energy.yaml", kDrivenBar);
  const auto above_exact = [](const nlohmann::json& summary) {
    for (const auto& w : summary["warnings"])
      if (w.get<std::string>().find("above the exact solution's") != std::string::npos)
        return true;
    return false;
  };
  for (const char* d : {"sph", "fd"}) {
    Result rd = fctlab("run '" + driven_file.string() + "' --set method.discretisation=" + d +
                       " --out '" + out.string() + "'");
    ASSERT_EQ(rd.status, 0) << rd.err;
    const auto jd = nlohmann::json::parse(slurp(out / "summary.json"));
    const auto& c = jd["conservation"];
    const double gain = c["energy_final"].get<double>() / c["exact_energy_final"].get<double>() - 1;
    EXPECT_EQ(above_exact(jd), gain > 0.01) << d << " " << gain << " " << jd["warnings"].dump();
    EXPECT_EQ(above_exact(jd), std::string(d) == "sph") << d << " " << gain;
  }
}

// A completed run whose final momentum is more than 1 % of the bodies' momenta off the exact
// solution's says so (outside sweep 7: pure SPH on a bonded steel | PMMA | copper stack lost
// 30 % of its momentum with status 0 and no warning, its energy falling); the paper's flyer,
// whose SPH difference form is off by 2e-4, and a stabilised run of the stack are not warned.
TEST(Cli, MomentumLostByTheSchemeIsWarned) {
  const std::string stack = R"(scene: stack
materials:
  steel:  {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  copper: {model: linear_elastic, density: 8930, bulk_modulus: 137e9, shear_modulus: 46e9}
  pmma:   {model: linear_elastic, density: 1190, bulk_modulus: 5.1e9, shear_modulus: 1.7e9}
bodies:
  - {name: striker, material: steel,  from: -0.0155, to: -0.0055, velocity: 100}
  - {name: layer,   material: pmma,   from: -0.0055, to: -0.0005}
  - {name: anvil,   material: copper, from: -0.0005, to: 0.02}
interfaces: bonded
end_time: 40e-6
output: {times: [40e-6]}
method: {discretisation: sph, spacing: 2e-4, stabilisation: none}
)";
  const auto scene = write_file("stack_momentum.yaml", stack);
  const fs::path out = scratch("momentum_lost");
  const auto run = [&](const std::string& path, const std::string& sets) {
    Result r = fctlab("run '" + path + "' " + sets + " --out '" + out.string() + "'");
    EXPECT_EQ(r.status, 0) << r.err;
    return std::pair{r, nlohmann::json::parse(slurp(out / "summary.json"))};
  };
  const auto warned = [](const nlohmann::json& j) {
    for (const auto& w : j["warnings"])
      if (w.get<std::string>().find("total momentum ends") != std::string::npos) return true;
    return false;
  };
  auto [r, j] = run(scene.string(), "");
  const auto& c = j["conservation"];
  EXPECT_LT(c["momentum_final"].get<double>(), 0.9 * c["exact_momentum_final"].get<double>());
  EXPECT_TRUE(warned(j)) << j["warnings"].dump();
  EXPECT_NE(r.out.find("fctlab: warning:"), std::string::npos) << r.out;
  std::tie(r, j) = run(scene.string(), "--set method.stabilisation=fct");
  EXPECT_FALSE(warned(j)) << j["warnings"].dump();
  const auto flyer = write_file("flyer_momentum.yaml", kSmall);
  std::tie(r, j) = run(flyer.string(), "--set method.discretisation=sph");
  EXPECT_FALSE(warned(j)) << j["warnings"].dump();
  // Held ends change the momentum: a bar driven at 10 m/s against a fixed end ends 7 % below
  // the exact momentum on uncorrected SPH (its waves run 2 % fast), which is the waves'
  // timing, not conservation: not warned.
  const auto driven_file = write_file("driven_momentum.yaml", kDrivenBar);
  std::tie(r, j) = run(driven_file.string(), "--set method.stabilisation=fct");
  EXPECT_LT(j["conservation"]["momentum_final"].get<double>(),
            0.97 * j["conservation"]["exact_momentum_final"].get<double>());
  EXPECT_FALSE(warned(j)) << j["warnings"].dump();
}

// Under nohup (SIGHUP ignored by the caller) a hang-up does not stop the run.
TEST(Cli, IgnoredHangUpStaysIgnored) {
  std::string long_scene = kSmall;
  long_scene.replace(long_scene.find("spacing: 1e-3"), 13, "spacing: 2e-6");
  long_scene.replace(long_scene.find("times: [10e-6, 28e-6]"), 21, "times: [1e-7, 28e-6]");
  const auto scene = write_file("long_nohup.yaml", long_scene);
  const fs::path out = scratch("nohup");
  const std::string cmd = std::string("trap '' HUP; exec '") + FCTLAB_EXE + "' run '" +
                          scene.string() + "' --quiet --out '" + out.string() + "' 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  for (int i = 0; i < 600 && !fs::exists(out / "profiles.csv"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(out / "profiles.csv"));
  std::system(("pkill -HUP -f '" + out.string() + "'").c_str());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_FALSE(fs::exists(out / "summary.json")) << "the hang-up ended the run";
  std::system(("pkill -TERM -f '" + out.string() + "'").c_str());
  const int raw = pclose(p);
  EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw), 1);
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["status"], "interrupted");
}

// A reader of the run's stdout that goes away (`| head`, a closed log pipe) must not kill the
// run: its files are written and the summary says it completed.
TEST(Cli, ClosedStdoutDoesNotKillTheRun) {
  const auto scene = write_file("small.yaml", kSmall);
  const fs::path out = scratch("closed_stdout");
  const std::string cmd = std::string("'") + FCTLAB_EXE + "' run '" + scene.string() +
                          "' --progress-every 0 --out '" + out.string() +
                          "' 2>/dev/null | head -c 1 >/dev/null";
  std::system(cmd.c_str());
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["status"], "completed");
  EXPECT_TRUE(fs::exists(out / "profiles.csv"));
}

TEST(Cli, FailedRunLeavesNoFilesOfAnEarlierRunInItsFolder) {
  // A completed run, then a failing one into the same folder: what the folder holds must all
  // be the second run's (its profiles, if any, at times it reached), not the first's.
  const auto scene = write_file("reuse.yaml", kSmall);
  const fs::path out = scratch("reuse");
  ASSERT_EQ(fctlab("run '" + scene.string() + "' --quiet --out '" + out.string() + "'").status, 0);
  ASSERT_TRUE(fs::exists(out / "profiles.csv"));
  const Result r = fctlab("run '" + scene.string() + "' --quiet --set method.integrator.cfl=1.2 --out '" +
                          out.string() + "'");
  ASSERT_EQ(r.status, 3) << r.err;
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  const double reached = j["reached_time"].get<double>();
  for (const char* f : {"profiles.csv", "exact.csv"}) {
    if (!fs::exists(out / f)) continue;
    std::istringstream in(slurp(out / f));
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) EXPECT_LE(std::stod(line.substr(0, line.find(','))), reached) << f;
  }
}

TEST(Cli, UncreatableOutputFolderIsNamed) {
  const auto scene = write_file("small.yaml", kSmall);
  const Result r = fctlab("run '" + scene.string() + "' --quiet --out /proc/fctlab_no_such_dir");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/proc/fctlab_no_such_dir"), std::string::npos) << r.err;
}

TEST(Cli, DrivenEndRunsPassTheEnergyMinimaOfTheExactSolution) {
  // A bar free at its left end and pulled at 80 m/s at its right one: the exact solution is at
  // rest and unstressed again at 4 transits (23.4 us here), its energy zero, where every
  // numerical solution holds some. The instability test compares with the largest exact
  // energy so far, so these stable runs complete (they stopped with status 3 when it compared
  // with the exact energy at t).
  const auto scene = write_file("driven.yaml", R"(scene: driven
materials:
  m: {model: linear_elastic, density: 7500, bulk_modulus: 5.5e9, shear_modulus: 0}
bodies:
  - {name: bar, material: m, from: 0.0, to: 0.005}
boundaries: {left: free, right: {velocity: 80}}
end_time: 30e-6
method: {spacing: 1e-4}
)");
  for (const std::string d : {"fv", "fd", "sph"}) {
    SCOPED_TRACE(d);
    const fs::path out = scratch("driven_" + d);
    const Result r = fctlab("run '" + scene.string() + "' --quiet --set method.discretisation=" +
                            d + " --out '" + out.string() + "'");
    EXPECT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
    EXPECT_EQ(j["status"], "completed");
  }
}

TEST(Cli, UnstableRunStopsWithStatus3AndNamesWhereItFailed) {
  // Courant 1.2 is beyond the staggered leapfrog's stability limit of 1 (von Neumann).
  const auto scene = write_file("unstable.yaml", kSmall);
  const fs::path out = scratch("unstable");
  const Result r = fctlab("run '" + scene.string() + "' --quiet --set method.integrator.cfl=1.2 --out '" +
                          out.string() + "'");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("step"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("velocity"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("index"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at cfl 1.2"), std::string::npos) << r.err;  // and what to change
  EXPECT_NE(r.err.find("method.integrator.cfl"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["status"], "failed");
  EXPECT_LT(j["reached_time"].get<double>(), 28e-6);
}

// The energy test runs every 16 steps, and at every stop of the run loop (each output time,
// the end): FD under forward Euler (unstable at any Courant number) is at 8.1 times the exact
// energy after 15 steps, and a run of 15 steps had ended "completed" (outside sweep 8), where
// one of 16 was status 3.
TEST(Cli, ABlowUpInTheStepsAfterTheLastEnergyTestIsStatus3) {
  const double c = std::sqrt((222.5e9 + 4.0 / 3.0 * 85.3e9) / 7800);  // m/s
  const double dt = 0.5 * 5e-4 / c;                                    // s, cfl 0.5
  std::ostringstream end;
  end.precision(17);
  end << 15 * dt;
  const auto scene = write_file("blowup_15.yaml", R"(scene: blowup_15
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: flyer,  material: steel, from: -0.01, to: 0.0, velocity: 50}
  - {name: target, material: steel, from: 0.0,   to: 0.03}
interfaces: separable
end_time: )" + end.str() + R"(
method:
  discretisation: fd
  spacing: 5e-4
  integrator: {name: forward_euler, cfl: 0.5}
)");
  const fs::path out = scratch("blowup_15");
  const Result r = fctlab("run '" + scene.string() + "' --quiet --out '" + out.string() + "'");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("instability detected"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("step 15"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["status"], "failed");
}

// A blow-up confined to a very light body (a gas layer on steel, unstable Heun-Euler) carries
// too little energy for the energy test; its velocities leave the exact range by 1600 times
// the scene's velocity scale, and the output-time check stops it (found by fuzzing: status 0).
TEST(Cli, InstabilityInALightBodyIsCaughtAtTheOutputTime) {
  const auto scene = write_file("light_gas.yaml", R"(scene: light_gas
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  light: {model: linear_elastic, density: 0.01, bulk_modulus: 1.0e9, shear_modulus: 1.0e8}
bodies:
  - {name: heavy, material: steel, from: -0.01, to: 0.0, velocity: 1.0}
  - {name: gas, material: light, from: 0.0, to: 0.01, velocity: 1.0}
interfaces: bonded
boundaries: {right: fixed}
output: {times: [1.9e-6]}
method:
  discretisation: fd
  spacing: 1e-4
  integrator: {name: ARKODE_HEUN_EULER_2_1_2, cfl: 0.1}
)");
  const fs::path out = scratch("light_gas");
  const Result r = fctlab("run '" + scene.string() + "' --quiet --out '" + out.string() + "'");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("instability detected at output time"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("velocity leaves the exact range"), std::string::npos) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(out / "summary.json"))["status"], "failed");
  // The same scene with a stable integrator passes the check.
  const Result ok = fctlab("run '" + scene.string() +
                           "' --quiet --set method.integrator.name=leapfrog --set "
                           "method.integrator.cfl=0.5 --out '" + out.string() + "'");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

// A run's memory does not grow with its output: profiles.csv's rows go to a spool file as each
// output time is done (core/output.hpp). They had been held in memory for the whole run, 133
// bytes per row, so that 1e5 FD cells at 100 output times took 2.7 GB and at 1000 more than
// the machine (an outside sweep, 2026-12-18). Peak resident memory (getrusage of the child)
// of one output time against 100 of them, 24,000 profile rows each (38 against 326 MB before).
TEST(Cli, MemoryDoesNotGrowWithTheNumberOfOutputTimes) {
  const auto peak_kb = [](const std::string& name, int outputs, long& rows) {
    std::string scene = kSmall;
    scene.replace(scene.find("spacing: 1e-3"), 13, "spacing: 1e-5");  // 12,000 FD cells
    std::string times;
    for (int k = 1; k <= outputs; ++k) times += (k > 1 ? ", " : "") + fmt_time(2e-8 * k / outputs);
    scene.replace(scene.find("times: [10e-6, 28e-6]"), 21, "times: [" + times + "]");
    scene += "end_time: 2e-8\n";
    const auto file = write_file(name + ".yaml", scene);
    const fs::path out = scratch(name);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl(FCTLAB_EXE, FCTLAB_EXE, "run", file.c_str(), "--quiet", "--out", out.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    int status = 0;
    struct rusage usage {};
    EXPECT_EQ(::wait4(pid, &status, 0, &usage), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << name;
    const std::string prof = slurp(out / "profiles.csv");
    rows = static_cast<long>(std::count(prof.begin(), prof.end(), '\n')) - 1;
    fs::remove_all(out);
    return usage.ru_maxrss;  // kB
  };
  long rows_one = 0, rows_many = 0;
  const long one = peak_kb("one_output", 1, rows_one);
  const long many = peak_kb("many_outputs", 100, rows_many);
  EXPECT_EQ(rows_many, 100 * rows_one);  // every output time's rows written
  EXPECT_GT(rows_one, 20000);
  EXPECT_LT(many, one + 50 * 1024) << one << " kB for one output time, " << many << " for 100";
}

// The memory guard counts what a run takes per point, measured (core/scene.hpp): 768 bytes
// for an explicit run, 2048 for an implicit one (Newton-Krylov vectors), and more for SPH at a
// larger h/dx (neighbour pairs). It had counted 512 for every run, while explicit ones took up
// to 780 and implicit ones 1530 (an outside sweep, 2026-12-18): scenes that could not fit
// passed `check`. Point counts between the explicit and the implicit bound are refused for an
// implicit integrator only, and for SPH at h/dx = 4 (1664 bytes).
TEST(Cli, TheMemoryGuardCountsWhatTheMethodTakesPerPoint) {
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) *
                        static_cast<double>(::sysconf(_SC_PAGE_SIZE));  // bytes
  const auto scene = write_file("guard.yaml", kSmall);
  const std::string spacing = fmt_time(0.12 / (memory / 1500));  // 1500 bytes per point fit
  const Result implicit = fctlab("check '" + scene.string() + "' --set method.spacing=" + spacing +
                                 " --set method.integrator.name=ARKODE_SDIRK_2_1_2"
                                 " --set interfaces=bonded");
  EXPECT_EQ(implicit.status, 2) << implicit.err;
  EXPECT_NE(implicit.err.find("method.spacing"), std::string::npos) << implicit.err;
  EXPECT_NE(implicit.err.find("at 2048 bytes each, the peak per point of an implicit run"),
            std::string::npos) << implicit.err;
  const Result sph = fctlab("check '" + scene.string() + "' --set method.spacing=" + spacing +
                            " --set method.discretisation=sph --set method.sph.h_over_dx=4");
  EXPECT_EQ(sph.status, 2) << sph.err;
  EXPECT_NE(sph.err.find("of an SPH run at h_over_dx 4"), std::string::npos) << sph.err;
  // Beyond the explicit bound every method is refused, before anything is allocated.
  const Result fd = fctlab("check '" + scene.string() + "' --set method.spacing=" +
                           fmt_time(0.12 / (memory / 700)));
  EXPECT_EQ(fd.status, 2) << fd.err;
  EXPECT_NE(fd.err.find("at 768 bytes each, the peak per point of an explicit run"),
            std::string::npos) << fd.err;
}
