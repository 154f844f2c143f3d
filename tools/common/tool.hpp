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
#include <cstddef>
#include <functional>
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
  /// An output at `path`; throws InvalidInput for an input, or for "-" together with --summary json.
  OutputFile output(const std::string& path, OutputKind kind) const;

  /// True when progress is shown: stderr is a terminal and --quiet was not given.
  bool show_progress() const { return progress_; }
  /// Shows "<name>: <label> done/total" in place on stderr when show_progress().
  void progress(std::string_view label, std::size_t done, std::size_t total) const;
  /// The object printed as one JSON line on stdout after success when --summary json was given.
  nlohmann::json& summary() { return summary_; }
  const nlohmann::json& summary() const { return summary_; }
  bool summary_requested() const { return summary_json_; }

 private:
  std::string name_, command_line_;
  std::vector<std::string> inputs_;
  bool progress_, summary_json_;
  nlohmann::json summary_ = nlohmann::json::object();
};

/// The shell-quoted command line of argv (arguments with special characters in single quotes).
std::string quote_command_line(int argc, const char* const* argv);

/// Adds --version, --quiet and --summary to `app`, parses argv and runs `body`; prints the summary on
/// success. Returns the exit code: 0 on success (and for --help/--version), 2 for a usage error or
/// InvalidInput/FileError/ModelError, 1 for ComputationError or any other failure, after printing one
/// line "<tool>: <message>" on stderr.
int run(int argc, char** argv, CLI::App& app, const std::function<void(ToolContext&)>& body);

}  // namespace manip::tool
