#include "clients/acquire/stillness.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "calib/registration/pivot_calibration.hpp"

namespace colocate::acquire {

std::size_t StillnessOptions::WindowRecords() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("stillness ") + name + " must be positive, got " +
                                  std::to_string(v));
    }
  };
  positive(position_mm, "position_mm");
  positive(rotation_rad, "rotation");
  positive(duration_s, "duration_s");
  positive(records_per_second, "records_per_second");
  return std::max<std::size_t>(
      2, static_cast<std::size_t>(std::ceil(duration_s * records_per_second)));
}

Eigen::Isometry3d MeanPose(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  const Eigen::Quaterniond q0(poses.front().linear());
  for (const auto& X : poses) {
    p += X.translation();
    Eigen::Quaterniond q(X.linear());
    if (q.dot(q0) < 0) q.coeffs() = -q.coeffs();
    q_sum += q.coeffs();
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = p / static_cast<double>(poses.size());
  out.linear() = Eigen::Quaterniond(q_sum.normalized()).toRotationMatrix();
  return out;
}

StillnessDetector::StillnessDetector(const StillnessOptions& options)
    : options_(options), window_records_(options.WindowRecords()) {}

std::optional<StillSample> StillnessDetector::Add(const Eigen::Isometry3d& X, std::uint64_t index,
                                                  std::int64_t arrival_us) {
  const auto outside = [&](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    return (a.translation() - b.translation()).norm() > options_.position_mm ||
           Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() > options_.rotation_rad;
  };
  if (!armed_ && outside(X, sampled_)) armed_ = true;
  window_.push_back(X);
  indices_.push_back(index);
  while (window_.size() > window_records_) {
    window_.pop_front();
    indices_.pop_front();
  }
  const std::vector<Eigen::Isometry3d> poses(window_.begin(), window_.end());
  const Eigen::Isometry3d mean = MeanPose(poses);
  double dp = 0, dr = 0;
  for (const auto& P : poses) {
    dp = std::max(dp, (P.translation() - mean.translation()).norm());
    dr = std::max(dr, Eigen::AngleAxisd(P.linear().transpose() * mean.linear()).angle());
  }
  last_position_dev_ = dp;
  last_rotation_dev_ = dr;
  last_mean_ = mean;
  last_arrival_us_ = arrival_us;
  if (!options_.automatic || !armed_ || window_.size() < window_records_ ||
      dp > options_.position_mm || dr > options_.rotation_rad) {
    return std::nullopt;
  }
  return Take();
}

StillSample StillnessDetector::Take() {
  armed_ = false;
  sampled_ = last_mean_;
  StillSample s;
  s.X_mean = last_mean_;
  s.records = window_.size();
  s.max_position_deviation_mm = last_position_dev_;
  s.max_rotation_deviation_rad = last_rotation_dev_;
  s.first_index = indices_.front();
  s.last_index = indices_.back();
  s.last_arrival_us = last_arrival_us_;
  return s;
}

std::optional<StillSample> StillnessDetector::TakeNow(std::string* why) {
  if (window_.size() < window_records_) {
    *why = "not enough records yet: " + std::to_string(window_.size()) + " of " +
           std::to_string(window_records_) + " (hold still a moment)";
  } else if (last_position_dev_ > options_.position_mm ||
             last_rotation_dev_ > options_.rotation_rad) {
    *why = "moving: the last window spreads " + std::to_string(last_position_dev_) + " mm and " +
           std::to_string(last_rotation_dev_ * 180.0 / 3.14159265358979323846) +
           " degrees (bounds " + std::to_string(options_.position_mm) + " mm, " +
           std::to_string(options_.rotation_rad * 180.0 / 3.14159265358979323846) + " degrees)";
  } else if (!armed_) {
    *why = "this hold is already sampled: move on to the next";
  } else {
    return Take();
  }
  return std::nullopt;
}

JointWindow::JointWindow(double joint_rad, double duration_s)
    : joint_rad_(joint_rad), duration_us_(static_cast<std::int64_t>(duration_s * 1e6)) {
  if (!(joint_rad > 0) || !(duration_s > 0)) {
    throw std::invalid_argument("joint stillness: joint_rad and duration_s must be positive");
  }
}

void JointWindow::Add(std::int64_t t_us, const std::array<double, 6>& psi_rad) {
  window_.emplace_back(t_us, psi_rad);
  // The window is the samples of the last duration_s, as the tracker's is its last
  // duration_s * rate records: with the stream's period p, those after t - duration + p/2.
  const std::int64_t period = window_.size() >= 2 ? t_us - window_[window_.size() - 2].first : 0;
  while (window_.size() > 1 && window_.front().first <= t_us - duration_us_ + period / 2) {
    window_.pop_front();
  }
}

double JointWindow::deviation_rad() const {
  if (window_.empty()) return 0.0;
  std::array<double, 6> mean{};
  for (const auto& [t, psi] : window_) {
    for (std::size_t j = 0; j < 6; ++j) mean[j] += psi[j] / static_cast<double>(window_.size());
  }
  double dev = 0.0;
  for (const auto& [t, psi] : window_) {
    for (std::size_t j = 0; j < 6; ++j) dev = std::max(dev, std::abs(psi[j] - mean[j]));
  }
  return dev;
}

std::optional<std::array<double, 6>> JointWindow::StillMean() const {
  if (window_.size() < 2) return std::nullopt;
  const std::int64_t period = window_.back().first - window_[window_.size() - 2].first;
  const std::int64_t span = window_.back().first - window_.front().first + period;
  if (span < duration_us_ - period / 2 || deviation_rad() > joint_rad_) {
    return std::nullopt;
  }
  std::array<double, 6> mean{};
  for (const auto& [t, psi] : window_) {
    for (std::size_t j = 0; j < 6; ++j) mean[j] += psi[j] / static_cast<double>(window_.size());
  }
  return mean;
}

PivotCoverage PivotCoverageOf(const std::vector<Eigen::Isometry3d>& samples) {
  PivotCoverage c;
  c.samples = samples.size();
  std::vector<Eigen::Matrix3d> rotations;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    rotations.push_back(samples[i].linear());
    for (std::size_t j = i + 1; j < samples.size(); ++j) {
      c.max_angle_rad = std::max(
          c.max_angle_rad,
          Eigen::AngleAxisd(samples[i].linear().transpose() * samples[j].linear()).angle());
    }
  }
  c.rotation_spread_rad = calib::RotationSpread(rotations);
  return c;
}

}  // namespace colocate::acquire
