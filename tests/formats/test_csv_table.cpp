// The one CSV reader (csv_table.hpp): tables of any header (a --q0-file's joint names, a --path's
// t,x,y), the same accepted spellings and the same file:line:column errors as the demonstrations.

#include <gtest/gtest.h>

#include "manip/error.hpp"
#include "manip/formats/csv_table.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

using test::error_of;

std::string table_error(const std::string& text, const CsvHeader& header = {}) {
  return error_of<FileError>([&] { parse_csv_table(text, "q0.csv", header); });
}

TEST(CsvTable, ReadsHeaderAndRowsWithTheirLocations) {
  // A byte order mark, CRLF, blank lines, spaces and tabs around fields, as spreadsheets write them.
  const CsvTable table = parse_csv_table("\xEF\xBB\xBFj1, j2\r\n\r\n 0.5,\t-1e-3\r\n2,3\r\n", "q0.csv");
  EXPECT_EQ(table.header, (std::vector<std::string>{"j1", "j2"}));
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[0], Eigen::Vector2d(0.5, -1e-3));
  EXPECT_EQ(table.rows[1], Eigen::Vector2d(2, 3));
  EXPECT_EQ(table.at(0, 1), "q0.csv:3:7");
  EXPECT_EQ(table.at(1, 0), "q0.csv:4:1");
  EXPECT_EQ(table.at_header(1), "q0.csv:1:5");
}

TEST(CsvTable, RefusesWithLineAndColumn) {
  EXPECT_EQ(table_error("j1,j2\n0,x\n"), "q0.csv:2:3: column 'j2': expected a finite number, got 'x'");
  EXPECT_EQ(table_error("j1,j2\n0\n"), "q0.csv:2:2: expected 2 fields, got 1");
  EXPECT_EQ(table_error("j1,j1\n0,1\n"), "q0.csv:1:4: column 'j1' named twice");
  EXPECT_EQ(table_error(""), "q0.csv:1:1: empty file, expected a header row");
  EXPECT_EQ(table_error("j1\n"), "q0.csv:2:1: expected data rows after the header");
}

TEST(CsvTable, HeaderRulesOfAKindOfFile) {
  const CsvHeader path = time_series_header("coordinate");
  const CsvTable table = parse_csv_table("time,x,y\n0,1,2\n", "path.csv", path);
  EXPECT_EQ(table.header, (std::vector<std::string>{"t", "x", "y"})) << "'time' is read as 't'";
  EXPECT_EQ(table_error("x,y\n0,1\n", path),
            "q0.csv:1:1: expected a header row starting with 't' or 'time', got 'x'");
  EXPECT_EQ(table_error("t\n0\n", path), "q0.csv:1:1: expected at least one coordinate column after 't'");
  EXPECT_EQ(table_error("t,x\n0,1,2\n", path), "q0.csv:2:5: expected 2 fields (t and 1 coordinates), got 3");
  const CsvTable uneven = parse_csv_table("t,x\n0,1\n 0.5,1\n0.5,2\n", "path.csv", path);
  EXPECT_EQ(error_of<FileError>([&] { require_increasing_time(uneven); }),
            "path.csv:4:1: time not strictly increasing (0.5 after 0.5)");
}

TEST(CsvTable, ReadsFilesAndNamesMissingOnes) {
  const test::Scratch scratch;
  test::write_text(scratch / "q0.csv", "j1\n0.25\n");
  EXPECT_EQ(read_csv_table(scratch / "q0.csv").rows.at(0)(0), 0.25);
  EXPECT_EQ(error_of<FileError>([&] { read_csv_table(scratch / "none.csv"); }),
            (scratch / "none.csv").string() + ": no such file");
}

}  // namespace
}  // namespace manip::formats
