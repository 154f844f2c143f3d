#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include "manip/error.hpp"
#include "manip/formats/atomic_file.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

TEST(AtomicFile, NothingAppearsUntilCommit) {
  const test::Scratch scratch;
  {
    AtomicFile out(scratch / "out.txt");
    out.write("partial");
    EXPECT_EQ(out.temp_path().parent_path(), scratch.dir());
    EXPECT_FALSE(std::filesystem::exists(scratch / "out.txt"));
  }
  EXPECT_TRUE(scratch.entries().empty());
}

TEST(AtomicFile, CommitReplacesTheTarget) {
  const test::Scratch scratch;
  test::write_text(scratch / "out.txt", "old");
  AtomicFile out(scratch / "out.txt");
  out.write("new");
  EXPECT_EQ(test::read_text(scratch / "out.txt"), "old");
  out.commit();
  EXPECT_EQ(test::read_text(scratch / "out.txt"), "new");
  EXPECT_EQ(scratch.entries(), std::set<std::string>{"out.txt"});
}

TEST(AtomicFile, FailedCommitLeavesNothing) {
  const test::Scratch scratch;
  AtomicFile out(scratch / "taken");
  std::filesystem::create_directories(scratch / "taken" / "child");  // the target became a folder
  const std::string message = test::error_of<FileError>([&] { out.commit(); });
  EXPECT_EQ(message.find("Success"), std::string::npos)
      << "the rename's error, not the cleanup's: " << message;
  EXPECT_EQ(scratch.entries(), std::set<std::string>{"taken"});
}

TEST(AtomicFile, RefusesADirectoryAsTarget) {
  const test::Scratch scratch;
  std::filesystem::create_directories(scratch / "folder");
  EXPECT_EQ(test::error_of<FileError>([&] { AtomicFile out(scratch / "folder"); }),
            (scratch / "folder").string() + ": is a directory (expected an output file name)");
  EXPECT_EQ(scratch.entries(), std::set<std::string>{"folder"});
}

// A process ended by SIGINT or SIGTERM while it holds a temporary file leaves nothing behind, and still
// dies of that signal (its parent sees the usual status).
TEST(AtomicFile, SignalRemovesTheTemporaryFile) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const test::Scratch scratch;
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      AtomicFile out(scratch / "out.h5");
      out.write("partial");
      std::raise(signal);
      ::_exit(0);  // not reached
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == signal) << status;
    EXPECT_TRUE(scratch.entries().empty()) << *scratch.entries().begin();
  }
}

}  // namespace
}  // namespace manip::formats
