#pragma once
// CSV as spreadsheets and scripts write it, read in one place: a UTF-8 byte-order mark, CRLF or LF line ends,
// fields in double quotes (with "" for a quote, and commas or line breaks inside), spaces around unquoted fields,
// blank lines and '#' comment lines between rows. The first row is the header.
#include <cstddef>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace starfix {

class CsvReader {
 public:
  // name: the file's name in messages ("name:line: ...").
  CsvReader(std::istream& in, std::string name);

  const std::vector<std::string>& header() const { return header_; }
  // The column's index, or none.
  std::optional<std::size_t> find(const std::string& column) const;
  // The column's index; throws std::runtime_error "name:1: missing column 'c'" when absent.
  std::size_t column(const std::string& column) const;

  // The next data row (false at the end). line() is the 1-based line on which it starts.
  bool next(std::vector<std::string>& fields);
  std::size_t line() const { return row_line_; }

  // "name:line" of the last row, for messages.
  std::string where() const;
  // The field as a finite number; throws std::runtime_error naming the file, line and column otherwise.
  double number(const std::vector<std::string>& fields, std::size_t column) const;
  long long integer(const std::vector<std::string>& fields, std::size_t column) const;

 private:
  bool read_record(std::vector<std::string>& fields);
  std::istream& in_;
  std::string name_;
  std::vector<std::string> header_;
  std::map<std::string, std::size_t> index_;
  std::size_t line_ = 0, row_line_ = 0;
};

// Splits one line (no line breaks inside quotes) the way CsvReader does.
std::vector<std::string> split_csv_line(const std::string& line);

// A field as CsvReader reads it back: in double quotes, with "" for a quote.
std::string csv_quoted(const std::string& field);

// Appends x as printf's %.<digits>g writes it (and an ostream under setprecision(digits)), by std::to_chars: the
// same bytes, ~10x faster than an ostream for the large CSV outputs (truth.csv: half a million numbers).
void append_number(std::string& out, double x, int digits);

// The text as a finite double (a leading '+' allowed), or none.
std::optional<double> parse_finite(const std::string& text);

}  // namespace starfix
