#pragma once
// Shared fixture of the CLI end-to-end tests: a scratch folder per test, and a runner that executes a
// built tool in it with stdin closed, capturing exit code, stdout and stderr.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace manip::testing {

namespace fs = std::filesystem;

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

struct ToolResult {
  int code;
  std::string out, err;
};

class CliTest : public ::testing::Test {
 protected:
  CliTest() {
    dir_ = fs::temp_directory_path() /
           ("manip-cli-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(work());
  }
  ~CliTest() override { fs::remove_all(dir_); }

  /// The folder the tools run in, and a file in it.
  fs::path work() const { return dir_ / "work"; }
  fs::path work(const std::string& name) const { return work() / name; }
  void write(const std::string& name, const std::string& text) const { std::ofstream(work() / name) << text; }
  /// Names of the files in work(), to assert that a failed run left nothing behind.
  std::set<std::string> files() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(work())) names.insert(e.path().filename().string());
    return names;
  }
  /// Runs `tool args` in work().
  ToolResult run(const std::string& tool, const std::string& args) const {
    const std::string command = "cd '" + work().string() + "' && " + MANIP_TOOLS_DIR + tool + " " + args +
                                " >'" + (dir_ / "out.txt").string() + "' 2>'" + (dir_ / "err.txt").string() +
                                "' </dev/null";
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(dir_ / "out.txt"),
            read_text(dir_ / "err.txt")};
  }

  /// Runs `tool args` expecting a refusal: exit code 2, one line "<tool>: ..." on stderr, nothing on
  /// stdout, and no file left behind. Returns the result for checks of the message.
  ToolResult refused(const std::string& tool, const std::string& args) const {
    const auto before = files();
    ToolResult r = run(tool, args);
    EXPECT_EQ(r.code, 2) << tool << " " << args;
    EXPECT_EQ(r.err.rfind(tool + ": ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(files(), before) << "a failed run must leave nothing behind";
    return r;
  }

 private:
  fs::path dir_;
};

}  // namespace manip::testing
