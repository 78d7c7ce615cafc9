// Output files (core/output): atomic writes and the profiles.csv format of CONTRACT.md.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "core/output.hpp"

using namespace fctlab;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(Output, AtomicWriteReplacesTheFileAndLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / ("fctlab_test_output_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path f = dir / "summary.json";
  write_atomic(f, "first");
  write_atomic(f, "second, longer content");
  EXPECT_EQ(slurp(f), "second, longer content");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "summary.json");
  }
  EXPECT_EQ(entries, 1);
  EXPECT_THROW(write_atomic(dir / "no" / "such" / "dir.txt", "x"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(Output, StaleTemporariesOfDeadWritersAreRemoved) {
  const fs::path dir =
      fs::temp_directory_path() / ("fctlab_test_stale_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A writer that has exited: a child process's pid, reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  int status = 0;
  ::waitpid(child, &status, 0);
  const std::string dead = std::to_string(child), live = std::to_string(::getppid());
  for (const std::string& f : {".profiles.csv.tmp." + dead, ".profiles.csv.tmp." + live,
                               ".summary.json.tmp." + dead, ".other.csv.tmp." + dead,
                               std::string(".profiles.csv.tmp.12ab"), std::string("profiles.csv")}) {
    std::ofstream(dir / f) << "x";
  }
  remove_stale_temporaries(dir, {"profiles.csv", "summary.json"});
  EXPECT_FALSE(fs::exists(dir / (".profiles.csv.tmp." + dead)));
  EXPECT_FALSE(fs::exists(dir / (".summary.json.tmp." + dead)));
  EXPECT_TRUE(fs::exists(dir / (".profiles.csv.tmp." + live)));  // its writer is alive
  EXPECT_TRUE(fs::exists(dir / (".other.csv.tmp." + dead)));     // not a name asked for
  EXPECT_TRUE(fs::exists(dir / ".profiles.csv.tmp.12ab"));       // not a pid
  EXPECT_TRUE(fs::exists(dir / "profiles.csv"));
  fs::remove_all(dir);
}

TEST(Output, ProfileTableWritesMissingFieldsEmpty) {
  ProfileTable t;
  ProfilePoint node;  // an FD node: velocity only
  node.X = 0.5;
  node.x = 0.5001;
  node.velocity = 25;
  ProfilePoint cell;  // an FD cell: stress and density only
  cell.body = 1;
  cell.X = 0.75;
  cell.x = 0.75;
  cell.stress = -1.28e9;
  cell.density = 7830;
  t.append(1e-5, {node, cell}, {"flyer", "target"});
  EXPECT_EQ(t.text(),
            "time,body,X,x,velocity,stress,density\n"
            "1e-05,flyer,0.5,0.5001,25,,\n"
            "1e-05,target,0.75,0.75,,-1280000000,7830\n");
}

TEST(Output, ProfileTableWritesTheTimeExactlyAndQuotesNames) {
  // Output times are matched by value: the time column reads back as the very double asked
  // for (it was rounded to 10 digits, so 1e-5 and 1.00000000001e-5 shared a label), and a
  // body name with a comma or a quote is one CSV field (RFC 4180), as Python's csv reads it.
  ProfileTable t;
  ProfilePoint p;
  p.X = 0.25;
  p.x = 0.25;
  p.velocity = 1;
  const double t1 = 0.00019875882721322486, t2 = 1.00000000001e-5;
  t.append(t1, {p}, {"fly, er \"2\""});
  t.append(t2, {p}, {"plain"});
  std::istringstream in(t.text());
  std::string header, row1, row2;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  EXPECT_EQ(std::stod(row1.substr(0, row1.find(','))), t1) << row1;
  EXPECT_EQ(std::stod(row2.substr(0, row2.find(','))), t2) << row2;
  EXPECT_EQ(row1.substr(row1.find(',') + 1, 15), "\"fly, er \"\"2\"\"\"") << row1;
  EXPECT_EQ(row2.substr(row2.find(',')), ",plain,0.25,0.25,1,,");
  EXPECT_EQ(csv_field("a\nb"), "\"a\nb\"");
  EXPECT_EQ(csv_field("steel"), "steel");
}

// A table with a spool file writes its rows there as they come and publishes exactly the text
// the in-memory table holds; its spool goes with it.
TEST(Output, ASpooledProfileTablePublishesTheSameRows) {
  const fs::path dir = fs::temp_directory_path() / ("fctlab_spool_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ProfileTable memory;
  {
    ProfileTable spooled(dir / ".spool");
    EXPECT_THROW(spooled.text(), std::logic_error);
    ProfilePoint p;
    for (int k = 0; k < 3; ++k) {
      p.X = 0.25 * k;
      p.x = p.X + 1e-6;
      p.velocity = k;
      const std::vector<ProfilePoint> rows(1000, p);
      memory.append(1e-6 * k, rows, {"a"});
      spooled.append(1e-6 * k, rows, {"a"});
      spooled.publish(dir / "profiles.csv");  // the rows so far, each time
      std::ifstream in(dir / "profiles.csv", std::ios::binary);
      const std::string got(std::istreambuf_iterator<char>(in), {});
      EXPECT_EQ(got, memory.text()) << "after output time " << k;
    }
    EXPECT_TRUE(fs::exists(dir / ".spool"));
  }
  EXPECT_FALSE(fs::exists(dir / ".spool"));
  fs::remove_all(dir);
}
