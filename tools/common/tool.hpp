#pragma once
// The conventions every manip-* executable shares (formats/README.md, "Tool conventions"): CLI11 with
// --help and --version, --quiet, --summary json, atomic outputs that never overwrite an input, and one
// error line on stderr with exit code 2 (bad usage or input) or 1 (failed computation).
//
//   int main(int argc, char** argv) {
//     CLI::App app{"What the tool does."};
//     std::vector<std::string> inputs; std::string output;
//     app.add_option("inputs", inputs, "...")->required();
//     app.add_option("-o,--output", output, "...")->required();
//     return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
//       for (const auto& in : inputs) ctx.add_input(in);
//       auto out = ctx.output(output, manip::tool::OutputKind::Binary);
//       manip::formats::write_trajectory(out.file(), result);
//       out.commit();
//       ctx.summary()["runs"] = n;
//     });
//   }

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "manip/formats/atomic_file.hpp"

namespace manip::tool {

/// Binary outputs (HDF5) need a file; JSON outputs may go to stdout with "-o -".
enum class OutputKind { Binary, Json };

/// One output of a tool. Content goes to a temporary file (or, for "-", a buffer) and reaches its
/// destination only on commit(); destroyed without commit, it leaves nothing behind.
class OutputFile {
 public:
  /// Throws InvalidInput if `path` is empty, is "-" for a Binary output, or names one of `inputs`.
  OutputFile(const std::string& path, OutputKind kind, const std::vector<std::string>& inputs);

  bool is_stdout() const { return !file_; }
  /// The path as given on the command line.
  const std::string& path() const { return path_; }
  /// The temporary file a formats writer fills; throws InvalidInput for stdout.
  const formats::AtomicFile& file() const;
  /// Replaces the content by `text` (the temporary file, or the stdout buffer).
  void write(std::string_view text);
  /// Renames the file into place, or prints the buffered text on stdout; throws FileError.
  void commit();

 private:
  std::string path_;
  std::optional<formats::AtomicFile> file_;
  std::string buffer_;
};

/// What a tool's body knows about its invocation.
class ToolContext {
 public:
  ToolContext(std::string name, std::string command_line, bool quiet, bool summary_json);

  const std::string& name() const { return name_; }
  /// The command line, shell-quoted, for the `command` attribute of the files the tool writes.
  const std::string& command_line() const { return command_line_; }
  /// Registers an input file; output() refuses to overwrite it.
  void add_input(const std::string& path) { inputs_.push_back(path); }
  const std::vector<std::string>& inputs() const { return inputs_; }
  /// An output at `path`; throws InvalidInput for an input, for a file another output of this run
  /// already names, or for "-" together with --summary json.
  OutputFile output(const std::string& path, OutputKind kind);

  /// True when progress is shown: stderr is a terminal and --quiet was not given.
  bool show_progress() const { return progress_; }
  /// Shows "<name>: <label> done/total" in place on stderr when show_progress() (see Progress for work
  /// counted in many small steps).
  void progress(std::string_view label, std::size_t done, std::size_t total) const;
  /// Prints "<name>: warning: <line>" on stderr unless --quiet (the summary's `warnings` are the caller's).
  void warn(std::string_view line) const;
  /// The object printed as one JSON line on stdout after success when --summary json was given.
  nlohmann::json& summary() { return summary_; }
  const nlohmann::json& summary() const { return summary_; }
  bool summary_requested() const { return summary_json_; }

 private:
  std::string name_, command_line_;
  std::vector<std::string> inputs_, outputs_;
  bool quiet_, progress_, summary_json_;
  nlohmann::json summary_ = nlohmann::json::object();
};

/// CLI11 checks of number options with one short message ("expected a finite number > 0, got 'nan'"):
/// CLI11's own Range checks let NaN through and print their bounds with 300 digits.
CLI::Validator finite_number();
CLI::Validator positive_number();
CLI::Validator non_negative_number();

/// Progress of long work counted in small steps, from any thread: the line "<tool>: <label> done/total
/// <unit>" on stderr, redrawn in place at most every 0.1 s and when the total is reached (then with a
/// newline). Shows nothing unless ctx.show_progress() (stderr a terminal, no --quiet), so pipes and logs
/// stay clean.
///   manip::tool::Progress progress(ctx, "simulating", runs, "runs");
///   parallel_for(..., [&](int i) { simulate(i); progress.advance(); });
class Progress {
 public:
  Progress(const ToolContext& ctx, std::string label, std::size_t total, std::string unit = {});
  /// Ends a line that was drawn but did not reach the total (the work failed or stopped early).
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Counts `count` more units done. Thread-safe; costs one atomic addition when nothing is drawn.
  void advance(std::size_t count = 1);

 private:
  void draw(std::size_t done);

  std::string prefix_, unit_;
  std::size_t total_;
  bool shown_;
  std::atomic<std::size_t> done_{0};
  std::mutex drawing_;
  std::chrono::steady_clock::time_point last_{};
  bool open_ = false;      // a line was drawn without its newline
  bool finished_ = false;  // the line of the total was drawn
};

/// The shell-quoted command line of argv (arguments with special characters in single quotes).
std::string quote_command_line(int argc, const char* const* argv);

/// Adds --version, --quiet and --summary to `app`, parses argv and runs `body`; prints the summary on
/// success. Returns the exit code: 0 on success (and for --help/--version), 2 for a usage error or
/// InvalidInput/FileError/ModelError, 1 for ComputationError or any other failure, after printing one
/// line "<tool>: <message>" on stderr.
int run(int argc, char** argv, CLI::App& app, const std::function<void(ToolContext&)>& body);

}  // namespace manip::tool
