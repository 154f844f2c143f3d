#include "manip/formats/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include "manip/error.hpp"

namespace manip::formats {

namespace fs = std::filesystem;

namespace {

// The temporary files of this process, for removal on SIGINT and SIGTERM. A signal handler may only do
// async-signal-safe work: it reads fixed buffers whose slot flag is set (lock-free atomics) and calls
// unlink(). A slot's path is written before its flag is set and the flag cleared after the file is gone.
constexpr std::size_t kSlots = 64, kPathSize = 4096;
std::array<std::atomic<bool>, kSlots> slot_used{};
std::array<std::array<char, kPathSize>, kSlots> slot_path{};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void remove_temporaries_and_reraise(int signal) {
  for (std::size_t i = 0; i < kSlots; ++i) {
    if (slot_used[i].load()) ::unlink(slot_path[i].data());
  }
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

// Installs the handler for SIGINT and SIGTERM once, where the program has not set its own.
void install_handlers() {
  static const bool installed = [] {
    for (const int signal : {SIGINT, SIGTERM}) {
      struct sigaction current {};
      if (::sigaction(signal, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) continue;
      struct sigaction action {};
      action.sa_handler = remove_temporaries_and_reraise;
      sigemptyset(&action.sa_mask);
      ::sigaction(signal, &action, nullptr);
    }
    return true;
  }();
  (void)installed;
}

// Claims a free slot for `path`; kSlots if the path is too long or all slots are taken (the file is
// then removed on failure and by the destructor as always, but not on a signal).
std::size_t register_temporary(const std::string& path) {
  install_handlers();
  if (path.size() >= kPathSize) return kSlots;
  static std::mutex claiming;  // between threads; the signal handler takes no lock
  const std::lock_guard<std::mutex> lock(claiming);
  std::size_t slot = 0;
  while (slot < kSlots && slot_used[slot].load()) ++slot;
  if (slot < kSlots) {
    std::copy(path.begin(), path.end(), slot_path[slot].begin());
    slot_path[slot][path.size()] = '\0';
    slot_used[slot].store(true);
  }
  return slot;
}

void unregister_temporary(std::size_t slot) {
  if (slot < kSlots) slot_used[slot].store(false);
}

}  // namespace

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
  if (target_.empty() || !target_.has_filename()) {
    throw FileError("'" + target_.string() + "': expected an output file name");
  }
  std::error_code ignored;
  if (fs::is_directory(target_, ignored)) {
    throw FileError(target_.string() + ": is a directory (expected an output file name)");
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
  slot_ = register_temporary(temp_.string());
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)),
      temp_(std::move(other.temp_)),
      done_(other.done_),
      slot_(other.slot_) {
  other.done_ = true;
  other.slot_ = kSlots;
}

AtomicFile::~AtomicFile() {
  if (!done_) {
    std::error_code ignored;
    fs::remove(temp_, ignored);
  }
  unregister_temporary(slot_);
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
    std::error_code ignored;
    fs::remove(temp_, ignored);
    done_ = true;
    unregister_temporary(slot_);
    throw FileError(target_.string() + ": cannot move the output into place: " + error.message());
  }
  done_ = true;
  unregister_temporary(slot_);
}

}  // namespace manip::formats
