#include "calib/phantom/dhh_table.hpp"

#include <stdexcept>

namespace colocate::calib {

std::string DhhEntryKey(DhhEntry entry) {
  switch (entry) {
    case DhhEntry::kD:
      return "d";
    case DhhEntry::kA:
      return "a";
    case DhhEntry::kAlpha:
      return "alpha";
    case DhhEntry::kBeta:
      return "beta";
    case DhhEntry::kGamma:
      return "gamma";
  }
  throw std::invalid_argument("DhhEntryKey: invalid entry");
}

DhhEntry DhhEntryFromKey(const std::string& key) {
  for (int e = 0; e < kDhhEntriesPerRow; ++e) {
    if (DhhEntryKey(static_cast<DhhEntry>(e)) == key) return static_cast<DhhEntry>(e);
  }
  throw std::invalid_argument("unknown table entry '" + key +
                              "' (known: d, a, alpha, beta, gamma)");
}

std::string DhhParameterName(int index) {
  if (index < 0 || index >= kDhhParameterCount) {
    throw std::invalid_argument("DhhParameterName: index " + std::to_string(index) +
                                " out of range");
  }
  return DhhEntryKey(static_cast<DhhEntry>(index % kDhhEntriesPerRow)) +
         std::to_string(index / kDhhEntriesPerRow);
}

bool DhhEntryIsAngle(int index) {
  const auto entry = static_cast<DhhEntry>(index % kDhhEntriesPerRow);
  return entry == DhhEntry::kAlpha || entry == DhhEntry::kBeta || entry == DhhEntry::kGamma;
}

DhhRow RowOf(const DhhParameters& p, int row) {
  return {p[DhhIndex(row, DhhEntry::kD)], p[DhhIndex(row, DhhEntry::kA)],
          p[DhhIndex(row, DhhEntry::kAlpha)], p[DhhIndex(row, DhhEntry::kBeta)],
          p[DhhIndex(row, DhhEntry::kGamma)]};
}

void SetRow(DhhParameters& p, int row, const DhhRow& v) {
  p[DhhIndex(row, DhhEntry::kD)] = v.d_mm;
  p[DhhIndex(row, DhhEntry::kA)] = v.a_mm;
  p[DhhIndex(row, DhhEntry::kAlpha)] = v.alpha_rad;
  p[DhhIndex(row, DhhEntry::kBeta)] = v.beta_rad;
  p[DhhIndex(row, DhhEntry::kGamma)] = v.gamma_rad;
}

}  // namespace colocate::calib
