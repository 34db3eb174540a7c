#pragma once

// The eye-alignment scenario of `colocate acquire` (its tests and `colocate demo --devices
// simulated-serial`): the simulated user holds head and probe still at each alignment in turn (the
// head receiver on one Fastrak station, the arm over its joint stream, both in step frame by
// frame), moving between them; a hold may be spoiled on purpose (the head drifting, or the arm
// moving, while the other is still).
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "clients/sim/fastrak/fastrak_sim.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"

namespace colocate::sim {

// One hold: where the head receiver truly is (transmitter frame) and the arm's readings.
struct EyeHold {
  Eigen::Isometry3d X_transmitter_head = Eigen::Isometry3d::Identity();
  calib::JointAngles psi_rad{};
  bool head_drifts = false;  // the head moves 20 mm along x over the hold
  bool arm_moves = false;    // joint 1 turns 0.05 rad over the hold
  int alignment = -1;        // which alignment it is (-1: a spoiled hold, no sample wanted)
};

constexpr std::uint64_t kEyeHoldFrames = 40, kEyeMoveFrames = 12;
constexpr std::uint64_t kEyePeriod = kEyeHoldFrames + kEyeMoveFrames;

// The truth of every station: the head station follows the holds (moving in between by
// interpolation, every moving frame its own static error); any other station's receiver rests
// at X_other.
inline TruePoseFunction EyeHoldTruth(std::vector<EyeHold> holds, int head_station,
                                     Eigen::Isometry3d X_other) {
  return [holds = std::move(holds), head_station, X_other](int station, std::uint64_t f) {
    if (station != head_station) return TrueReceiverPose{X_other, 7};
    const std::uint64_t h = f / kEyePeriod, in = f % kEyePeriod;
    const EyeHold& a = holds[h % holds.size()];
    TrueReceiverPose t{a.X_transmitter_head, (1ull << 40) + h};
    if (in < kEyeHoldFrames) {
      if (a.head_drifts) {
        t.X_transmitter_receiver.translation() +=
            Eigen::Vector3d(20.0 * static_cast<double>(in) / kEyeHoldFrames, 0.0, 0.0);
      }
      return t;
    }
    const EyeHold& b = holds[(h + 1) % holds.size()];
    const double s = static_cast<double>(in - kEyeHoldFrames + 1) / (kEyeMoveFrames + 1);
    t.X_transmitter_receiver.translation() =
        (1 - s) * a.X_transmitter_head.translation() + s * b.X_transmitter_head.translation();
    t.X_transmitter_receiver.linear() =
        Eigen::Quaterniond(a.X_transmitter_head.linear())
            .slerp(s, Eigen::Quaterniond(b.X_transmitter_head.linear()))
            .toRotationMatrix();
    t.pose_id = (2ull << 40) + f;
    return t;
  };
}

// The arm over the same frames; the stylus button pressed at frame press_at of each hold
// (press_at >= kEyeHoldFrames: never).
inline ArmTrajectory EyeHoldArm(std::vector<EyeHold> holds, std::uint64_t press_at = kEyePeriod) {
  return [holds = std::move(holds), press_at](std::uint64_t k) {
    const std::uint64_t h = k / kEyePeriod, in = k % kEyePeriod;
    const EyeHold& a = holds[h % holds.size()];
    ArmSample s;
    s.psi_rad = a.psi_rad;
    if (in < kEyeHoldFrames) {
      if (a.arm_moves) s.psi_rad[0] += 0.05 * static_cast<double>(in) / kEyeHoldFrames;
    } else {
      const auto& next = holds[(h + 1) % holds.size()].psi_rad;
      const double t = static_cast<double>(in - kEyeHoldFrames + 1) / (kEyeMoveFrames + 1);
      for (std::size_t j = 0; j < 6; ++j) s.psi_rad[j] += t * (next[j] - s.psi_rad[j]);
    }
    s.buttons = in == press_at ? 1u : 0u;
    return s;
  };
}

}  // namespace colocate::sim
