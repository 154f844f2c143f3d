#pragma once
// CSV import of recorded demonstrations (formats/README.md, "CSV files"): one file per
// demonstration, a header row `t,<joint 1>,...,<joint n>` (or `time,...`), then one row per time step of
// comma-separated numbers: time in seconds, strictly increasing, and joint positions (rad or m).

#include <filesystem>
#include <string>
#include <string_view>

#include "manip/formats/trajectory_file.hpp"

namespace manip::formats {

/// Parses CSV text into a run with t, q and meta.joint_names; throws FileError
/// "<source>:<line>:<column>: <expectation>" (1-based line and character column).
Run parse_demonstration_csv(std::string_view text, const std::string& source);
/// Reads and parses a CSV demonstration file; throws FileError.
Run read_demonstration_csv(const std::filesystem::path& path);

}  // namespace manip::formats
