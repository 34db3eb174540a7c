#include "clients/cli/acquire_world_journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "clients/io/csv_table.hpp"

namespace colocate::cli {

std::string DefaultWorldJournal(const std::string& session) {
  std::string name = session;
  for (char& c : name) {
    const bool plain =
        std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
    if (!plain) c = '_';
  }
  return "colocate-acquire-" + name + ".world-holds.csv";
}

void AppendWorldHold(const std::string& path, std::int64_t seq, int hold,
                     const std::array<double, 6>& psi_rad) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("--journal " + path + ": " + std::strerror(errno));
  std::ostringstream row;
  if (::lseek(fd, 0, SEEK_END) == 0) {
    row << "seq,hold,psi1_rad,psi2_rad,psi3_rad,psi4_rad,psi5_rad,psi6_rad\n";
  }
  row.precision(17);
  row << seq << "," << hold;
  for (const double v : psi_rad) row << "," << v;
  row << "\n";
  const std::string text = row.str();
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                  ::fsync(fd) == 0;
  const std::string reason = std::strerror(errno);
  ::close(fd);
  if (!ok) throw std::runtime_error("--journal " + path + ": cannot write: " + reason);
}

std::vector<std::array<double, 6>> RestoreWorldHolds(const std::string& path, std::int64_t seq) {
  std::vector<std::array<double, 6>> holds;
  if (!std::ifstream(path).good()) return holds;
  const io::CsvTable table = io::CsvTable::ReadFile(path);
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    if (table.Integer(r, "seq") != seq ||
        table.Integer(r, "hold") != static_cast<long>(holds.size())) {
      continue;
    }
    std::array<double, 6> psi{};
    for (std::size_t j = 0; j < 6; ++j) {
      psi[j] = table.Number(r, "psi" + std::to_string(j + 1) + "_rad");
    }
    holds.push_back(psi);
    if (holds.size() == 2) break;  // the third hold makes the sample
  }
  return holds;
}

}  // namespace colocate::cli
