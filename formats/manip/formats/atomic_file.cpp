#include "manip/formats/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "manip/error.hpp"

namespace manip::formats {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
  if (target_.empty() || !target_.has_filename()) {
    throw FileError("'" + target_.string() + "': expected an output file name");
  }
  const fs::path folder = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  std::string name_pattern =
      target_.filename().string();  // built by append: GCC 12 -Wrestrict false positive
  name_pattern.insert(0, 1, '.');
  name_pattern.append(".tmp-XXXXXX");
  const std::string pattern = (folder / name_pattern).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    throw FileError(target_.string() + ": cannot create a temporary file in '" + folder.string() +
                    "': " + std::strerror(errno));
  }
  const mode_t mask = ::umask(0);  // mkstemp uses 0600; give the output the usual umask permissions
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  temp_ = name.data();
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)), temp_(std::move(other.temp_)), done_(other.done_) {
  other.done_ = true;
}

AtomicFile::~AtomicFile() {
  if (!done_) {
    std::error_code ignored;
    fs::remove(temp_, ignored);
  }
}

void AtomicFile::write(std::string_view text) const {
  std::ofstream out(temp_, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) {
    throw FileError(target_.string() + ": cannot write the temporary file '" + temp_.string() + "'");
  }
}

void AtomicFile::commit() {
  std::error_code error;
  fs::rename(temp_, target_, error);
  if (error) {
    fs::remove(temp_, error);
    done_ = true;
    throw FileError(target_.string() + ": cannot move the output into place: " + error.message());
  }
  done_ = true;
}

}  // namespace manip::formats
