#pragma once
// The one CSV reader of the toolkit (formats/README.md, "CSV files"): a header row of distinct non-empty
// column names, then rows of as many finite decimal numbers. Every CSV a tool takes (demonstrations,
// --path, --q0-file) is read by it, so they accept the same files (spaces and tabs around fields, CRLF
// line ends, a UTF-8 byte order mark, blank lines) and fail with the same "file:line:column: ..." lines.

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace manip::formats {

/// What the header of one kind of CSV file must be, for checks and messages.
struct CsvHeader {
  std::vector<std::string> first;  ///< accepted names of the first column ("t", "time"); empty: any name
  std::string kind = "column";     ///< what the other columns are, in messages ("joint")
  std::size_t min_columns = 1;     ///< at least this many columns in all
};

/// A parsed CSV table: the header's names and the rows of numbers, with where each came from.
class CsvTable {
 public:
  std::vector<std::string> header;    ///< column names, in order
  std::vector<Eigen::VectorXd> rows;  ///< one vector of header.size() finite numbers per data row

  /// "<source>:<line>:<column>" of field `field` of data row `row` (1-based line, character column).
  std::string at(std::size_t row, std::size_t field) const;
  /// "<source>:<line>:<column>" of header field `field`.
  std::string at_header(std::size_t field) const;

 private:
  friend class CsvParser;
  std::string source_;
  std::size_t header_line_ = 0;
  std::vector<std::size_t> header_columns_, lines_, columns_;  // columns_: row-major per field
};

/// The header of a time series (demonstrations: "joint", a --path: "coordinate"): first column 't' or
/// 'time' (read as 't'), then at least one column of `kind`.
CsvHeader time_series_header(std::string kind);
/// Throws FileError "<source>:<line>:<column>: time not strictly increasing (b after a)" at the first
/// row whose column 0 is not greater than the previous row's.
void require_increasing_time(const CsvTable& table);

/// Parses CSV text; throws FileError "<source>:<line>:<column>: <expectation>" for a bad header (per
/// `header`), a row of another length, a field that is not a finite number, or no data row.
CsvTable parse_csv_table(std::string_view text, const std::string& source, const CsvHeader& header = {});
/// Reads and parses a CSV file; throws FileError ("<path>: no such file", ... or as parse_csv_table).
CsvTable read_csv_table(const std::filesystem::path& path, const CsvHeader& header = {});

}  // namespace manip::formats
