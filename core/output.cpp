#include "core/output.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace fctlab {

namespace {
constexpr const char* kProfileHeader = "time,body,X,x,velocity,stress,density\n";

/// A temporary beside `path` (write_atomic's name), its data synced, renamed over `path`.
void sync_and_rename(std::FILE* f, const std::filesystem::path& tmp,
                     const std::filesystem::path& path, bool ok) {
  ok = ok && std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  if (std::fclose(f) != 0 || !ok) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(fmt::format("{}: write failed", path.string()));
  }
  std::filesystem::rename(tmp, path);  // atomic on POSIX within one file system
}

std::filesystem::path temporary_for(const std::filesystem::path& path) {
  return path.parent_path() / fmt::format(".{}.tmp.{}", path.filename().string(), ::getpid());
}
}  // namespace

void write_atomic(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp = temporary_for(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(fmt::format("{}: cannot open for writing", tmp.string()));
  sync_and_rename(f, tmp, path,
                  std::fwrite(content.data(), 1, content.size(), f) == content.size());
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

ProfileTable::ProfileTable() : text_(kProfileHeader) {}

ProfileTable::ProfileTable(std::filesystem::path spool)
    : text_(kProfileHeader), spool_path_(std::move(spool)) {
  spool_ = std::fopen(spool_path_.c_str(), "w+b");
  if (!spool_)
    throw std::runtime_error(fmt::format("{}: cannot open for writing", spool_path_.string()));
  spool_pending();
}

ProfileTable::~ProfileTable() {
  if (!spool_) return;
  std::fclose(spool_);
  std::error_code ec;
  std::filesystem::remove(spool_path_, ec);
}

const std::string& ProfileTable::text() const {
  if (spool_) throw std::logic_error("ProfileTable::text: the rows are in the spool file");
  return text_;
}

void ProfileTable::spool_pending() {
  if (!spool_ || text_.empty()) return;
  if (std::fwrite(text_.data(), 1, text_.size(), spool_) != text_.size() ||
      std::fflush(spool_) != 0) {
    throw std::runtime_error(fmt::format("{}: writing the rows of profiles.csv failed ({})",
                                         spool_path_.string(), std::strerror(errno)));
  }
  text_.clear();  // (its capacity is kept: one output time's rows)
}

void ProfileTable::publish(const std::filesystem::path& path) {
  if (!spool_) {
    write_atomic(path, text_);
    return;
  }
  spool_pending();
  const std::filesystem::path tmp = temporary_for(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(fmt::format("{}: cannot open for writing", tmp.string()));
  // The spool copied in blocks of 1 MiB (it holds whole output times: publish follows append).
  std::vector<char> block(1 << 20);
  bool ok = std::fseek(spool_, 0, SEEK_SET) == 0;
  while (ok) {
    const std::size_t n = std::fread(block.data(), 1, block.size(), spool_);
    if (n > 0 && std::fwrite(block.data(), 1, n, f) != n) ok = false;
    if (n < block.size()) {
      ok = ok && !std::ferror(spool_);
      break;
    }
  }
  ok = std::fseek(spool_, 0, SEEK_END) == 0 && ok;
  sync_and_rename(f, tmp, path, ok);
}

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
    // With a spool, in blocks of about 4 MB: an output time of 1e7 points is not held whole.
    if (spool_ && text_.size() >= (std::size_t{4} << 20)) spool_pending();
  }
  spool_pending();
}

}  // namespace fctlab
