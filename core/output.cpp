#include "core/output.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace fctlab {

void write_atomic(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp =
      path.parent_path() / fmt::format(".{}.tmp.{}", path.filename().string(), ::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(fmt::format("{}: cannot open for writing", tmp.string()));
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                  std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  if (std::fclose(f) != 0 || !ok) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(fmt::format("{}: write failed", path.string()));
  }
  std::filesystem::rename(tmp, path);  // atomic on POSIX within one file system
}

void remove_stale_temporaries(const std::filesystem::path& dir,
                              const std::vector<std::string>& names) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string f = entry.path().filename().string();
    for (const auto& name : names) {
      const std::string prefix = "." + name + ".tmp.";
      if (f.size() <= prefix.size() || f.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string digits = f.substr(prefix.size());
      if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
      const auto pid = static_cast<pid_t>(std::stol(digits));
      // Only a writer that no longer exists: a live one (another run into this folder) keeps
      // its file.
      if (pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH)
        std::filesystem::remove(entry.path(), ec);
    }
  }
}

ProfileTable::ProfileTable() : text_("time,body,X,x,velocity,stress,density\n") {}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

void ProfileTable::append(double t, const std::vector<ProfilePoint>& points,
                          const std::vector<std::string>& body_names) {
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string(); };
  std::vector<std::string> names;
  names.reserve(body_names.size());
  for (const auto& n : body_names) names.push_back(csv_field(n));
  // The time in the shortest form that reads back as the same double ({}): the rows of an
  // output time carry exactly the requested time, and two close times stay apart.
  const std::string time = fmt::format("{}", t);
  for (const auto& p : points) {
    const std::string& b =
        p.body >= 0 && p.body < static_cast<int>(names.size()) ? names[p.body] : "?";
    // Positions in the shortest form that reads back as the same double: a body far from the
    // origin (X = 1000 m, spacing 1 um) keeps distinct X and its displacement (10 digits
    // merged neighbours and wrote x = X; found by fuzzing). The fields keep 10 digits.
    text_ += fmt::format("{},{},{},{},{},{},{}\n", time, b, p.X, p.x, num(p.velocity),
                         num(p.stress), num(p.density));
  }
}

}  // namespace fctlab
