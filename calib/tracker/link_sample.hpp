#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace colocate::calib {

// One measurement of the rigid link between the PHANToM stylus and a tracker receiver: the
// stylus pose from the calibrated PHANToM kinematics and the receiver pose the magnetic tracker
// reports at the same instant. Frames (monogram notation, X_a_b maps b coordinates into a):
//   phantom     the PHANToM base frame,
//   stylus      the PHANToM stylus (end-effector) frame,
//   transmitter the tracker transmitter (source) frame,
//   receiver    the tracker receiver (sensor) frame.
// Invariant (checked by ValidatedLinkSamples): both poses finite with proper rotations.
struct LinkSample {
  Eigen::Isometry3d X_phantom_stylus = Eigen::Isometry3d::Identity();
  // As the tracker reports it, i.e. including the magnetic distortion.
  Eigen::Isometry3d X_transmitter_receiver_measured = Eigen::Isometry3d::Identity();
};

// Throws std::invalid_argument naming the sample index and the field for a non-finite entry or a
// rotation that is not a proper rotation within kRotationTolerance (calib/geometry/rotation.hpp).
// Returns the samples with their rotations projected onto the nearest rotation.
std::vector<LinkSample> ValidatedLinkSamples(const std::vector<LinkSample>& samples);

// Builds a pose from a translation (mm) and a unit quaternion.
Eigen::Isometry3d MakePose(const Eigen::Vector3d& translation_mm, const Eigen::Quaterniond& q);

// Link samples whose stylus positions spread less than this (mm) are too still to compare units.
inline constexpr double kMinUnitCheckSpreadMm = 50.0;

// Refuses, naming the likely mistake, link samples whose tracker positions spread about 25.4
// times less than the stylus positions ("tracker positions look like inches (the Fastrak's
// default unit)") or otherwise far apart from them ("... look like different units").
// Throws std::invalid_argument.
void RefuseLikelyUnitMistakes(const std::vector<LinkSample>& samples);

}  // namespace colocate::calib
