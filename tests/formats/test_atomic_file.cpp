#include <gtest/gtest.h>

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
  std::filesystem::create_directories(scratch / "taken" / "child");
  AtomicFile out(scratch / "taken");
  EXPECT_THROW(out.commit(), FileError);
  EXPECT_EQ(scratch.entries(), std::set<std::string>{"taken"});
}

}  // namespace
}  // namespace manip::formats
