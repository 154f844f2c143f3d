#include "manip/formats/csv_import.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "manip/error.hpp"
#include "manip/formats/text_file.hpp"
#include "manip/formats/validation.hpp"

namespace manip::formats {

namespace {

struct Field {
  std::string_view text;  // trimmed
  std::size_t column;     // 1-based character column of the trimmed text
};

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::vector<Field> split(std::string_view line) {
  std::vector<Field> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::size_t b = start, e = end;
    while (b < e && is_blank(line[b])) ++b;
    while (e > b && is_blank(line[e - 1])) --e;
    fields.push_back({line.substr(b, e - b), b + 1});
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

// The field as printed in a message: at most 24 characters, control characters as \xNN.
std::string shown(std::string_view text) {
  std::string out;
  for (const char c : text.substr(0, 24)) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      const char* hex = "0123456789abcdef";
      out += {'\\', 'x', hex[byte >> 4], hex[byte & 15]};
    } else {
      out += c;
    }
  }
  return text.size() > 24 ? out + "..." : out;
}

class Csv {
 public:
  explicit Csv(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(std::size_t line, std::size_t column, const std::string& expectation) const {
    throw FileError(source_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + expectation);
  }

  double number(const Field& f, std::size_t line, const std::string& column_name) const {
    double value = 0;
    const char* end = f.text.data() + f.text.size();
    const auto [ptr, ec] = std::from_chars(f.text.data(), end, value);
    if (f.text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
      fail(line, f.column,
           "column '" + column_name + "': expected a finite number, got '" + shown(f.text) + "'");
    }
    return value;
  }

  Run parse(std::string_view text) const {
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 byte order mark
    std::vector<std::string> names;
    std::vector<double> values;  // row-major: t, q_1 ... q_n per row
    std::size_t line_number = 0, header_line = 0, rows = 0;
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t newline = text.find('\n', start);
      std::string_view line =
          text.substr(start, newline == std::string_view::npos ? text.npos : newline - start);
      start = newline == std::string_view::npos ? text.size() + 1 : newline + 1;
      ++line_number;
      if (line.ends_with('\r')) line.remove_suffix(1);
      if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
      const std::vector<Field> fields = split(line);
      if (names.empty()) {
        header(fields, line_number, names);
        header_line = line_number;
        continue;
      }
      if (fields.size() != names.size()) {
        const std::size_t column =
            fields.size() > names.size() ? fields[names.size()].column : line.size() + 1;
        fail(line_number, column,
             "expected " + std::to_string(names.size()) + " fields (t and " +
                 std::to_string(names.size() - 1) + " joints), got " + std::to_string(fields.size()));
      }
      const double t = number(fields[0], line_number, names[0]);
      if (rows > 0 && !(t > values[(rows - 1) * names.size()])) {
        fail(line_number, fields[0].column,
             "time not strictly increasing (" + std::string(fields[0].text) + " after " +
                 number_text(values[(rows - 1) * names.size()]) + ")");
      }
      values.push_back(t);
      for (std::size_t j = 1; j < fields.size(); ++j)
        values.push_back(number(fields[j], line_number, names[j]));
      ++rows;
    }
    if (names.empty()) fail(1, 1, "empty file, expected a header row 't,<joint>,...'");
    if (rows == 0) fail(header_line + 1, 1, "expected data rows after the header");
    const auto n = static_cast<Eigen::Index>(names.size());
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> table(
        values.data(), static_cast<Eigen::Index>(rows), n);
    Run run;
    run.t = table.col(0);
    run.q = table.rightCols(n - 1);
    run.meta.joint_names.assign(names.begin() + 1, names.end());
    return run;
  }

 private:
  void header(const std::vector<Field>& fields, std::size_t line, std::vector<std::string>& names) const {
    if (fields[0].text != "t" && fields[0].text != "time") {
      fail(line, fields[0].column,
           "expected a header row starting with 't' or 'time', got '" + shown(fields[0].text) + "'");
    }
    if (fields.size() < 2) fail(line, fields[0].column, "expected at least one joint column after 't'");
    std::set<std::string_view> seen;
    names.emplace_back("t");
    for (std::size_t j = 1; j < fields.size(); ++j) {
      if (fields[j].text.empty()) fail(line, fields[j].column, "expected a joint name");
      if (!seen.insert(fields[j].text).second) {
        fail(line, fields[j].column, "joint '" + shown(fields[j].text) + "' named twice");
      }
      names.emplace_back(fields[j].text);
    }
  }

  std::string source_;
};

}  // namespace

Run parse_demonstration_csv(std::string_view text, const std::string& source) {
  return Csv(source).parse(text);
}

Run read_demonstration_csv(const std::filesystem::path& path) {
  return parse_demonstration_csv(read_text_file(path), path.string());
}

}  // namespace manip::formats
