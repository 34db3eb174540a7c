#pragma once

#include <cstddef>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace colocate::io {

// A comma-separated file with a header row, read whole into memory.
//
// Columns are found by header name, so their order is free and unknown columns are ignored by
// whoever reads the table. Cells are kept as text and parsed on access, so that every error
// names the source, the line of the file (1-based, the header is line 1) and the column.
// Invariant: every data row has exactly as many cells as the header (checked when parsing).
// Blank lines and lines starting with '#' are skipped. No quoting: fields never contain commas.
class CsvTable {
 public:
  // Reads and parses a file. Throws std::runtime_error when it cannot be read or is malformed.
  static CsvTable ReadFile(const std::string& path);
  // Parses text; `source` names it in error messages (a file name, "stdin", ...).
  static CsvTable Parse(std::string_view text, const std::string& source);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t row_count() const { return rows_.size(); }
  bool HasColumn(std::string_view name) const { return ColumnIndex(name) >= 0; }

  // Throws std::runtime_error listing every missing column.
  void RequireColumns(std::initializer_list<std::string_view> names) const;

  // The cell as a finite double. Throws std::runtime_error naming line and column for a missing
  // column, an empty cell, trailing garbage, NaN or infinity.
  double Number(std::size_t row, std::string_view column) const;
  // The cell as an integer (no fraction). Same errors as Number.
  long Integer(std::size_t row, std::string_view column) const;
  // The cell verbatim (surrounding spaces trimmed).
  const std::string& Text(std::size_t row, std::string_view column) const;
  // Line of the file that holds data row `row`, for error messages of callers.
  std::size_t LineNumber(std::size_t row) const { return line_numbers_.at(row); }
  // "source line N" prefix for error messages about a row.
  std::string Where(std::size_t row) const;

 private:
  int ColumnIndex(std::string_view name) const;
  int RequireColumn(std::string_view name) const;

  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::size_t> line_numbers_;
};

// Writes a CSV file with a header; numbers with enough digits to round-trip a double.
// The file is written to a temporary name and renamed into place, so a crash never leaves a
// half-written output under the final name.
class CsvWriter {
 public:
  explicit CsvWriter(std::vector<std::string> header);
  // Appends a row of numbers; throws std::invalid_argument if its size differs from the header.
  void AddRow(const std::vector<double>& values);
  // Appends a row of preformatted cells; same size rule.
  void AddTextRow(const std::vector<std::string>& cells);
  std::string ToString() const;
  // Throws std::runtime_error when the file cannot be written.
  void WriteFile(const std::string& path) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

// Bounds on what the readers accept, so that a wrong input (/dev/zero, a binary file, a header
// of 200,000 columns) is refused quickly instead of filling memory.
inline constexpr std::size_t kMaxInputBytes = 256u << 20;  // a whole input file
inline constexpr std::size_t kMaxLineBytes = 64u << 10;    // one CSV line
inline constexpr std::size_t kMaxColumns = 1024;           // CSV header columns

// Writes `contents` to `path` so that a crash leaves either the old file or the new one, whole:
// a unique temporary file in the target's directory, fsync, rename over the target, fsync of
// the directory. A symbolic link is followed (its target is replaced, the link kept). A target
// that exists and is not a regular file (a device such as /dev/null, a pipe) is written
// directly, never renamed over; a directory is refused. Throws std::runtime_error naming the
// path on failure.
void WriteFileAtomically(const std::string& path, const std::string& contents);

// Reads a whole file of at most max_bytes (default kMaxInputBytes); "-" reads standard input.
// Throws std::runtime_error naming the path for a missing or unreadable file, a directory, or a
// file (or stream, such as /dev/zero) larger than the bound.
std::string ReadWholeFile(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

// Formats a double so that it parses back to the same value ("%.17g", trimmed).
std::string FormatNumber(double value);

}  // namespace colocate::io
