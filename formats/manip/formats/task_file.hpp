#pragma once
// Task files (formats/README.md, "Task file"): a JSON description of a tracking scenario -- robots with
// base poses, a stack of tasks with priorities, gains and references, initial configurations, limits and
// simulation settings -- read into the typed control::Scenario of lib (lib/manip/control/scenario.hpp).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "manip/control/scenario.hpp"

namespace manip::formats {

inline constexpr const char* kTaskFormat = "manip-task";
inline constexpr int kTaskVersion = 1;

/// A scenario read from a task file and where its parts came from.
struct TaskFile {
  control::Scenario scenario;
  std::string robot_name;                     ///< the robot as the file names it (model path, or robot names)
  std::vector<std::filesystem::path> inputs;  ///< every file read (models, references), for the tools
};

/// Parses a task file's text; paths inside are relative to `base` (the file's folder). Throws FileError
/// "<source>: <JSON pointer>: <what was expected>" for malformed content, FileError/ModelError for a file
/// it names that cannot be read, and InvalidInput from Scenario::validate (naming the task and field).
TaskFile parse_task_file(std::string_view text, const std::string& source, const std::filesystem::path& base);

/// Reads and parses the task file at `path`.
TaskFile read_task_file(const std::filesystem::path& path);

}  // namespace manip::formats
