#include "core/output.hpp"

#include <fmt/format.h>
#include <unistd.h>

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
