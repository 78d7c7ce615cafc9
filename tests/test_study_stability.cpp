// The stability study (studies/stability.hpp) end to end: its quick variant
// (studies/stability_quick.yaml) writes stability.csv with the columns of issue 5 and the
// report; its invariants hold: a known-unstable Courant number (leapfrog FD at 1.2) is reported
// unstable with the run loop's message (time, step, field, index) and a known-stable one (0.5)
// stable; the bisection finds leapfrog FD's limit of 1 (the staggered scheme is exact there);
// relative errors of the linear schemes do not depend on the impact speed; disordered SPH
// particles (method.sph.jitter) run in every fraction of the sweep; a spacing beyond the
// memory guard is rejected as bad input.
#include <gtest/gtest.h>

#include "study_files.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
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

const std::string kStudy = std::string(FCTLAB_SOURCE_DIR) + "/studies/stability_quick.yaml";

class Stability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = new fs::path(fs::temp_directory_path() / ("fctlab_test_stab_" + std::to_string(::getpid())));
    status_ = run("study '" + kStudy + "' --quiet --out '" + out_->string() + "' >/dev/null");
    if (status_ == 0) rows_ = new std::vector<Row>(read_csv(*out_ / "stability.csv", &header_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*out_);
    delete out_;
    delete rows_;
  }
  static std::vector<const Row*> select(const std::string& c, const std::string& method) {
    std::vector<const Row*> v;
    for (const auto& r : *rows_)
      if (r.at("case") == c && r.at("method") == method) v.push_back(&r);
    return v;
  }
  static fs::path* out_;
  static int status_;
  static std::vector<Row>* rows_;
  static std::vector<std::string> header_;
};
fs::path* Stability::out_ = nullptr;
int Stability::status_ = -1;
std::vector<Row>* Stability::rows_ = nullptr;
std::vector<std::string> Stability::header_;

}  // namespace

TEST_F(Stability, RunsAndWritesTheColumnsOfTheIssue) {
  ASSERT_EQ(status_, 0);
  const std::set<std::string> have(header_.begin(), header_.end());
  for (const char* col : {"case", "discretisation", "stabilisation", "integrator", "max_stable_cfl",
                          "outcome", "min_unstable_cfl", "energy_rel_change", "message"})
    EXPECT_TRUE(have.count(col)) << col;
  EXPECT_TRUE(fs::exists(*out_ / "stability.md"));
  if (have_matplotlib()) {
    EXPECT_GT(fs::file_size(*out_ / "stability.png"), 10000u);
    EXPECT_GT(fs::file_size(*out_ / "stability_speed_decades.png"), 10000u);
  }
}

TEST_F(Stability, KnownUnstableCourantNumberIsUnstableAndKnownStableIsStable) {
  ASSERT_EQ(status_, 0);
  const auto rows = select("known", "fd/none/leapfrog");
  ASSERT_EQ(rows.size(), 2u);
  std::map<double, const Row*> by_cfl;
  for (const Row* r : rows) by_cfl[std::stod(r->at("cfl"))] = r;
  ASSERT_TRUE(by_cfl.count(0.5) && by_cfl.count(1.2));
  EXPECT_EQ(by_cfl[0.5]->at("outcome"), "stable");
  EXPECT_EQ(by_cfl[1.2]->at("outcome"), "unstable");
  // The run stopped at once with the run loop's message: time, step, field, index.
  const std::string& msg = by_cfl[1.2]->at("message");
  EXPECT_NE(msg.find("instability detected at t = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("step"), std::string::npos) << msg;
  EXPECT_NE(msg.find("velocity"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at index"), std::string::npos) << msg;
}

TEST_F(Stability, BisectionFindsTheLeapfrogLimitOfOne) {
  ASSERT_EQ(status_, 0);
  const auto rows = select("flyer", "fd/none/leapfrog");
  ASSERT_EQ(rows.size(), 1u);
  const Row& r = *rows.front();
  EXPECT_EQ(r.at("outcome"), "bracketed");
  const double lo = std::stod(r.at("max_stable_cfl")), hi = std::stod(r.at("min_unstable_cfl"));
  EXPECT_GE(lo, 0.95);
  EXPECT_LE(lo, 1.05);
  EXPECT_GT(hi, lo);
  EXPECT_LE(hi - lo, 0.05 * lo + 1e-12);  // the quick variant's tolerance
  // Every bisected method has a bracket or a stated reason.
  for (const auto& row : *rows_) {
    if (row.at("mode") != "bisect") continue;
    const std::string& o = row.at("outcome");
    EXPECT_TRUE(o == "bracketed" || o == "stable_at_max" || o == "unstable_at_min")
        << row.at("case") << " " << row.at("method") << ": " << o;
    if (o == "bracketed") {
      EXPECT_LT(std::stod(row.at("max_stable_cfl")), std::stod(row.at("min_unstable_cfl")));
      EXPECT_FALSE(row.at("message").empty()) << row.at("method");
    }
  }
}

TEST_F(Stability, RelativeErrorsOfTheLinearSchemeDoNotDependOnImpactSpeed) {
  ASSERT_EQ(status_, 0);
  for (const char* m : {"fd/none/leapfrog", "fd/fct/widened/leapfrog", "sph/fct/widened/leapfrog"}) {
    const auto rows = select("speed_decades", m);
    ASSERT_EQ(rows.size(), 5u) << m;  // 0.05 ... 500 m/s
    double lo = INFINITY, hi = 0;
    for (const Row* r : rows) {
      ASSERT_FALSE(r->at("L1_rel").empty()) << m << " v = " << r->at("value");
      const double e = std::stod(r->at("L1_rel"));
      lo = std::min(lo, e);
      hi = std::max(hi, e);
    }
    // FD without stabilisation is linear in the state: identical to round-off. FCT's limiter is
    // positively homogeneous; the Lagrangian geometry adds O(strain) (0.4 % at 500 m/s).
    const double tol = std::string(m) == "fd/none/leapfrog" ? 1e-6 : 0.01;
    EXPECT_LE(hi / lo - 1, tol) << m;
  }
}

TEST_F(Stability, JitterSweepRunsAndMemoryGuardRejects) {
  ASSERT_EQ(status_, 0);
  std::ifstream md(*out_ / "stability.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("Case `jitter`"), std::string::npos);
  EXPECT_EQ(text.str().find("**Skipped:**"), std::string::npos);
  EXPECT_NE(text.str().find("The stability test."), std::string::npos);
  // Every jitter fraction has its row; widened FCT keeps SPH stable at Courant 0.5 up to a
  // 20 % disorder (measured: largest stable C 1.5 at 0 to 10 %, 0.625 at 20 %).
  const auto jit = select("jitter", "sph/fct/widened/leapfrog");
  std::set<std::string> fractions;
  for (const Row* r : jit) {
    fractions.insert(r->at("value"));
    ASSERT_FALSE(r->at("max_stable_cfl").empty()) << r->at("value") << ": " << r->at("outcome");
    EXPECT_GE(std::stod(r->at("max_stable_cfl")), 0.5) << r->at("value");
  }
  EXPECT_EQ(fractions.size(), 4u);
  const auto rows = select("spacing_limits", "fd/none/leapfrog");
  ASSERT_EQ(rows.size(), 3u);
  std::map<std::string, std::string> outcome;
  for (const Row* r : rows) outcome[r->at("value")] = r->at("outcome");
  EXPECT_EQ(outcome["coarsest"], "stable");
  EXPECT_EQ(outcome["beyond_memory"], "rejected");
  EXPECT_EQ(outcome["finest"], "completed");
}

TEST(StabilityInput, ABadCaseIsStatus2) {
  const fs::path out = fs::temp_directory_path() / ("fctlab_test_stab_bad_" + std::to_string(::getpid()));
  EXPECT_EQ(run("study '" + kStudy + "' --quiet --out '" + out.string() +
                "' --study-set cases.0.mode=sideways 2>/dev/null"),
            2);
  EXPECT_EQ(run("study '" + kStudy + "' --quiet --out '" + out.string() +
                "' --study-set 'cases.0.grid.integrators=[no_such_integrator]' 2>/dev/null"),
            2);
  fs::remove_all(out);
}
