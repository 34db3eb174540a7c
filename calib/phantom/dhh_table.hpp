#pragma once

#include <array>
#include <string>

namespace colocate::calib {

// One row of the mixed Denavit-Hartenberg-Hayati table (Hollerbach & Wampler), in mm and rad.
// Row j maps frame j-1 into frame j by
//   T_j = Rot_z(gamma_j + psi_j) * Trans_z(d_j) * Trans_x(a_j) * Rot_x(alpha_j) * Rot_y(beta_j),
// with psi_j the joint reading (j = 1..6) and psi_0 = psi_7 = 0.
struct DhhRow {
  double d_mm = 0.0;
  double a_mm = 0.0;
  double alpha_rad = 0.0;
  double beta_rad = 0.0;
  double gamma_rad = 0.0;
};

// The entries of a row, in the order they are stored in a parameter vector.
enum class DhhEntry : int { kD = 0, kA = 1, kAlpha = 2, kBeta = 3, kGamma = 4 };

// The full kinematic table of the PHANToM with its calibration probe, as one flat parameter
// vector of kDhhParameterCount values: row j's entries at [5 j, 5 j + 5) in DhhEntry order.
//
// Row 0 is the base (grid-1 frame P_-1 to PHANToM base P_0), rows 1..6 the joints, row 7 the
// calibration probe; the probe tip is the origin of frame 7.
constexpr int kDhhRowCount = 8;
constexpr int kDhhEntriesPerRow = 5;
constexpr int kDhhParameterCount = kDhhRowCount * kDhhEntriesPerRow;
constexpr int kJointCount = 6;

using DhhParameters = std::array<double, kDhhParameterCount>;

constexpr int DhhIndex(int row, DhhEntry entry) {
  return row * kDhhEntriesPerRow + static_cast<int>(entry);
}

// Name of a parameter for reports and files: "d0", "a2", "alpha5", "beta2", "gamma7".
std::string DhhParameterName(int index);
// Entry key as used in model files: "d", "a", "alpha", "beta", "gamma".
std::string DhhEntryKey(DhhEntry entry);
// Parses an entry key; throws std::invalid_argument naming the key otherwise.
DhhEntry DhhEntryFromKey(const std::string& key);
// True for entries that are angles (alpha, beta, gamma); lengths otherwise.
bool DhhEntryIsAngle(int index);

// Conversions between rows and the flat vector.
DhhRow RowOf(const DhhParameters& parameters, int row);
void SetRow(DhhParameters& parameters, int row, const DhhRow& values);

}  // namespace colocate::calib
