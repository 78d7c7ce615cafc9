// The benchmark study (studies/bench/run_bench_study.py, issue 6) end to end, in its --quick
// form (one repetition of 0.05 s per benchmark, two alternating rounds per ratio pair, the
// interleaved ARKODE pair once, not three times): it runs fctlab_bench, writes RESULTS.md with every table the
// issue asks for and the JSON of the run with the machine and the alternating rounds,
// regenerates the same tables from that JSON, and refuses a JSON file that does not exist.
// Nothing here asserts a timing.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>

#include "study_files.hpp"

namespace fs = std::filesystem;

namespace {

/// Runs the study script with /usr/bin/python3 (the interpreter the README names; it has
/// matplotlib on a machine set up by .ci/setup); its exit status.
int study(const std::string& args, const fs::path& log) {
  const std::string cmd = "/usr/bin/python3 '" + std::string(FCTLAB_SOURCE_DIR) +
                          "/studies/bench/run_bench_study.py' " + args + " >'" + log.string() +
                          "' 2>&1";
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The "## Machine" section of a RESULTS.md.
std::string machine_section(const std::string& results) {
  const auto a = results.find("## Machine");
  const auto b = results.find("- date:", a);
  return a == std::string::npos || b == std::string::npos ? "" : results.substr(a, b - a);
}

}  // namespace

TEST(BenchStudy, QuickRunWritesEveryTableAndTheJsonRegeneratesThem) {
  if (!fctlab::testing::have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 has no matplotlib";
  const fs::path out = fs::temp_directory_path() / ("fctlab_bench_study_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);  // out / "again" not: the script makes its --out directory
  ASSERT_EQ(study("--bench '" + std::string(FCTLAB_BENCH) + "' --quick --out '" + out.string() + "'",
                  out / "log"),
            0)
      << slurp(out / "log");
  const std::string results = slurp(out / "RESULTS.md");
  for (const char* part :
       {"## Bandwidth reference", "## Kernels: bytes per item", "## Zalesak's limiter: the floor",
        "## Cost per point per step", "## Memory per point", "## Targets of issue 6",
        "| FctStep within 2x", "| FctStepWidened within 2x", "| FctStepZalesak within 2x",
        "| ZalesakStep within 2x", "| FctStep | 24 | 1e+07 |", "| SPH rhs within 3x",
        "in alternating rounds", "% interleaved, median of 1 runs", "(the target's N)",
        "## How to rerun"}) {
    EXPECT_NE(results.find(part), std::string::npos) << part;
  }
  EXPECT_GT(fs::file_size(out / "figures" / "scaling.png"), 10000u);

  const auto doc = nlohmann::json::parse(slurp(out / "bench_last.json"));
  ASSERT_TRUE(doc.contains("machine"));
  EXPECT_TRUE(doc["machine"].contains("family"));
  EXPECT_TRUE(doc["machine"].contains("fct_isa"));
  ASSERT_TRUE(doc.contains("paired"));
  for (const auto& [pair, a, b] : {std::tuple{"sph_over_fd", "BM_FdRhs", "BM_SphRhs"},
                                   std::tuple{"arkode_over_builtin", "BM_StepBuiltinSsprk3",
                                              "BM_StepSundialsSsprk3"}}) {
    for (const char* n : {"1000", "10000", "100000", "1000000"}) {
      ASSERT_TRUE(doc["paired"][pair].contains(n)) << pair << " " << n;
      EXPECT_EQ(doc["paired"][pair][n][a].size(), 2u) << pair << " " << n;
      EXPECT_EQ(doc["paired"][pair][n][b].size(), 2u) << pair << " " << n;
    }
  }

  // The ARKODE pair interleaved in one process: every N, 40 block pairs, quartiles in order.
  ASSERT_TRUE(doc.contains("interleaved"));
  ASSERT_EQ(doc["interleaved"].size(), 4u);
  for (const auto& b : doc["interleaved"]) {
    EXPECT_EQ(b["pairs"].get<double>(), 40.0) << b["name"];
    EXPECT_GT(b["builtin_ns_per_point"].get<double>(), 0.0) << b["name"];
    EXPECT_GT(b["sundials_ns_per_point"].get<double>(), 0.0) << b["name"];
    EXPECT_LE(b["ratio_q25"].get<double>(), b["ratio_median"].get<double>()) << b["name"];
    EXPECT_LE(b["ratio_median"].get<double>(), b["ratio_q75"].get<double>()) << b["name"];
  }

  // The same tables from the saved run, naming the machine that ran it.
  ASSERT_EQ(study("--json '" + (out / "bench_last.json").string() + "' --out '" +
                      (out / "again").string() + "'",
                  out / "log2"),
            0)
      << slurp(out / "log2");
  const std::string again = slurp(out / "again" / "RESULTS.md");
  EXPECT_FALSE(machine_section(results).empty());
  EXPECT_EQ(machine_section(again), machine_section(results));
  EXPECT_NE(again.find("| FctStepZalesak within 2x"), std::string::npos);

  EXPECT_NE(study("--json '" + (out / "nosuch.json").string() + "' --out '" + out.string() + "'",
                  out / "log3"),
            0);
  fs::remove_all(out);
}
