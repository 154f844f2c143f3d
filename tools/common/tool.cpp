#include "common/tool.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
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
      quiet_(quiet),
      progress_(!quiet && ::isatty(STDERR_FILENO) == 1),
      summary_json_(summary_json) {}

void ToolContext::warn(std::string_view line) const {
  if (!quiet_) std::cerr << name_ << ": warning: " << line << std::endl;
}

OutputFile ToolContext::output(const std::string& path, OutputKind kind) {
  if (path == "-" && summary_json_) {
    throw InvalidInput("-o - and --summary json: both would write to stdout");
  }
  for (const auto& other : outputs_) {
    if (path != "-" && same_file(path, other))
      throw InvalidInput(path + ": named as two outputs; one would overwrite the other");
  }
  OutputFile file(path, kind, inputs_);
  outputs_.push_back(path);
  return file;
}

void ToolContext::progress(std::string_view label, std::size_t done, std::size_t total) const {
  if (!progress_) return;
  std::cerr << '\r' << name_ << ": " << label << ' ' << done << '/' << total << (done >= total ? "\n" : "")
            << std::flush;
}

Progress::Progress(const ToolContext& ctx, std::string label, std::size_t total, std::string unit)
    : prefix_(ctx.name() + ": " + label + " "),
      unit_(unit.empty() ? unit : " " + unit),
      total_(total),
      shown_(ctx.show_progress()) {}

Progress::~Progress() {
  if (open_) std::cerr << std::endl;
}

void Progress::advance(std::size_t count) {
  const std::size_t done = done_.fetch_add(count) + count;
  if (!shown_) return;
  if (done >= total_) {
    const std::lock_guard<std::mutex> lock(drawing_);
    if (!finished_) draw(done);
    return;
  }
  std::unique_lock<std::mutex> lock(drawing_, std::try_to_lock);
  if (lock.owns_lock() && std::chrono::steady_clock::now() - last_ >= std::chrono::milliseconds(100))
    draw(done);
}

void Progress::draw(std::size_t done) {
  const bool end = done >= total_;
  std::cerr << '\r' << prefix_ << std::min(done, total_) << '/' << total_ << unit_ << (end ? "\n" : "")
            << std::flush;
  open_ = !end;
  finished_ = end;
  last_ = std::chrono::steady_clock::now();
}

namespace {

// A validator accepting a finite number for which `ok` holds, described as "a finite number<what>".
CLI::Validator number_check(const std::string& name, const char* what, bool (*ok)(double)) {
  return CLI::Validator(
      [what, ok](std::string& input) {
        char* end = nullptr;
        errno = 0;
        const double value = std::strtod(input.c_str(), &end);
        if (!input.empty() && end == input.c_str() + input.size() && errno == 0 && std::isfinite(value) &&
            ok(value))
          return std::string();
        return std::string("expected a finite number") + what + ", got '" + input + "'";
      },
      name);
}

}  // namespace

CLI::Validator finite_number() {
  return number_check("NUMBER", "", [](double) { return true; });
}
CLI::Validator positive_number() {
  return number_check("POSITIVE", " > 0", [](double v) { return v > 0; });
}
CLI::Validator non_negative_number() {
  return number_check("NONNEGATIVE", " >= 0", [](double v) { return v >= 0; });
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
