#include "manip/formats/csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "manip/error.hpp"
#include "manip/formats/text_file.hpp"
#include "manip/number_text.hpp"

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

std::string location(const std::string& source, std::size_t line, std::size_t column) {
  return source + ":" + std::to_string(line) + ":" + std::to_string(column);
}

}  // namespace

class CsvParser {
 public:
  CsvParser(std::string source, const CsvHeader& header) : spec_(header) {
    table_.source_ = std::move(source);
  }

  [[noreturn]] void fail(std::size_t line, std::size_t column, const std::string& expectation) const {
    throw FileError(location(table_.source_, line, column) + ": " + expectation);
  }

  CsvTable parse(std::string_view text) {
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 byte order mark
    std::size_t line_number = 0, start = 0;
    while (start <= text.size()) {
      const std::size_t newline = text.find('\n', start);
      std::string_view line =
          text.substr(start, newline == std::string_view::npos ? text.npos : newline - start);
      start = newline == std::string_view::npos ? text.size() + 1 : newline + 1;
      ++line_number;
      if (line.ends_with('\r')) line.remove_suffix(1);
      if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
      const std::vector<Field> fields = split(line);
      if (table_.header.empty()) {
        header(fields, line_number);
      } else {
        row(fields, line_number, line.size());
      }
    }
    if (table_.header.empty()) {
      fail(1, 1,
           "empty file, expected a header row" +
               (spec_.first.empty() ? std::string()
                                    : " '" + spec_.first.front() + ",<" + spec_.kind + ">,...'"));
    }
    if (table_.rows.empty()) fail(table_.header_line_ + 1, 1, "expected data rows after the header");
    return std::move(table_);
  }

 private:
  void header(const std::vector<Field>& fields, std::size_t line) {
    const auto& first = spec_.first;
    if (!first.empty() && std::find(first.begin(), first.end(), fields[0].text) == first.end()) {
      std::string names;
      for (std::size_t i = 0; i < first.size(); ++i)
        names += (i == 0 ? "'" : i + 1 == first.size() ? " or '" : ", '") + first[i] + "'";
      fail(line, fields[0].column,
           "expected a header row starting with " + names + ", got '" + shown(fields[0].text) + "'");
    }
    if (fields.size() < spec_.min_columns) {
      const std::size_t more = spec_.min_columns - (first.empty() ? 0 : 1);
      fail(line, fields[0].column,
           "expected at least " + (more == 1 ? std::string("one") : std::to_string(more)) + " " + spec_.kind +
               " column" + (more == 1 ? "" : "s") + (first.empty() ? "" : " after '" + first.front() + "'"));
    }
    std::set<std::string_view> seen;
    for (std::size_t j = 0; j < fields.size(); ++j) {
      const bool named_first = j == 0 && !first.empty();
      if (fields[j].text.empty()) fail(line, fields[j].column, "expected a " + spec_.kind + " name");
      if (!seen.insert(fields[j].text).second) {
        fail(line, fields[j].column, spec_.kind + " '" + shown(fields[j].text) + "' named twice");
      }
      table_.header.emplace_back(named_first ? first.front() : std::string(fields[j].text));
      table_.header_columns_.push_back(fields[j].column);
    }
    table_.header_line_ = line;
  }

  void row(const std::vector<Field>& fields, std::size_t line, std::size_t length) {
    const std::size_t n = table_.header.size();
    if (fields.size() != n) {
      const std::size_t column = fields.size() > n ? fields[n].column : length + 1;
      fail(line, column,
           "expected " + std::to_string(n) + " fields" +
               (spec_.first.empty() ? std::string()
                                    : " (" + spec_.first.front() + " and " + std::to_string(n - 1) + " " +
                                          spec_.kind + "s)") +
               ", got " + std::to_string(fields.size()));
    }
    Eigen::VectorXd values(static_cast<Eigen::Index>(n));
    for (std::size_t j = 0; j < n; ++j) {
      const Field& f = fields[j];
      double value = 0;
      const char* end = f.text.data() + f.text.size();
      const auto [ptr, ec] = std::from_chars(f.text.data(), end, value);
      if (f.text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
        fail(line, f.column,
             "column '" + table_.header[j] + "': expected a finite number, got '" + shown(f.text) + "'");
      }
      values(static_cast<Eigen::Index>(j)) = value;
      table_.columns_.push_back(f.column);
    }
    table_.rows.push_back(std::move(values));
    table_.lines_.push_back(line);
  }

  const CsvHeader& spec_;
  CsvTable table_;
};

std::string CsvTable::at(std::size_t row, std::size_t field) const {
  return location(source_, lines_.at(row), columns_.at(row * header.size() + field));
}

std::string CsvTable::at_header(std::size_t field) const {
  return location(source_, header_line_, header_columns_.at(field));
}

CsvHeader time_series_header(std::string kind) { return {{"t", "time"}, std::move(kind), 2}; }

void require_increasing_time(const CsvTable& table) {
  for (std::size_t i = 1; i < table.rows.size(); ++i) {
    const double before = table.rows[i - 1](0), now = table.rows[i](0);
    if (!(now > before)) {
      throw FileError(table.at(i, 0) + ": time not strictly increasing (" + number_text(now) + " after " +
                      number_text(before) + ")");
    }
  }
}

CsvTable parse_csv_table(std::string_view text, const std::string& source, const CsvHeader& header) {
  return CsvParser(source, header).parse(text);
}

CsvTable read_csv_table(const std::filesystem::path& path, const CsvHeader& header) {
  return parse_csv_table(read_text_file(path), path.string(), header);
}

}  // namespace manip::formats
