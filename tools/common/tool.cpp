#include "common/tool.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <new>

#include "manip/error.hpp"

namespace manip::tool {

namespace {

namespace fs = std::filesystem;

bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  if (fs::exists(a, error) && fs::exists(b, error)) return fs::equivalent(a, b, error);
  return fs::weakly_canonical(a, error) == fs::weakly_canonical(b, error);
}

std::string one_line(std::string message) {
  std::replace(message.begin(), message.end(), '\n', ' ');
  std::replace(message.begin(), message.end(), '\r', ' ');
  return message;
}

int report(const std::string& name, const std::string& message, int code) {
  std::cerr << name << ": " << one_line(message) << std::endl;
  return code;
}

}  // namespace

OutputFile::OutputFile(const std::string& path, OutputKind kind, const std::vector<std::string>& inputs)
    : path_(path) {
  if (path.empty()) throw InvalidInput("-o: expected an output file name");
  if (path == "-") {
    if (kind == OutputKind::Binary) throw InvalidInput("-o -: this output is HDF5 and cannot go to stdout");
    return;
  }
  for (const auto& input : inputs) {
    if (input != "-" && same_file(path, input)) {
      throw InvalidInput(path + ": refusing to overwrite an input file");
    }
  }
  file_.emplace(path);
}

const formats::AtomicFile& OutputFile::file() const {
  if (!file_) throw InvalidInput(path_ + ": this output cannot go to stdout");
  return *file_;
}

void OutputFile::write(std::string_view text) {
  if (file_) {
    file_->write(text);
  } else {
    buffer_ = text;
  }
}

void OutputFile::commit() {
  if (file_) {
    file_->commit();
    return;
  }
  std::cout << buffer_ << std::flush;
  if (!std::cout) throw FileError("-: cannot write to stdout");
}

ToolContext::ToolContext(std::string name, std::string command_line, bool quiet, bool summary_json)
    : name_(std::move(name)),
      command_line_(std::move(command_line)),
      progress_(!quiet && ::isatty(STDERR_FILENO) == 1),
      summary_json_(summary_json) {}

OutputFile ToolContext::output(const std::string& path, OutputKind kind) const {
  if (path == "-" && summary_json_) {
    throw InvalidInput("-o - and --summary json: both would write to stdout");
  }
  return OutputFile(path, kind, inputs_);
}

void ToolContext::progress(std::string_view label, std::size_t done, std::size_t total) const {
  if (!progress_) return;
  std::cerr << '\r' << name_ << ": " << label << ' ' << done << '/' << total << (done >= total ? "\n" : "")
            << std::flush;
}

std::string quote_command_line(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool plain = !arg.empty() && std::all_of(arg.begin(), arg.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) ||
             std::string_view("_-./=:,+@%").find(c) != std::string_view::npos;
    });
    if (i > 0) line += ' ';
    if (plain) {
      line += arg;
      continue;
    }
    line += '\'';
    for (const char c : arg) line += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += '\'';
  }
  return line;
}

int run(int argc, char** argv, CLI::App& app, const std::function<void(ToolContext&)>& body) {
  const std::string name = argc > 0 ? fs::path(argv[0]).filename().string() : app.get_name();
  bool quiet = false;
  std::string summary;
  app.set_version_flag("--version", std::string(name + " " + MANIP_VERSION), "Print the version and exit");
  app.add_flag("-q,--quiet", quiet, "No progress output on stderr (it is shown only on a terminal anyway)");
  app.add_option("--summary", summary, "Print a one-line summary of what was done on stdout; FORMAT: json")
      ->type_name("FORMAT")
      ->check(CLI::IsMember({"json"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return report(name, std::string(e.what()) + " (see --help)", 2);
  }
  try {
    ToolContext context(name, quote_command_line(argc, argv), quiet, summary == "json");
    body(context);
    if (context.summary_requested()) std::cout << context.summary().dump() << std::endl;
    return 0;
  } catch (const InvalidInput& e) {
    return report(name, e.what(), 2);
  } catch (const FileError& e) {
    return report(name, e.what(), 2);
  } catch (const ModelError& e) {
    return report(name, e.what(), 2);
  } catch (const Error& e) {
    return report(name, e.what(), 1);
  } catch (const std::bad_alloc&) {
    return report(name, "out of memory", 1);
  } catch (const std::exception& e) {
    return report(name, std::string("internal error: ") + e.what(), 1);
  }
}

}  // namespace manip::tool
