#include "starfix/core/csv.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace starfix {
namespace {

void trim(std::string& s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && (s[b] == ' ' || s[b] == '\t')) ++b;
  s.erase(0, b);
}

// Splits `text` into fields; returns false when a quoted field is still open at its end (the record goes on
// on the next line).
bool split_into(const std::string& text, std::vector<std::string>& fields, bool& in_quotes, std::string& cell,
                bool& quoted) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_quotes) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        in_quotes = false;
      } else {
        cell += c;
      }
    } else if (c == '"' && !quoted && cell.find_first_not_of(" \t") == std::string::npos) {
      in_quotes = quoted = true;
      cell.clear();
    } else if (c == ',') {
      if (!quoted) trim(cell);
      fields.push_back(cell);
      cell.clear();
      quoted = false;
    } else if (!(quoted && (c == ' ' || c == '\t' || c == '\r'))) {
      cell += c;
    }
  }
  if (in_quotes) return false;
  if (!quoted) trim(cell);
  fields.push_back(cell);
  cell.clear();
  quoted = false;
  return true;
}

}  // namespace

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> fields;
  bool in_quotes = false, quoted = false;
  std::string cell;
  split_into(line, fields, in_quotes, cell, quoted);
  return fields;
}

std::optional<double> parse_finite(const std::string& text) {
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (b == e || ec != std::errc() || ptr != e || !std::isfinite(v)) return std::nullopt;
  return v;
}

CsvReader::CsvReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {
  // A byte-order mark (spreadsheets write one) goes before the header is parsed: it may precede a quote.
  if (in_.peek() == 0xEF) {
    char bom[3] = {};
    in_.read(bom, 3);
    if (in_.gcount() != 3 || std::string_view(bom, 3) != "\xEF\xBB\xBF") {
      in_.clear();
      in_.seekg(0);
    }
  }
  if (!read_record(header_)) throw std::runtime_error(name_ + ":1: empty file (expected a header line)");
  for (std::size_t k = 0; k < header_.size(); ++k) index_.emplace(header_[k], k);
}

bool CsvReader::read_record(std::vector<std::string>& fields) {
  fields.clear();
  std::string text, cell;
  bool in_quotes = false, quoted = false, started = false;
  while (std::getline(in_, text)) {
    ++line_;
    if (!started) {
      std::string t = text;
      trim(t);
      if (t.empty() || t[0] == '#') continue;  // blank and comment lines between records
      started = true;
      row_line_ = line_;
    } else {
      cell += '\n';  // a line break inside quotes
    }
    if (split_into(text, fields, in_quotes, cell, quoted)) return true;
  }
  if (in_quotes) throw std::runtime_error(name_ + ":" + std::to_string(row_line_) + ": unterminated quoted field");
  return false;
}

std::optional<std::size_t> CsvReader::find(const std::string& column) const {
  const auto it = index_.find(column);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::size_t CsvReader::column(const std::string& c) const {
  if (const auto k = find(c)) return *k;
  throw std::runtime_error(name_ + ":1: missing column '" + c + "'");
}

bool CsvReader::next(std::vector<std::string>& fields) {
  return read_record(fields);
}

std::string CsvReader::where() const {
  return name_ + ":" + std::to_string(row_line_);
}

double CsvReader::number(const std::vector<std::string>& fields, std::size_t column) const {
  const std::string text = column < fields.size() ? fields[column] : std::string();
  if (const auto v = parse_finite(text)) return *v;
  throw std::runtime_error(where() + ": column '" + header_.at(column) + "': '" + text + "' is not a finite number");
}

long long CsvReader::integer(const std::vector<std::string>& fields, std::size_t column) const {
  const std::string text = column < fields.size() ? fields[column] : std::string();
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size())
    throw std::runtime_error(where() + ": column '" + header_.at(column) + "': '" + text + "' is not an integer");
  return v;
}

void append_number(std::string& out, double x, int digits) {
  char buf[32];  // %.17g of any double is at most 24 characters
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, digits);
  if (ec != std::errc{}) throw std::logic_error("append_number: no room for the number");
  out.append(buf, end);
}

std::string csv_quoted(const std::string& field) {
  std::string out = "\"";
  for (const char c : field) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace starfix
