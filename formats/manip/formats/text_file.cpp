#include "manip/formats/text_file.hpp"

#include <fstream>
#include <sstream>

#include "manip/error.hpp"

namespace manip::formats {

std::string read_text_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw FileError(file + ": no such file");
  if (!std::filesystem::is_regular_file(path, error)) throw FileError(file + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw FileError(file + ": cannot read");
  return text.str();
}

}  // namespace manip::formats
