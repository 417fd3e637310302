// Internal: a strict, small CSV reader/writer for the data files (data-formats.md "CSV conventions").
// Not part of the public io API (use data_files.h).
#pragma once

#include <cstddef>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "twin/io/data_files.h"

namespace scantwin::io::detail {

// The message for a line with a NUL byte (a number would end at it silently in C string functions, and
// the message printed with it would be cut).
inline constexpr const char* kNulInLine = "NUL byte in the line (not a text file?)";
// The message for a carriage return inside a line: a file with CR-only line ends (classic Mac OS)
// reads as one line; it is refused rather than guessed at.
inline constexpr const char* kCrInLine =
    "carriage return (CR) inside the line: CR-only line ends are not accepted (save with LF or CR LF line ends)";

// One header + data rows, read line by line. Metadata `# key: value` lines before the header are kept.
class CsvReader {
 public:
  CsvReader(std::istream& in, std::string name, Metadata* metadata);

  // Index of a required column; throws DataError at the header line if absent.
  std::size_t require(const std::string& column) const;
  // Index of an optional column or npos.
  std::size_t find(const std::string& column) const;

  // Next data row; false at end of file. Fields are views into an internal buffer valid until the
  // next call. Rejects rows whose width differs from the header and blank lines inside the data.
  bool next();
  std::size_t line() const { return line_no_; }
  std::string_view field(std::size_t index) const { return fields_[index]; }

  // Parses field `index` as a finite double; DataError naming the column otherwise.
  double number(std::size_t index) const;
  // Parses field `index` as an integer (no fraction, no exponent).
  long integer(std::size_t index) const;
  // Digits after the decimal point of field `index` (-1 when in exponent notation).
  int decimals(std::size_t index) const;

  [[noreturn]] void fail(const std::string& problem) const { throw DataError(name_, line_no_, problem); }
  [[noreturn]] void fail_at(std::size_t line, const std::string& problem) const {
    throw DataError(name_, line, problem);
  }
  const std::string& name() const { return name_; }

 private:
  bool read_line(std::string& out);
  void split(const std::string& line);

  std::istream& in_;
  std::string name_;
  std::vector<std::string> header_;
  std::size_t header_line_ = 0;
  std::size_t line_no_ = 0;
  std::string buffer_;
  std::vector<std::string_view> fields_;
  bool pending_blank_ = false;
  std::size_t blank_line_ = 0;
};

// "%.17g" of a double.
std::string format_number(double value);
// Metadata lines "# key: value\n".
std::string format_metadata(const Metadata& metadata);

}  // namespace scantwin::io::detail
