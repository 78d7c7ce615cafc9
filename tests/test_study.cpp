// The study runner (studies/study) end to end: the paper comparison run small (coarse spacing)
// writes one table row per run, output time and field, the Markdown table and the figures,
// and its invariants hold (FCT removes most of pure SPH's overshoot). A bad study file is
// status 2.
#include <gtest/gtest.h>

#include "study_files.hpp"
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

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
