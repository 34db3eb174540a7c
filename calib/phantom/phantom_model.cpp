#include "calib/phantom/phantom_model.hpp"

#include <stdexcept>

#include "calib/geometry/rotation.hpp"

namespace colocate::calib {

JointAngles ToTableJointAngles(const JointAngles& readings, Joint3Convention convention) {
  JointAngles psi = readings;
  if (convention == Joint3Convention::kAbsolute) psi[2] = readings[2] - readings[1];
  return psi;
}

std::string ToString(CalibrationMode mode) {
  return mode == CalibrationMode::kOffsets ? "offsets" : "full";
}

CalibrationMode CalibrationModeFromString(const std::string& text) {
  if (text == "offsets") return CalibrationMode::kOffsets;
  if (text == "full") return CalibrationMode::kFull;
  throw std::invalid_argument("unknown calibration mode '" + text + "' (known: offsets, full)");
}

DhhParameters Phantom30LNominalJointRows() {
  DhhParameters table{};
  const double deg = DegToRad(1.0);
  //               d_mm     a_mm    alpha       beta  gamma
  SetRow(table, 1, {0.0, 0.0, -90.0 * deg, 0.0, 0.0});
  SetRow(table, 2, {0.0, 457.2, 0.0, 0.0, 0.0});
  SetRow(table, 3, {0.0, 0.0, -90.0 * deg, 0.0, 0.0});
  SetRow(table, 4, {-457.2, 0.0, 90.0 * deg, 0.0, 0.0});
  SetRow(table, 5, {0.0, 0.0, -90.0 * deg, 0.0, 90.0 * deg});
  SetRow(table, 6, {0.0, 0.0, 180.0 * deg, 0.0, 90.0 * deg});
  return table;
}

ParameterMask PhantomFullEstimateMask() {
  ParameterMask mask{};
  auto set = [&mask](int row, std::initializer_list<DhhEntry> entries) {
    for (const DhhEntry e : entries) mask[DhhIndex(row, e)] = true;
  };
  using E = DhhEntry;
  set(0, {E::kD, E::kA, E::kAlpha, E::kGamma});
  set(1, {E::kD, E::kA, E::kAlpha, E::kGamma});
  set(2, {E::kA, E::kAlpha, E::kBeta, E::kGamma});
  for (int row = 3; row <= 5; ++row) set(row, {E::kD, E::kA, E::kAlpha, E::kGamma});
  set(7, {E::kD, E::kA, E::kGamma});
  return mask;
}

ParameterMask EstimatedMask(const PhantomModel& model, CalibrationMode mode) {
  if (mode == CalibrationMode::kFull) return model.full_estimate;
  ParameterMask mask{};
  for (const DhhEntry e : {DhhEntry::kD, DhhEntry::kA, DhhEntry::kAlpha, DhhEntry::kGamma}) {
    mask[DhhIndex(0, e)] = true;
  }
  mask[DhhIndex(1, DhhEntry::kD)] = true;
  for (int joint = 1; joint <= kJointCount; ++joint) mask[DhhIndex(joint, DhhEntry::kGamma)] = true;
  return mask;
}

std::vector<std::string> MaskedParameterNames(const ParameterMask& mask) {
  std::vector<std::string> names;
  for (int i = 0; i < kDhhParameterCount; ++i) {
    if (mask[i]) names.push_back(DhhParameterName(i));
  }
  return names;
}

Eigen::Isometry3d StylusPose(const PhantomModel& model, const JointAngles& readings) {
  return FramePose(model.table, ToTableJointAngles(readings, model.joint3), 7);
}

Eigen::Matrix<double, 6, Eigen::Dynamic> StylusPoseJacobian(const PhantomModel& model,
                                                            const JointAngles& readings,
                                                            const std::vector<int>& entries) {
  // 1e-6 (mm or rad): the truncation error (h^2) and the rounding (1e-16 / h of poses ~500 mm)
  // both well below the 1e-6 relative that a covariance needs.
  constexpr double kStep = 1e-6;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, static_cast<Eigen::Index>(entries.size()));
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const int entry = entries[k];
    if (entry < 0 || entry >= kDhhParameterCount) {
      throw std::invalid_argument("StylusPoseJacobian: entries[" + std::to_string(k) +
                                  "] = " + std::to_string(entry) + " is not a table index (0.." +
                                  std::to_string(kDhhParameterCount - 1) + ")");
    }
    PhantomModel plus = model, minus = model;
    plus.table[static_cast<std::size_t>(entry)] += kStep;
    minus.table[static_cast<std::size_t>(entry)] -= kStep;
    const Eigen::Isometry3d X_plus = StylusPose(plus, readings);
    const Eigen::Isometry3d X_minus = StylusPose(minus, readings);
    const auto column = static_cast<Eigen::Index>(k);
    J.block<3, 1>(0, column) =
        LogRotation(X_plus.linear() * X_minus.linear().transpose()) / (2.0 * kStep);
    J.block<3, 1>(3, column) = (X_plus.translation() - X_minus.translation()) / (2.0 * kStep);
  }
  return J;
}

Eigen::Vector3d TipPositionFromReadings(const PhantomModel& model, const JointAngles& readings) {
  return TipPosition(model.table, ToTableJointAngles(readings, model.joint3));
}

}  // namespace colocate::calib
