#pragma once
// Reading a whole text input (model JSON, demonstration CSV) with the formats' one-line errors.

#include <filesystem>
#include <string>

namespace manip::formats {

/// The content of the regular file at `path`; throws FileError "<path>: no such file", "...: not a
/// regular file" or "...: cannot read".
std::string read_text_file(const std::filesystem::path& path);

}  // namespace manip::formats
