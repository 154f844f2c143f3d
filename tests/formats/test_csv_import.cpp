#include <gtest/gtest.h>

#include "manip/error.hpp"
#include "manip/formats/csv_import.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

using test::error_of;

std::string csv_error(const std::string& text) {
  return error_of<FileError>([&] { parse_demonstration_csv(text, "demo.csv"); });
}

TEST(CsvImport, ReadsTimeJointsAndNames) {
  const formats::Run run = parse_demonstration_csv("t,shoulder,elbow\n0,0.1,-0.2\n0.5,1e-3,2\n", "demo.csv");
  EXPECT_EQ(run.meta.joint_names, (std::vector<std::string>{"shoulder", "elbow"}));
  EXPECT_EQ(run.t, (Eigen::Vector2d(0, 0.5)));
  ASSERT_TRUE(run.q);
  EXPECT_EQ(*run.q, (Eigen::Matrix2d() << 0.1, -0.2, 1e-3, 2).finished());
  EXPECT_FALSE(run.x || run.M);
}

TEST(CsvImport, AcceptsSpreadsheetExports) {
  // Byte order mark, CRLF line ends, spaces around fields, a 'time' header, blank lines.
  const formats::Run run =
      parse_demonstration_csv("\xEF\xBB\xBFtime , j1\r\n\r\n 0.0 , 1.5\r\n0.25,\t2.5 \r\n\r\n", "demo.csv");
  EXPECT_EQ(run.meta.joint_names, std::vector<std::string>{"j1"});
  EXPECT_EQ(run.t, (Eigen::Vector2d(0, 0.25)));
  EXPECT_EQ(*run.q, (Eigen::Vector2d(1.5, 2.5)));
}

TEST(CsvImport, RejectsANonNumberWithLineAndColumn) {
  EXPECT_EQ(csv_error("t,j1,j2\n0,1,2\n0.1,1.5,abc\n"),
            "demo.csv:3:9: column 'j2': expected a finite number, got 'abc'");
  EXPECT_EQ(csv_error("t,j1\n0,1x\n"), "demo.csv:2:3: column 'j1': expected a finite number, got '1x'");
}

TEST(CsvImport, RejectsNonFiniteNumbers) {
  EXPECT_EQ(csv_error("t,j1\n0,nan\n"), "demo.csv:2:3: column 'j1': expected a finite number, got 'nan'");
  EXPECT_EQ(csv_error("t,j1\ninf,0\n"), "demo.csv:2:1: column 't': expected a finite number, got 'inf'");
  EXPECT_EQ(csv_error("t,j1\n0,1e999\n"), "demo.csv:2:3: column 'j1': expected a finite number, got '1e999'");
}

TEST(CsvImport, RejectsRowsOfTheWrongLength) {
  EXPECT_EQ(csv_error("t,j1,j2\n0,1,2\n1,2\n"), "demo.csv:3:4: expected 3 fields (t and 2 joints), got 2");
  EXPECT_EQ(csv_error("t,j1\n0,1,2\n"), "demo.csv:2:5: expected 2 fields (t and 1 joints), got 3");
  EXPECT_EQ(csv_error("t,j1\n0,\n"), "demo.csv:2:3: column 'j1': expected a finite number, got ''");
}

TEST(CsvImport, RejectsTimeNotIncreasing) {
  EXPECT_EQ(csv_error("t,j1\n0,1\n0.2,1\n0.2,1\n"),
            "demo.csv:4:1: time not strictly increasing (0.2 after 0.2)");
  EXPECT_EQ(csv_error("t,j1\n0,1\n-1,1\n"), "demo.csv:3:1: time not strictly increasing (-1 after 0)");
}

TEST(CsvImport, RejectsBadHeaders) {
  EXPECT_EQ(csv_error("0,1\n1,2\n"),
            "demo.csv:1:1: expected a header row starting with 't' or 'time', got '0'");
  EXPECT_EQ(csv_error("t\n0\n"), "demo.csv:1:1: expected at least one joint column after 't'");
  EXPECT_EQ(csv_error("t,j1,j1\n0,1,2\n"), "demo.csv:1:6: joint 'j1' named twice");
  EXPECT_EQ(csv_error("t,,j2\n0,1,2\n"), "demo.csv:1:3: expected a joint name");
}

TEST(CsvImport, RejectsEmptyFilesAndMissingRows) {
  EXPECT_EQ(csv_error(""), "demo.csv:1:1: empty file, expected a header row 't,<joint>,...'");
  EXPECT_EQ(csv_error("\n \n"), "demo.csv:1:1: empty file, expected a header row 't,<joint>,...'");
  EXPECT_EQ(csv_error("t,j1\n"), "demo.csv:2:1: expected data rows after the header");
}

TEST(CsvImport, ShowsControlCharactersSafely) {
  EXPECT_EQ(csv_error(std::string("t,j1\n0,\x01\x02\n")),
            "demo.csv:2:3: column 'j1': expected a finite number, got '\\x01\\x02'");
}

TEST(CsvImport, ReadsFilesAndNamesMissingOnes) {
  const test::Scratch scratch;
  test::write_text(scratch / "d.csv", "t,a\n0,1\n");
  EXPECT_EQ(read_demonstration_csv(scratch / "d.csv").q->size(), 1);
  EXPECT_EQ(error_of<FileError>([&] { read_demonstration_csv(scratch / "none.csv"); }),
            (scratch / "none.csv").string() + ": no such file");
}

}  // namespace
}  // namespace manip::formats
