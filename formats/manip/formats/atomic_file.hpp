#pragma once
// Atomic output (GUIDE section 6): a writer fills a temporary file in the target's folder, and only a
// successful commit() renames it into place, so a failed run never leaves a half-written file behind. The
// temporary files of a process are also removed when SIGINT or SIGTERM ends it (where the program has not
// installed its own handler for them): the handler unlinks them and re-raises the signal.

#include <cstddef>
#include <filesystem>
#include <string_view>

namespace manip::formats {

class AtomicFile {
 public:
  /// Creates an empty temporary file next to `target`; throws FileError if the folder is not writable or
  /// `target` is a directory.
  explicit AtomicFile(std::filesystem::path target);
  /// Removes the temporary file unless commit() succeeded.
  ~AtomicFile();
  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&&) = delete;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& target() const { return target_; }
  /// Where the writer puts the content before commit().
  const std::filesystem::path& temp_path() const { return temp_; }
  /// Replaces the temporary file's content by `text`; throws FileError.
  void write(std::string_view text) const;
  /// Renames the temporary file onto the target; throws FileError (and removes the temporary file).
  void commit();

 private:
  std::filesystem::path target_, temp_;
  bool done_ = false;
  std::size_t slot_;  ///< its entry in the list of temporaries removed on a signal
};

}  // namespace manip::formats
