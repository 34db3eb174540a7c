#include "clients/io/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace colocate::io {
namespace {

std::string Trim(std::string_view s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string_view::npos) return {};
  const auto end = s.find_last_not_of(" \t\r");
  return std::string(s.substr(begin, end - begin + 1));
}

std::vector<std::string> SplitCells(std::string_view line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(
        Trim(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

}  // namespace

CsvTable CsvTable::ReadFile(const std::string& path) { return Parse(ReadWholeFile(path), path); }

CsvTable CsvTable::Parse(std::string_view text, const std::string& source) {
  CsvTable table;
  table.source_ = source;
  std::size_t line_number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto newline = text.find('\n', pos);
    const std::string_view line =
        text.substr(pos, newline == std::string_view::npos ? text.npos : newline - pos);
    pos = newline == std::string_view::npos ? text.size() + 1 : newline + 1;
    ++line_number;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    std::vector<std::string> cells = SplitCells(trimmed);
    if (table.header_.empty()) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (cells[i].empty()) {
          throw std::runtime_error(source + " line " + std::to_string(line_number) +
                                   ": header column " + std::to_string(i + 1) + " is empty");
        }
        for (std::size_t j = 0; j < i; ++j) {
          if (cells[j] == cells[i]) {
            throw std::runtime_error(source + " line " + std::to_string(line_number) +
                                     ": header names column '" + cells[i] + "' twice");
          }
        }
      }
      table.header_ = std::move(cells);
      continue;
    }
    if (cells.size() != table.header_.size()) {
      throw std::runtime_error(source + " line " + std::to_string(line_number) + ": " +
                               std::to_string(cells.size()) + " columns, the header has " +
                               std::to_string(table.header_.size()));
    }
    table.rows_.push_back(std::move(cells));
    table.line_numbers_.push_back(line_number);
  }
  if (table.header_.empty()) throw std::runtime_error(source + ": no header row");
  return table;
}

int CsvTable::ColumnIndex(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int CsvTable::RequireColumn(std::string_view name) const {
  const int index = ColumnIndex(name);
  if (index < 0) {
    throw std::runtime_error(source_ + ": missing column '" + std::string(name) + "'");
  }
  return index;
}

void CsvTable::RequireColumns(std::initializer_list<std::string_view> names) const {
  std::string missing;
  for (const auto name : names) {
    if (!HasColumn(name)) missing += (missing.empty() ? "'" : ", '") + std::string(name) + "'";
  }
  if (!missing.empty()) throw std::runtime_error(source_ + ": missing column(s) " + missing);
}

std::string CsvTable::Where(std::size_t row) const {
  return source_ + " line " + std::to_string(LineNumber(row));
}

const std::string& CsvTable::Text(std::size_t row, std::string_view column) const {
  return rows_.at(row).at(static_cast<std::size_t>(RequireColumn(column)));
}

double CsvTable::Number(std::size_t row, std::string_view column) const {
  const std::string& cell = Text(row, column);
  const std::string where = Where(row) + ", column '" + std::string(column) + "'";
  if (cell.empty()) throw std::runtime_error(where + ": empty cell");
  // std::from_chars: plain decimal or exponent forms only (no hex, no locale decimal point).
  double value = 0.0;
  const char* first = cell.data();
  const char* last = cell.data() + cell.size();
  if (*first == '+') ++first;  // from_chars refuses a leading '+'
  const auto [end, error] = std::from_chars(first, last, value);
  if (error == std::errc::result_out_of_range) {
    throw std::runtime_error(where + ": '" + cell + "' is not a finite number");
  }
  if (error != std::errc() || end != last) {
    throw std::runtime_error(where + ": '" + cell + "' is not a number");
  }
  if (!std::isfinite(value)) {
    throw std::runtime_error(where + ": '" + cell + "' is not a finite number");
  }
  return value;
}

long CsvTable::Integer(std::size_t row, std::string_view column) const {
  const double value = Number(row, column);
  if (value != std::floor(value) || std::abs(value) > 1e15) {
    throw std::runtime_error(Where(row) + ", column '" + std::string(column) + "': '" +
                             Text(row, column) + "' is not an integer");
  }
  return static_cast<long>(value);
}

CsvWriter::CsvWriter(std::vector<std::string> header) : header_(std::move(header)) {}

void CsvWriter::AddRow(const std::vector<double>& values) {
  std::vector<std::string> cells;
  cells.reserve(values.size());
  for (const double v : values) cells.push_back(FormatNumber(v));
  AddTextRow(cells);
}

void CsvWriter::AddTextRow(const std::vector<std::string>& cells) {
  if (cells.size() != header_.size()) {
    throw std::invalid_argument("CsvWriter: row of " + std::to_string(cells.size()) +
                                " cells, header has " + std::to_string(header_.size()));
  }
  rows_.push_back(cells);
}

std::string CsvWriter::ToString() const {
  std::ostringstream out;
  auto write_line = [&out](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) out << (i ? "," : "") << cells[i];
    out << '\n';
  };
  write_line(header_);
  for (const auto& row : rows_) write_line(row);
  return out.str();
}

void CsvWriter::WriteFile(const std::string& path) const { WriteFileAtomically(path, ToString()); }

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temporary);
    out << contents;
    out.flush();
    if (!out) throw std::runtime_error("write failed for " + temporary);
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw std::runtime_error("cannot rename " + temporary + " to " + path);
  }
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) throw std::runtime_error("read failed for " + path);
  return contents.str();
}

std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  // Prefer the shortest form that still round-trips.
  for (int precision = 6; precision < 17; ++precision) {
    char shorter[32];
    std::snprintf(shorter, sizeof shorter, "%.*g", precision, value);
    if (std::strtod(shorter, nullptr) == value) return shorter;
  }
  return buffer;
}

}  // namespace colocate::io
