// The one CSV reader: files as spreadsheets and scripts write them, and errors that name the file, line and column.
#include "starfix/core/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>

namespace starfix {
namespace {

std::vector<std::vector<std::string>> rows_of(const std::string& text, std::vector<std::size_t>* lines = nullptr,
                                              std::vector<std::string>* header = nullptr) {
  std::istringstream in(text);
  CsvReader csv(in, "t.csv");
  if (header) *header = csv.header();
  std::vector<std::vector<std::string>> out;
  std::vector<std::string> f;
  while (csv.next(f)) {
    out.push_back(f);
    if (lines) lines->push_back(csv.line());
  }
  return out;
}

TEST(Csv, ByteOrderMarkAndWindowsLineEnds) {
  std::vector<std::string> header;
  const auto rows = rows_of("\xEF\xBB\xBFtime_utc,qw\r\n2015-01-01T00:00:00,1\r\n", nullptr, &header);
  ASSERT_EQ(header.size(), 2u);
  EXPECT_EQ(header[0], "time_utc");  // not "\xEF\xBB\xBFtime_utc"
  EXPECT_EQ(header[1], "qw");        // not "qw\r"
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0][1], "1");
  // Before a quoted header (as spreadsheets save "CSV UTF-8"), and a lone 0xEF that is data, not a mark.
  EXPECT_EQ(rows_of("\xEF\xBB\xBF\"time_utc\",\"qw\"\nx,1\n", nullptr, &header).size(), 1u);
  EXPECT_EQ(header[0], "time_utc");
  rows_of(
      "\xEF"
      "a,b\n",
      nullptr, &header);
  EXPECT_EQ(header[0],
            "\xEF"
            "a");
}

TEST(Csv, QuotedFieldsWithCommasQuotesAndLineBreaks) {
  std::vector<std::size_t> lines;
  const auto rows = rows_of("a,b,c\n\"x, y\",\"say \"\"hi\"\"\",3\n\"two\nlines\",  padded  ,\n", &lines);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][0], "x, y");
  EXPECT_EQ(rows[0][1], "say \"hi\"");
  EXPECT_EQ(rows[0][2], "3");
  EXPECT_EQ(rows[1][0], "two\nlines");
  EXPECT_EQ(rows[1][1], "padded");  // spaces around unquoted fields are not data
  ASSERT_EQ(rows[1].size(), 3u);    // a trailing comma is an empty last field
  EXPECT_EQ(rows[1][2], "");
  EXPECT_EQ(lines[0], 2u);
  EXPECT_EQ(lines[1], 3u);  // the line the record starts on
}

TEST(Csv, AQuotedFieldReadsBackAsWritten) {
  const std::string field = "rendered again: \"TRUTH\" table, truncated";
  const auto rows = rows_of("message,n\n" + csv_quoted(field) + ",1\n", nullptr);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0][0], field);
  EXPECT_EQ(rows[0][1], "1");
}

TEST(Csv, BlankAndCommentLinesBetweenRowsAreSkipped) {
  std::vector<std::size_t> lines;
  const auto rows = rows_of("a\n\n# a note\n1\n   \n2\n", &lines);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(lines[0], 4u);
  EXPECT_EQ(lines[1], 6u);
}

TEST(Csv, ErrorsNameFileLineAndColumn) {
  std::istringstream in("a,b\n1,x\n");
  CsvReader csv(in, "t.csv");
  std::vector<std::string> f;
  ASSERT_TRUE(csv.next(f));
  EXPECT_EQ(csv.number(f, 0), 1.0);
  try {
    csv.number(f, 1);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "t.csv:2: column 'b': 'x' is not a finite number");
  }
  try {
    csv.column("c");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "t.csv:1: missing column 'c'");
  }
  std::istringstream open_quote("a\n\"never closed\n");
  CsvReader bad(open_quote, "q.csv");
  EXPECT_THROW(bad.next(f), std::runtime_error);
  std::istringstream empty("");
  EXPECT_THROW(CsvReader(empty, "e.csv"), std::runtime_error);
}

TEST(Csv, NumbersAreFiniteOrNothing) {
  EXPECT_EQ(*parse_finite("+1.5e3"), 1500.0);
  EXPECT_FALSE(parse_finite("nan").has_value());
  EXPECT_FALSE(parse_finite("inf").has_value());
  EXPECT_FALSE(parse_finite("1.5x").has_value());
  EXPECT_FALSE(parse_finite("").has_value());
  EXPECT_EQ(split_csv_line("a, \"b,c\" ,d").size(), 3u);
}

// append_number writes what printf's %.12g (and an ostream under setprecision) writes: the reference is snprintf.
TEST(Csv, NumbersAreWrittenAsPrintfWritesThem) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-40, 40);
  std::vector<double> xs = {0.0,
                            -0.0,
                            1.0,
                            -2.5,
                            1e-320,
                            123456789012.0,
                            1234567890123.0,
                            0.1,
                            2941.330226,
                            std::numeric_limits<double>::max(),
                            std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN()};
  for (int i = 0; i < 20000; ++i) xs.push_back(mantissa(rng) * std::pow(10.0, exponent(rng)));
  for (const int digits : {6, 12, 17}) {
    std::string ours, theirs;
    std::ostringstream os;
    os << std::setprecision(digits);
    for (const double x : xs) {
      append_number(ours, x, digits);
      ours += ',';
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.*g,", digits, x);
      theirs += buf;
      os << x << ',';
    }
    EXPECT_EQ(ours, theirs) << digits << " digits";
    EXPECT_EQ(ours, os.str()) << digits << " digits";
  }
}

}  // namespace
}  // namespace starfix
