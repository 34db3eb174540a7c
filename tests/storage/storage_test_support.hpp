#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "storage/store.hpp"

// Shared helpers of the storage tests: a temporary directory with real SQLite files, a
// registered workbench, and deterministic samples of every kind.
namespace colocate::storage::testing {

// A fresh directory under TMPDIR (or /tmp), removed with its files on destruction.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base ? base : "/tmp") + "/colocate-storage-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code error;
    std::filesystem::remove_all(path_, error);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Registers workbench "bench-1" with devices "phantom-1", "tracker-1" and "screen-1".
inline void AddWorkbench(Store& store, const std::string& workbench = "bench-1") {
  store.AddWorkbench(workbench);
  store.AddDevice(workbench, DeviceKind::kPhantom, "phantom-1");
  store.AddDevice(workbench, DeviceKind::kTracker, "tracker-1");
  store.AddDevice(workbench, DeviceKind::kScreen, "screen-1");
}

inline SessionSpec Spec(const std::string& name, MeasurementKind kind,
                        const std::string& device = "phantom-1") {
  SessionSpec spec;
  spec.name = name;
  spec.kind = kind;
  spec.workbench = "bench-1";
  spec.device = device;
  spec.client = "client-a";
  spec.started_us = 1'700'000'000'000'000;
  return spec;
}

// A unit quaternion (w-first) that varies with k.
inline std::array<double, 4> Quaternion(double k) {
  const double half = 0.5 * (0.1 + 0.01 * k);
  const double n = std::sqrt(1.0 + 4.0 + 9.0);
  return {std::cos(half), std::sin(half) / n, 2.0 * std::sin(half) / n, 3.0 * std::sin(half) / n};
}

inline PoseRecord Pose(double k) {
  return PoseRecord{{10.0 + k, -20.5 + 0.25 * k, 300.125 - k}, Quaternion(k)};
}

// A deterministic PHANToM grid sample for sequence number `seq` (same seq, same contents).
inline PhantomGridSample GridSample(std::int64_t seq) {
  const double k = static_cast<double>(seq);
  PhantomGridSample s;
  s.grid = 1 + seq % 2;
  s.q_mm = {127.0 * (seq % 8), 127.0 * (seq % 5), 0.0};
  for (int j = 0; j < 6; ++j) s.psi_rad[j] = 0.001 * k + 0.1 * j - 0.3;
  return s;
}

inline Sample GridSampleFor(std::int64_t session_id, std::int64_t seq) {
  return Sample{session_id, seq, 1'700'000'000'000'000 + seq * 1000, GridSample(seq)};
}

// Field-by-field equality of measurements (exact: stored doubles must round-trip bit for bit).
inline bool Same(const PoseRecord& a, const PoseRecord& b) {
  return a.p_mm == b.p_mm && a.q_wxyz == b.q_wxyz;
}
inline bool Same(const Measurement& a, const Measurement& b) {
  if (a.index() != b.index()) return false;
  if (const auto* x = std::get_if<PhantomGridSample>(&a)) {
    const auto& y = std::get<PhantomGridSample>(b);
    return x->grid == y.grid && x->q_mm == y.q_mm && x->psi_rad == y.psi_rad;
  }
  if (const auto* x = std::get_if<TrackerLinkSample>(&a)) {
    const auto& y = std::get<TrackerLinkSample>(b);
    return Same(x->X_phantom_stylus, y.X_phantom_stylus) &&
           Same(x->X_transmitter_receiver, y.X_transmitter_receiver) &&
           x->has_joints == y.has_joints && x->psi_rad == y.psi_rad;
  }
  if (const auto* x = std::get_if<PivotPose>(&a)) {
    const auto& y = std::get<PivotPose>(b);
    return Same(x->X_transmitter_receiver, y.X_transmitter_receiver) && x->raw == y.raw;
  }
  if (const auto* x = std::get_if<TouchPoint>(&a)) {
    const auto& y = std::get<TouchPoint>(b);
    return Same(x->X_transmitter_receiver, y.X_transmitter_receiver) &&
           x->p_touched_mm == y.p_touched_mm && x->raw == y.raw && x->has_joints == y.has_joints &&
           x->psi_rad == y.psi_rad;
  }
  if (const auto* x = std::get_if<EyeAlignment>(&a)) {
    const auto& y = std::get<EyeAlignment>(b);
    return x->eye == y.eye && Same(x->X_frame_head, y.X_frame_head) &&
           x->p_marker_mm == y.p_marker_mm && x->p_tip_mm == y.p_tip_mm && x->raw == y.raw &&
           x->psi_rad == y.psi_rad;
  }
  if (const auto* x = std::get_if<WorldPoints>(&a)) {
    const auto& y = std::get<WorldPoints>(b);
    return x->p_origin_mm == y.p_origin_mm && x->x_axis == y.x_axis && x->y_axis == y.y_axis &&
           x->axes_are_points == y.axes_are_points && x->left_handed == y.left_handed &&
           x->has_joints == y.has_joints && x->psi_origin_rad == y.psi_origin_rad &&
           x->psi_x_rad == y.psi_x_rad && x->psi_y_rad == y.psi_y_rad;
  }
  if (const auto* x = std::get_if<ProjectorGridPoint>(&a)) {
    const auto& y = std::get<ProjectorGridPoint>(b);
    return x->p_measured_mm == y.p_measured_mm && x->p_ideal_mm == y.p_ideal_mm;
  }
  const auto& x = std::get<ScreenPoint>(a);
  const auto& y = std::get<ScreenPoint>(b);
  return x.index == y.index && x.p_phantom_mm == y.p_phantom_mm && x.p_screen_mm == y.p_screen_mm &&
         x.has_joints == y.has_joints && x.psi_rad == y.psi_rad &&
         x.screen_size_mm == y.screen_size_mm;
}

}  // namespace colocate::storage::testing
