// The work-precision study (studies/work_precision.hpp) end to end: its quick variant
// (studies/work_precision_quick.yaml), run smaller still (3 spacings instead of 4), writes
// work_precision.csv with the columns of issue 5, convergence.csv, the Markdown report and the
// plots; its invariants hold: errors fall with spacing for the FCT methods (FD, FV, and SPH
// with gradient correction, which has no wave-speed error), every completed row is timed by
// at least 3 repeats; a method name that no combination accepts is status 2.
#include <gtest/gtest.h>

#include "study_files.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using namespace fctlab::testing;

std::vector<std::string> header_of(const fs::path& p) {
  std::vector<std::string> head;
  read_csv(p, &head);
  return head;
}

const std::string kStudy = std::string(FCTLAB_SOURCE_DIR) + "/studies/work_precision_quick.yaml";

class WorkPrecision : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = new fs::path(fs::temp_directory_path() / ("fctlab_test_wp_" + std::to_string(::getpid())));
    status_ = run("study '" + kStudy + "' --quiet --out '" + out_->string() +
                  "' --study-set 'spacings={coarsest: 1e-3, count: 3, ratio: 2}'"
                  " --study-set timing.min_seconds=0 >/dev/null");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*out_);
    delete out_;
  }
  static fs::path* out_;
  static int status_;
};
fs::path* WorkPrecision::out_ = nullptr;
int WorkPrecision::status_ = -1;

}  // namespace

TEST_F(WorkPrecision, RunsAndWritesTheColumnsOfTheIssue) {
  ASSERT_EQ(status_, 0);
  const auto head = header_of(*out_ / "work_precision.csv");
  const std::set<std::string> have(head.begin(), head.end());
  for (const char* col : {"discretisation", "stabilisation", "limiter", "integrator", "spacing",
                          "wall_seconds", "rhs_evals", "L1", "L2", "Linf", "overshoot", "stress_L1",
                          "stress_L2", "stress_Linf", "front_width", "steps", "repeats", "status"})
    EXPECT_TRUE(have.count(col)) << col;
  // 5 stabilisations x 3 (fd, sph, sph_gc) + 3 FV schemes = 18 methods, x 3 spacings.
  const auto rows = read_csv(*out_ / "work_precision.csv");
  EXPECT_EQ(rows.size(), 54u);
  for (const auto& r : rows) {
    EXPECT_EQ(r.at("status"), "completed") << r.at("method") << " " << r.at("spacing");
    EXPECT_GT(std::stod(r.at("wall_seconds")), 0.0) << r.at("method");
    EXPECT_GE(std::stoi(r.at("repeats")), 3) << r.at("method");
    EXPECT_GT(std::stol(r.at("rhs_evals")), 0) << r.at("method");
  }
  EXPECT_TRUE(fs::exists(*out_ / "convergence.csv"));
  std::ifstream md(*out_ / "work_precision.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("Fastest method for each error level"), std::string::npos);
  EXPECT_NE(text.str().find("choosing between FD and SPH"), std::string::npos);
  if (have_matplotlib()) {
    for (const char* png : {"work_precision_flyer.png", "convergence_flyer.png"})
      EXPECT_GT(fs::file_size(*out_ / png), 10000u) << png;
  }
}

TEST_F(WorkPrecision, ErrorsFallWithSpacingForFctMethods) {
  ASSERT_EQ(status_, 0);
  std::map<std::string, std::vector<std::pair<double, double>>> by;  // method -> (h, L1)
  for (const auto& r : read_csv(*out_ / "work_precision.csv")) {
    if (r.at("stabilisation").find("fct") == std::string::npos) continue;
    by[r.at("method")].push_back({std::stod(r.at("spacing")), std::stod(r.at("L1"))});
  }
  ASSERT_GE(by.size(), 10u);  // 3 limiters x (fd, sph, sph_gc) + FV Zalesak
  for (auto& [method, pts] : by) {
    std::sort(pts.begin(), pts.end(), [](auto& a, auto& b) { return a.first > b.first; });
    ASSERT_EQ(pts.size(), 3u) << method;
    // Plain SPH (h = 1.2 dx, no gradient correction) runs 2.2 % fast: its error stalls near
    // 3.5 % of the impact speed (a finding of the study), so only finest < coarsest is asked.
    const bool stalls = method.rfind("sph/", 0) == 0;
    if (stalls) {
      EXPECT_LT(pts.back().second, pts.front().second) << method;
      continue;
    }
    for (std::size_t k = 1; k < pts.size(); ++k) {
      EXPECT_LT(pts[k].second, 0.9 * pts[k - 1].second)
          << method << ": L1 at h = " << pts[k].first << " vs h = " << pts[k - 1].first;
    }
  }
}

TEST_F(WorkPrecision, ConvergenceRatesAreInTheExpectedBand) {
  ASSERT_EQ(status_, 0);
  // The front is a linear discontinuity: L1 converges at about p/(p+1), not at the formal order.
  for (const auto& r : read_csv(*out_ / "convergence.csv")) {
    if (r.at("rate").empty()) continue;
    const std::string m = r.at("method");
    if (m.rfind("fd/fct", 0) == 0 || m.rfind("fv/", 0) == 0 || m.rfind("sph_gc/fct/widened", 0) == 0) {
      EXPECT_GT(std::stod(r.at("rate")), 0.3) << m << " h = " << r.at("spacing");
      EXPECT_LT(std::stod(r.at("rate")), 1.2) << m << " h = " << r.at("spacing");
    }
  }
}

// The report's verdict matches its numbers: on a copper flyer on aluminium at one spacing, SPH
// with gradient correction and widened FCT (velocity L1 2.9 %) is more accurate than every FD
// run (4.7 %) with no error level between them; the report had still said that the meshed
// schemes reach accuracies SPH does not (outside sweep 9).
TEST(WorkPrecisionReport, TheVerdictFollowsEachFamilysBestError) {
  const fs::path dir = fs::temp_directory_path() / ("fctlab_test_wp_verdict_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "cu_al.yaml") << R"(scene: cu_al
materials:
  copper: {model: linear_elastic, density: 8930, bulk_modulus: 137e9, shear_modulus: 48e9}
  alu: {model: linear_elastic, density: 2700, bulk_modulus: 76e9, shear_modulus: 26e9}
bodies:
  - {name: flyer, material: copper, from: -0.013, to: 0.0, velocity: 120}
  - {name: target, material: alu, from: 0.0, to: 0.047}
interfaces: separable
end_time: 12e-6
output: {times: [5e-6, 12e-6]}
method: {discretisation: fd, spacing: 5e-4, integrator: {name: leapfrog, cfl: 0.5}}
)";
  std::ofstream(dir / "wp.yaml") << R"(study: verdict
kind: work_precision
scenes: [{label: cu_al, file: cu_al.yaml}]
grid:
  discretisations:
    - fd
    - {label: sph_gc, set: [method.discretisation=sph, method.sph.gradient_correction=true]}
  stabilisations: [none, fct/widened]
  integrators: [leapfrog]
spacings: [5e-4]
timing: {min_repeats: 1, max_repeats: 1, min_seconds: 0}
)";
  ASSERT_EQ(run("study '" + (dir / "wp.yaml").string() + "' --quiet --out '" + (dir / "out").string() +
                "' >/dev/null 2>&1"),
            0);
  double best_meshed = 1e300, best_sph = 1e300;
  for (const auto& r : read_csv(dir / "out" / "work_precision.csv")) {
    if (r.at("status") != "completed") continue;
    double& best = r.at("discretisation") == "sph" ? best_sph : best_meshed;
    best = std::min(best, std::stod(r.at("L1_rel")));
  }
  ASSERT_LT(best_sph, best_meshed);  // the case this test is about
  std::ifstream in(dir / "out" / "work_precision.md");
  const std::string md(std::istreambuf_iterator<char>(in), {});
  EXPECT_EQ(md.find("reaches accuracies that SPH does not"), std::string::npos) << md;
  EXPECT_EQ(md.find("should take a meshed scheme"), std::string::npos) << md;
  EXPECT_NE(md.find("SPH's most accurate run"), std::string::npos) << md;
  fs::remove_all(dir);
}

TEST(WorkPrecisionInput, AnIntegratorNoCombinationAcceptsIsStatus2) {
  const fs::path out = fs::temp_directory_path() / ("fctlab_test_wp_bad_" + std::to_string(::getpid()));
  EXPECT_EQ(run("study '" + kStudy + "' --quiet --out '" + out.string() +
                "' --study-set 'grid.integrators=[no_such_integrator]' 2>/dev/null"),
            2);
  EXPECT_EQ(run("study '" + kStudy + "' --quiet --out '" + out.string() +
                "' --study-set 'spacings=[1]' 2>/dev/null"),
            2);  // fewer than 4 points in the flyer
  fs::remove_all(out);
}
