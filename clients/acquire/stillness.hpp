#pragma once

// When a hand-held device is still enough to take a sample, judged on its record stream (the
// device's own rate), never on the wall clock: a loaded machine that reads late sees the same
// records and so the same decisions.
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace colocate::acquire {

// Options of StillnessDetector. Defaults: within 1 mm and 0.5 degrees for 0.5 s at 120 records
// per second (a Fastrak with one station).
struct StillnessOptions {
  // Every record of the window within this distance of the window's mean position.
  double position_mm = 1.0;
  // Every record within this rotation angle of the window's mean rotation.
  double rotation_rad = 0.5 * 3.14159265358979323846 / 180.0;
  // The window's length in the device's time: duration_s * records_per_second records.
  double duration_s = 0.5;
  double records_per_second = 120.0;
  // Take a sample by itself as soon as a window is still (default, `--auto`); false: only when
  // asked (TakeNow: the stylus button, Enter).
  bool automatic = true;

  // Records in a window (at least 2). Throws std::invalid_argument naming a non-positive field.
  std::size_t WindowRecords() const;
};

// A sample taken while still: the mean pose of the window and how far its records spread.
struct StillSample {
  Eigen::Isometry3d X_mean = Eigen::Isometry3d::Identity();
  std::size_t records = 0;
  double max_position_deviation_mm = 0.0;
  double max_rotation_deviation_rad = 0.0;
  std::uint64_t first_index = 0;  // the window's first and last record indices
  std::uint64_t last_index = 0;
  std::int64_t last_arrival_us = 0;
};

// Watches one receiver's records. A sample is taken when the last WindowRecords() records are
// still; then the detector disarms until a record leaves the sampled pose by more than the
// bounds (the user moved on), so one hold gives one sample, and a device that never stops
// moving gives none. Invariant: the window holds at most WindowRecords() records.
class StillnessDetector {
 public:
  explicit StillnessDetector(const StillnessOptions& options);

  // Adds a record; returns a sample when this record completes a still window while armed.
  std::optional<StillSample> Add(const Eigen::Isometry3d& X, std::uint64_t index,
                                 std::int64_t arrival_us);
  // A sample now, asked for by the user (the stylus button, Enter): the current window when it
  // is full and still and this hold has no sample yet; otherwise nothing, and `why` says which
  // (not enough records, moving with the spread measured, already sampled).
  std::optional<StillSample> TakeNow(std::string* why);
  // The caller could not use the last sample (a second device was not ready): the next still
  // record gives another, from the same sliding window.
  void Reject() { armed_ = true; }
  // True while waiting for the device to move away from the last sample.
  bool waiting_for_move() const { return !armed_; }
  // How still the current window is: its largest deviations (0 with fewer than 2 records).
  double window_position_deviation_mm() const { return last_position_dev_; }
  double window_rotation_deviation_rad() const { return last_rotation_dev_; }
  const StillnessOptions& options() const { return options_; }

 private:
  StillnessOptions options_;
  std::size_t window_records_;
  std::deque<Eigen::Isometry3d> window_;
  std::deque<std::uint64_t> indices_;
  bool armed_ = true;
  Eigen::Isometry3d sampled_ = Eigen::Isometry3d::Identity();
  double last_position_dev_ = 0.0;
  double last_rotation_dev_ = 0.0;
  Eigen::Isometry3d last_mean_ = Eigen::Isometry3d::Identity();
  std::int64_t last_arrival_us_ = 0;
  StillSample Take();
};

// Whether an arm's joint readings are still, judged on its stream's own time stamps (t_us, the
// sender's clock): still when the samples of the last duration_s (duration_s / period of them,
// as the tracker's window is duration_s * rate records) all lie within joint_rad of their mean
// on every joint. Defaults 0.002 rad (about 1 mm at
// the PHANToM's 0.5 m reach) over 0.5 s.
class JointWindow {
 public:
  explicit JointWindow(double joint_rad = 0.002, double duration_s = 0.5);
  void Add(std::int64_t t_us, const std::array<double, 6>& psi_rad);
  // The window's mean readings when still, else nothing.
  std::optional<std::array<double, 6>> StillMean() const;
  // The newest sample's time stamp (0 before any).
  std::int64_t latest_t_us() const { return window_.empty() ? 0 : window_.back().first; }
  // The largest deviation of a joint from its mean over the window (rad).
  double deviation_rad() const;

 private:
  double joint_rad_;
  std::int64_t duration_us_;
  std::deque<std::pair<std::int64_t, std::array<double, 6>>> window_;
};

// The mean of poses: mean position, and the normalised sum of sign-aligned quaternions (exact
// for a rotation spread of a few degrees).
Eigen::Isometry3d MeanPose(const std::vector<Eigen::Isometry3d>& poses);

// Pivot coverage: how widely the sampled orientations spread. max_angle_rad is the largest
// angle between two samples' rotations; rotation_spread_rad the pivot solve's own measure
// (calib::RotationSpread: the RMS rotation about the least-turned axis, 0 when every rotation
// turns about one axis), which the server refuses below 10 degrees.
struct PivotCoverage {
  std::size_t samples = 0;
  double max_angle_rad = 0.0;
  double rotation_spread_rad = 0.0;
};
PivotCoverage PivotCoverageOf(const std::vector<Eigen::Isometry3d>& samples);

}  // namespace colocate::acquire
