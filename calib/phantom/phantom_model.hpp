#pragma once

#include <array>
#include <string>
#include <vector>

#include "calib/phantom/dhh_table.hpp"
#include "calib/phantom/forward_kinematics.hpp"

namespace colocate::calib {

// How the device reports the third joint. The table wants psi_3 relative to link 2; the
// PHANToM's third encoder is absolute (measured from the base), converted by
// psi_3 = psi3_abs - psi_2.
enum class Joint3Convention { kRelative, kAbsolute };

// Converts device readings to the table's joint angles (psi_3 relative to link 2).
JointAngles ToTableJointAngles(const JointAngles& readings, Joint3Convention convention);

// Which table entries a calibration estimates.
//  kOffsets: the joint angle offsets gamma1..gamma6 plus the base (row 0's d, a, alpha, gamma
//            and d1, which together with gamma1 make the 6-dof grid-to-base pose).
//  kFull:    every entry the model file marks as estimable (see PhantomModel::full_estimate).
enum class CalibrationMode { kOffsets, kFull };

std::string ToString(CalibrationMode mode);
// Parses "offsets" or "full"; throws std::invalid_argument otherwise.
CalibrationMode CalibrationModeFromString(const std::string& text);

using ParameterMask = std::array<bool, kDhhParameterCount>;

// A PHANToM kinematic model: the nominal table the calibration starts from, how the third joint
// is read, and which entries a full calibration may estimate.
// Invariant: table entries are finite; lengths in mm, angles in rad.
struct PhantomModel {
  DhhParameters table{};
  Joint3Convention joint3 = Joint3Convention::kRelative;
  // The entries `full` may estimate. PhantomFullEstimateMask() is the minimal complete set.
  ParameterMask full_estimate{};
};

// X_phantom_stylus: the pose of the stylus (the probe frame, frame 7 of the table; its origin is
// the tip) in the phantom frame (grid 1, the paper's P_-1), from joint readings as the device
// reports them (converted per model.joint3). What the rigid link of the tracker calibration
// needs from the calibrated PHANToM.
Eigen::Isometry3d StylusPose(const PhantomModel& model, const JointAngles& readings);
// d X_phantom_stylus / d table[entries[k]] at `readings` (as the device reports them): 6 x K,
// each column the change per unit of that entry (mm or rad) of the stylus pose as a rotation
// vector about the phantom frame's axes, X = (exp(dr) R, t + dt), then dt (mm). By central
// differences of StylusPose. What carries a calibrated table's covariance over its `entries`
// (PhantomCalibrationSummary::covariance_indices) to the poses a tracker link is registered on.
// Throws std::invalid_argument for an entry index outside the table.
Eigen::Matrix<double, 6, Eigen::Dynamic> StylusPoseJacobian(const PhantomModel& model,
                                                            const JointAngles& readings,
                                                            const std::vector<int>& entries);
// p_phantom of the probe tip from joint readings as the device reports them (TipPosition of the
// table after model.joint3's conversion): what screen, touch, eye and world points need.
Eigen::Vector3d TipPositionFromReadings(const PhantomModel& model, const JointAngles& readings);

// The nominal joint rows 1..6 of the PHANToM 3.0L in the overhead configuration (Table 2).
// Rows 0 (base) and 7 (probe) are scene-specific and left zero here.
DhhParameters Phantom30LNominalJointRows();

// The minimal complete set for six revolute joints and a position-only probe: 4 * 6 + 3 = 27.
// In Table 2 the estimated entries are the symbolic ones and those printed with a decimal point
// ("0.0", "-90.0", "457.2"); those printed as integers ("0", "90", "180") are fixed. The text copy
// lost the bold face; this reading gives exactly 27 and matches the theory:
//   row 0: d, a, alpha, gamma   (line of joint axis 1 in the grid frame; beta0 = 0 fixed)
//   row 1: d, a, alpha, gamma   (axis 2 relative to axis 1, and joint 1's offset)
//   row 2: a, alpha, beta, gamma (axes 2 and 3 are parallel: Hayati's beta replaces d)
//   rows 3..5: d, a, alpha, gamma
//   row 6: none (joint 6's offset and position along its axis merge with the probe row)
//   row 7: d, a, gamma          (the tip point relative to joint axis 6)
// With a7 = 0 gamma7 is unobservable; the observability check reports and fixes it.
ParameterMask PhantomFullEstimateMask();

// The entries estimated in `mode` for `model`.
ParameterMask EstimatedMask(const PhantomModel& model, CalibrationMode mode);

// Names of the entries set in a mask, in table order.
std::vector<std::string> MaskedParameterNames(const ParameterMask& mask);

}  // namespace colocate::calib
