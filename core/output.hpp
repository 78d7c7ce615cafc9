#pragma once
// Output files of CONTRACT.md, each written atomically: to a temporary file in the same
// folder, flushed, then renamed over the final name, so an interrupted or failed run never
// leaves a half-written file under its final name.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/discretisation.hpp"

namespace fctlab {

/// Writes `content` to `path` atomically (temporary file + rename). Throws std::runtime_error.
void write_atomic(const std::filesystem::path& path, const std::string& content);

/// Removes the temporaries `.NAME.tmp.PID` of write_atomic in `dir` whose writer process no
/// longer exists (a run killed with SIGKILL, which no handler sees, left its 20 MB
/// `.profiles.csv.tmp.PID`; the contract audit of 2026-12-17).
void remove_stale_temporaries(const std::filesystem::path& dir,
                              const std::vector<std::string>& names);

/// `text` as one CSV field (RFC 4180): quoted, with its quotes doubled, when it holds a comma,
/// a quote or a line break (body names may).
std::string csv_field(const std::string& text);

/// profiles.csv accumulated over output times; header time,body,X,x,velocity,stress,density.
/// A field that a point does not carry (NaN) is written empty; the time is written exactly
/// (the shortest decimal that reads back as the same double), the body name as csv_field.
/// By default the rows are kept in memory (text()); with a spool file they go to it at each
/// append, so that a run's memory does not grow with its output (an outside sweep,
/// 2026-12-18: 1e5 cells at 100 output times held 2.7 GB of rows, at 1000 more than the
/// machine has), and publish copies the rows so far to their final name atomically.
class ProfileTable {
 public:
  ProfileTable();
  /// Rows appended to the file `spool` (created, or emptied); it is removed with the table.
  explicit ProfileTable(std::filesystem::path spool);
  ~ProfileTable();
  ProfileTable(const ProfileTable&) = delete;
  ProfileTable& operator=(const ProfileTable&) = delete;

  void append(double t, const std::vector<ProfilePoint>& points,
              const std::vector<std::string>& body_names);
  /// The rows so far (header included); without a spool only.
  const std::string& text() const;
  /// Writes the rows so far to `path` atomically (a copy of the spool, or text(), to a
  /// temporary name, then renamed). Throws std::runtime_error.
  void publish(const std::filesystem::path& path);

 private:
  std::string text_;  ///< every row (no spool), or the rows not yet spooled
  std::filesystem::path spool_path_;
  std::FILE* spool_ = nullptr;
  void spool_pending();
};

}  // namespace fctlab
