#include "clients/io/csv_table.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace colocate::io {
namespace {

std::string Trim(std::string_view s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string_view::npos) return {};
  const auto end = s.find_last_not_of(" \t\r");
  return std::string(s.substr(begin, end - begin + 1));
}

// A cell as an error message quotes it: whole when short, else its start and its length.
std::string Quoted(const std::string& cell) {
  constexpr std::size_t kShown = 40;
  if (cell.size() <= kShown) return "'" + cell + "'";
  return "'" + cell.substr(0, kShown) + "...' (" + std::to_string(cell.size()) + " bytes)";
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

CsvTable CsvTable::ReadFile(const std::string& path) {
  return Parse(ReadWholeFile(path), path == "-" ? "standard input" : path);
}

CsvTable CsvTable::Parse(std::string_view text, const std::string& source) {
  CsvTable table;
  table.source_ = source;
  std::size_t line_number = 0;
  // A UTF-8 byte-order mark (what some spreadsheet programs write first) is not part of the
  // first column's name.
  constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
  std::size_t pos =
      text.substr(0, kByteOrderMark.size()) == kByteOrderMark ? kByteOrderMark.size() : 0;
  while (pos <= text.size()) {
    // Lines end with LF, CR LF or a lone CR (old Mac files).
    const auto newline = text.find_first_of("\r\n", pos);
    const std::string_view line =
        text.substr(pos, newline == std::string_view::npos ? text.npos : newline - pos);
    pos = newline == std::string_view::npos ? text.size() + 1
          : text[newline] == '\r' && newline + 1 < text.size() && text[newline + 1] == '\n'
              ? newline + 2
              : newline + 1;
    ++line_number;
    if (line.size() > kMaxLineBytes) {
      throw std::runtime_error(source + " line " + std::to_string(line_number) + ": " +
                               std::to_string(line.size()) + " bytes, longer than a line may be (" +
                               std::to_string(kMaxLineBytes) + ")");
    }
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    std::vector<std::string> cells = SplitCells(trimmed);
    if (table.header_.empty()) {
      if (cells.size() > kMaxColumns) {
        throw std::runtime_error(source + " line " + std::to_string(line_number) + ": header of " +
                                 std::to_string(cells.size()) + " columns (at most " +
                                 std::to_string(kMaxColumns) + ")");
      }
      std::unordered_set<std::string> seen;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (cells[i].empty()) {
          throw std::runtime_error(source + " line " + std::to_string(line_number) +
                                   ": header column " + std::to_string(i + 1) + " is empty");
        }
        if (!seen.insert(cells[i]).second) {
          throw std::runtime_error(source + " line " + std::to_string(line_number) +
                                   ": header names column " + Quoted(cells[i]) + " twice");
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
  if (error == std::errc::result_out_of_range && end == last) {
    // Too large, or too small to be told from zero: say which.
    const double rough = std::strtod(cell.c_str(), nullptr);
    const bool tiny = std::abs(rough) < 1.0;
    throw std::runtime_error(
        where + ": " + Quoted(cell) +
        (tiny ? " is too small to represent (its magnitude is below 1e-308; write 0)"
              : " is too large to represent (its magnitude is above 1.8e308)"));
  }
  if (error != std::errc() || end != last) {
    throw std::runtime_error(where + ": " + Quoted(cell) + " is not a number");
  }
  if (!std::isfinite(value)) {
    throw std::runtime_error(where + ": " + Quoted(cell) + " is not a finite number");
  }
  return value;
}

long CsvTable::Integer(std::size_t row, std::string_view column) const {
  const double value = Number(row, column);
  if (value != std::floor(value) || std::abs(value) > 1e15) {
    throw std::runtime_error(Where(row) + ", column '" + std::string(column) +
                             "': " + Quoted(Text(row, column)) + " is not an integer");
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

namespace {

void WriteAll(int fd, const std::string& contents, const std::string& path) {
  std::size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("write failed for " + path + ": " + std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
}

std::string DirectoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// The descriptor a path names when it is one of the process's own streams: /dev/stdout,
// /dev/stderr, /dev/fd/N, /proc/self/fd/N. Written to as they are (a pipe, or a file opened
// with >> whose appended contents a rename would lose); -1 for any other path.
int OwnDescriptor(const std::string& path) {
  if (path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (const std::string prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    if (path.rfind(prefix, 0) != 0 || path.size() == prefix.size()) continue;
    const std::string digits = path.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) return -1;
    return std::stoi(digits);
  }
  return -1;
}

// The process's umask, read without changing it (umask(2) would, for every thread).
mode_t CurrentUmask() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Umask:", 0) == 0)
      return static_cast<mode_t>(std::stoul(line.substr(6), nullptr, 8));
  }
  return 022;
}

void WriteToOpened(const std::string& path, int flags, const std::string& contents) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  try {
    WriteAll(fd, contents, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  if (const int own = OwnDescriptor(path); own >= 0) {
    WriteAll(own, contents, path);
    return;
  }
  std::string target = path;
  struct stat info {};
  if (::lstat(path.c_str(), &info) == 0 && S_ISLNK(info.st_mode)) {
    // Replace what the link points at, keep the link.
    char* resolved = ::realpath(path.c_str(), nullptr);
    if (resolved == nullptr) {
      throw std::runtime_error("cannot write " + path + ": a link to a missing file");
    }
    target = resolved;
    std::free(resolved);
  }
  bool existed = false;
  mode_t mode = 0666 & ~CurrentUmask();
  if (::stat(target.c_str(), &info) == 0) {
    if (S_ISDIR(info.st_mode)) throw std::runtime_error("cannot write " + path + ": a directory");
    if (!S_ISREG(info.st_mode)) {
      // A device or a pipe: written as it is, never replaced by a regular file.
      WriteToOpened(target, O_WRONLY, contents);
      return;
    }
    existed = true;
    mode = info.st_mode & 07777;  // the file keeps its permissions
  }
  std::string temporary = target + ".tmp.XXXXXX";
  const int fd = ::mkstemp(temporary.data());
  if (fd < 0) throw std::runtime_error("cannot write " + temporary + ": " + std::strerror(errno));
  try {
    WriteAll(fd, contents, temporary);
    // mkstemp makes the file 0600: give it the target's mode, or the usual 0666 less the umask.
    if (::fchmod(fd, mode) != 0 && existed) {
      throw std::runtime_error("cannot set the mode of " + temporary + ": " + std::strerror(errno));
    }
    if (::fsync(fd) != 0) {
      throw std::runtime_error("cannot sync " + temporary + ": " + std::strerror(errno));
    }
  } catch (...) {
    ::close(fd);
    ::unlink(temporary.c_str());
    throw;
  }
  ::close(fd);
  if (std::rename(temporary.c_str(), target.c_str()) != 0) {
    const int e = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot rename " + temporary + " to " + target + ": " +
                             std::strerror(e));
  }
  // The rename itself is durable only once the directory is (some file systems cannot sync a
  // directory: EINVAL, and there nothing more can be done).
  const int dir = ::open(DirectoryOf(target).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0) throw std::runtime_error("cannot open the directory of " + target);
  const int synced = ::fsync(dir);
  const int e = errno;
  ::close(dir);
  if (synced != 0 && e != EINVAL) {
    throw std::runtime_error("cannot sync the directory of " + target + ": " + std::strerror(e));
  }
}

std::string ReadWholeFile(const std::string& path, std::size_t max_bytes) {
  const bool standard_input = path == "-";
  struct stat info {};
  if (!standard_input && ::stat(path.c_str(), &info) != 0) {
    throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  }
  if (!standard_input && S_ISDIR(info.st_mode)) {
    throw std::runtime_error("cannot read " + path + ": a directory");
  }
  if (!standard_input && S_ISREG(info.st_mode) &&
      static_cast<std::size_t>(info.st_size) > max_bytes) {
    throw std::runtime_error("cannot read " + path + ": " + std::to_string(info.st_size) +
                             " bytes, more than an input may be (" + std::to_string(max_bytes) +
                             ")");
  }
  // "-" is standard input (a duplicate, so that closing it leaves the process's own open),
  // which one process can read only once.
  static std::atomic<bool> standard_input_read{false};
  if (standard_input && standard_input_read.exchange(true)) {
    throw std::runtime_error(
        "standard input (-) was already read for another input of this command: give a file");
  }
  const int fd = standard_input ? ::fcntl(STDIN_FILENO, F_DUPFD_CLOEXEC, 0)
                                : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw std::runtime_error("cannot open " +
                             (standard_input ? std::string("standard input") : path) + ": " +
                             std::strerror(errno));
  }
  // Streams (/dev/zero, a pipe) have no size: read in chunks up to the bound.
  std::string contents;
  std::vector<char> chunk(1 << 20);
  while (true) {
    const ssize_t n = ::read(fd, chunk.data(), chunk.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw std::runtime_error("read failed for " + path + ": " + std::strerror(e));
    }
    if (n == 0) break;
    contents.append(chunk.data(), static_cast<std::size_t>(n));
    if (contents.size() > max_bytes) {
      ::close(fd);
      throw std::runtime_error("cannot read " + path + ": more than an input may be (" +
                               std::to_string(max_bytes) + " bytes)");
    }
  }
  ::close(fd);
  return contents;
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
