#pragma once
// Output files of CONTRACT.md, each written atomically: to a temporary file in the same
// folder, flushed, then renamed over the final name, so an interrupted or failed run never
// leaves a half-written file under its final name.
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
class ProfileTable {
 public:
  ProfileTable();
  void append(double t, const std::vector<ProfilePoint>& points,
              const std::vector<std::string>& body_names);
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

}  // namespace fctlab
