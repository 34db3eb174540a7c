#include "calib/tracker/link_sample.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/pose_validation.hpp"

namespace colocate::calib {
namespace {

Eigen::Isometry3d CheckedPose(const Eigen::Isometry3d& X, std::size_t index, const char* field) {
  if (!X.matrix().allFinite()) {
    throw std::invalid_argument("sample " + std::to_string(index) + ": " + field +
                                " has a non-finite entry");
  }
  return ValidatedPose(X, "sample " + std::to_string(index) + ": " + field);
}

}  // namespace

std::vector<LinkSample> ValidatedLinkSamples(const std::vector<LinkSample>& samples) {
  std::vector<LinkSample> out(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    out[i].X_phantom_stylus = CheckedPose(samples[i].X_phantom_stylus, i, "X_phantom_stylus");
    out[i].X_transmitter_receiver_measured = CheckedPose(samples[i].X_transmitter_receiver_measured,
                                                         i, "X_transmitter_receiver_measured");
  }
  return out;
}

Eigen::Isometry3d MakePose(const Eigen::Vector3d& translation_mm, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = translation_mm;
  return X;
}

void RefuseLikelyUnitMistakes(const std::vector<LinkSample>& samples) {
  // The receiver rides on the stylus: over a calibration run both move through the same region
  // (up to the link's length), so their positions spread alike. A tracker spread 25 times
  // smaller is a tracker reporting inches; 1000 times, metres.
  if (samples.size() < 2) return;
  Eigen::Vector3d stylus_mean = Eigen::Vector3d::Zero(), tracker_mean = Eigen::Vector3d::Zero();
  for (const LinkSample& s : samples) {
    stylus_mean += s.X_phantom_stylus.translation();
    tracker_mean += s.X_transmitter_receiver_measured.translation();
  }
  stylus_mean /= static_cast<double>(samples.size());
  tracker_mean /= static_cast<double>(samples.size());
  ErrorAccumulator stylus_spread, tracker_spread;
  for (const LinkSample& s : samples) {
    stylus_spread.Add((s.X_phantom_stylus.translation() - stylus_mean).norm());
    tracker_spread.Add((s.X_transmitter_receiver_measured.translation() - tracker_mean).norm());
  }
  if (stylus_spread.Rms() < kMinUnitCheckSpreadMm) return;  // too little motion to tell
  const double ratio = tracker_spread.Rms() / stylus_spread.Rms();
  if (ratio >= 0.2 && ratio <= 5.0) return;
  char text[320];
  if (ratio < 0.2 && std::abs(ratio * 25.4 - 1.0) < 0.5) {
    std::snprintf(text, sizeof text,
                  "tracker positions look like inches (the Fastrak's default unit): they spread "
                  "%.3g as far as the stylus positions (1/25.4 = 0.0394); convert them to mm "
                  "(x 25.4)",
                  ratio);
  } else {
    std::snprintf(text, sizeof text,
                  "tracker and stylus positions look like different units: the tracker positions "
                  "spread %.3g times as far as the stylus positions (about 1 for mm on both "
                  "sides)",
                  ratio);
  }
  throw std::invalid_argument(text);
}

}  // namespace colocate::calib
