#include "twin/io/csv.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>

namespace scantwin::io::detail {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool is_blank(const std::string& s) {
  for (char ch : s)
    if (ch != ' ' && ch != '\t') return false;
  return true;
}

}  // namespace

CsvReader::CsvReader(std::istream& in, std::string name, Metadata* metadata)
    : in_(in), name_(std::move(name)) {
  std::string line;
  while (true) {
    if (!read_line(line)) throw DataError(name_, line_no_, "no header row (file is empty or only comments)");
    if (!line.empty() && line[0] == '#') {
      if (metadata) {
        std::string_view body = trim(std::string_view(line).substr(1));
        const auto colon = body.find(':');
        if (colon == std::string_view::npos)
          metadata->emplace_back(std::string(body), "");
        else
          metadata->emplace_back(std::string(trim(body.substr(0, colon))),
                                 std::string(trim(body.substr(colon + 1))));
      }
      continue;
    }
    if (is_blank(line)) continue;  // blank lines between metadata and header are harmless
    break;
  }
  header_line_ = line_no_;
  split(line);
  std::set<std::string> seen;
  for (const auto& f : fields_) {
    std::string col(trim(f));
    if (col.empty()) throw DataError(name_, header_line_, "empty column name in header");
    if (!seen.insert(col).second) throw DataError(name_, header_line_, "duplicate column '" + col + "'");
    header_.push_back(col);
  }
}

bool CsvReader::read_line(std::string& out) {
  if (!std::getline(in_, out)) return false;
  ++line_no_;
  // A UTF-8 byte order mark (as Excel writes "CSV UTF-8") before the first line is not part of it.
  if (line_no_ == 1 && out.compare(0, 3, "\xEF\xBB\xBF") == 0) out.erase(0, 3);
  if (!out.empty() && out.back() == '\r') out.pop_back();
  if (out.find('\0') != std::string::npos) throw DataError(name_, line_no_, kNulInLine);
  if (out.find('\r') != std::string::npos) throw DataError(name_, line_no_, kCrInLine);
  return true;
}

void CsvReader::split(const std::string& line) {
  fields_.clear();
  std::string_view s(line);
  std::size_t start = 0;
  while (true) {
    const auto comma = s.find(',', start);
    if (comma == std::string_view::npos) {
      fields_.push_back(s.substr(start));
      break;
    }
    fields_.push_back(s.substr(start, comma - start));
    start = comma + 1;
  }
}

std::size_t CsvReader::find(const std::string& column) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == column) return i;
  return std::string::npos;
}

std::size_t CsvReader::require(const std::string& column) const {
  const auto i = find(column);
  if (i == std::string::npos) throw DataError(name_, header_line_, "missing column '" + column + "'");
  return i;
}

bool CsvReader::next() {
  while (true) {
    if (!read_line(buffer_)) return false;  // trailing blank lines are fine
    if (is_blank(buffer_)) {
      if (!pending_blank_) blank_line_ = line_no_;
      pending_blank_ = true;
      continue;
    }
    if (pending_blank_) throw DataError(name_, blank_line_, "blank line inside the data rows");
    if (buffer_[0] == '#') fail("comment line after the header (comments are allowed only before it)");
    split(buffer_);
    if (fields_.size() != header_.size())
      fail("row has " + std::to_string(fields_.size()) + " fields, header has " +
           std::to_string(header_.size()));
    return true;
  }
}

double CsvReader::number(std::size_t index) const {
  const std::string_view text = trim(fields_[index]);
  if (text.empty()) fail("empty value in column '" + header_[index] + "'");
  // std::from_chars: correctly rounded like strtod, locale-independent, no allocation (the error
  // files have ~600,000 values). It does not take a leading '+', which some analysers write.
  std::string_view digits = text;
  if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+') digits.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec == std::errc::result_out_of_range)
    fail("value '" + std::string(text) + "' in column '" + header_[index] + "' is out of the range of a double");
  if (ec != std::errc() || end != digits.data() + digits.size())
    fail("value '" + std::string(text) + "' in column '" + header_[index] + "' is not a number");
  if (!std::isfinite(v)) fail("non-finite value '" + std::string(text) + "' in column '" + header_[index] + "'");
  if (std::abs(v) > kMaxAbsDataValue)
    fail("value '" + std::string(text) + "' in column '" + header_[index] +
         "' is beyond +-1e30: not a physical value in this file's units (and its products would overflow)");
  if (v != 0.0 && std::abs(v) < std::numeric_limits<double>::min())
    fail("value '" + std::string(text) + "' in column '" + header_[index] +
         "' is subnormal (nonzero but below 2.2e-308): write 0 or a normal number");
  return v;
}

long CsvReader::integer(std::size_t index) const {
  const std::string text(trim(fields_[index]));
  if (text.empty()) fail("empty value in column '" + header_[index] + "'");
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || errno == ERANGE)
    fail("value '" + text + "' in column '" + header_[index] + "' is not an integer");
  return v;
}

int CsvReader::decimals(std::size_t index) const {
  const std::string_view text = trim(fields_[index]);
  if (text.find_first_of("eE") != std::string_view::npos) return -1;
  const auto dot = text.find('.');
  if (dot == std::string_view::npos) return 0;
  return static_cast<int>(text.size() - dot - 1);
}

std::string format_number(double value) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  return buf;
}

std::string format_metadata(const Metadata& metadata) {
  std::string out;
  for (const auto& [k, v] : metadata) {
    out += "# " + k + ": " + v + "\n";
  }
  return out;
}

}  // namespace scantwin::io::detail
