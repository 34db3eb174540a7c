#pragma once

#include <array>

#include <Eigen/Geometry>

#include "storage/measurements.hpp"

// Eigen geometry as storage's plain records (storage/ knows no Eigen): what the command line,
// the demo, the benchmarks and the tests hand to storage or to the wire.
namespace colocate::io {

// The pose X as a record: p_mm its translation, q_wxyz its rotation (w-first).
inline storage::PoseRecord ToPoseRecord(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {{X.translation().x(), X.translation().y(), X.translation().z()},
          {q.w(), q.x(), q.y(), q.z()}};
}

inline std::array<double, 3> ToArray3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace colocate::io
