#pragma once

// The simulated PHANToM streaming its joint readings over the joint-stream protocol
// (clients/devices/phantom/joint_stream.hpp): to a pipe or any descriptor, to one reader over a
// loopback TCP socket, or into a file. A thread writes the lines; nothing is paced by the wall
// clock unless asked, so tests judge by the stream itself.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "calib/phantom/forward_kinematics.hpp"

namespace colocate::sim {

// The arm's k-th sample: joint readings as the device reports them (the model's joint-3
// convention) and its button mask.
struct ArmSample {
  calib::JointAngles psi_rad{};
  unsigned buttons = 0;
};
using ArmTrajectory = std::function<ArmSample(std::uint64_t k)>;

// Options of SimulatedArmStream.
struct ArmStreamOptions {
  // The stream's clock: sample k is stamped t0_us + k * period_us. Defaults 1e12 and 1000 us
  // (the PHANToM's 1 kHz servo loop).
  std::int64_t t0_us = 1'000'000'000'000;
  std::int64_t period_us = 1000;
  // Samples to send, then close; 0 (default): until Stop().
  std::uint64_t count = 0;
  // The header's joint3 (how psi3 is sent). Default relative.
  bool joint3_absolute = false;
  // Pace in samples per wall-clock second; 0 (default): as fast as the reader reads.
  double samples_per_second = 0.0;
};

// A writer thread. Stops (and closes its descriptor) on Stop() or destruction.
class SimulatedArmStream {
 public:
  // Streams to `fd` (taking ownership), e.g. a pipe's write end or an opened FIFO.
  SimulatedArmStream(int fd, ArmTrajectory trajectory, const ArmStreamOptions& options);
  // Listens on 127.0.0.1 (port 0: any free one, see port()), streams to the first reader that
  // connects. Throws std::runtime_error when it cannot listen.
  static std::unique_ptr<SimulatedArmStream> ListenLoopback(ArmTrajectory trajectory,
                                                            const ArmStreamOptions& options);
  ~SimulatedArmStream();
  SimulatedArmStream(const SimulatedArmStream&) = delete;
  SimulatedArmStream& operator=(const SimulatedArmStream&) = delete;

  int port() const { return port_; }
  std::uint64_t sent() const { return sent_.load(); }
  void Stop();

 private:
  SimulatedArmStream(ArmTrajectory trajectory, const ArmStreamOptions& options);
  void Run(int fd);

  ArmTrajectory trajectory_;
  ArmStreamOptions options_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sent_{0};
  std::thread thread_;
};

// A stream driven from outside: Send(k) writes sample k now, on the caller's thread (e.g. a
// SimulatedFastrak's on_frame, so that both devices move in step). Listens on 127.0.0.1 (any
// free port) for one reader, accepted at the first Send.
class DrivenArmStream {
 public:
  // Throws std::runtime_error when it cannot listen.
  DrivenArmStream(ArmTrajectory trajectory, const ArmStreamOptions& options);
  ~DrivenArmStream();
  DrivenArmStream(const DrivenArmStream&) = delete;
  DrivenArmStream& operator=(const DrivenArmStream&) = delete;
  int port() const { return port_; }
  // Writes sample k (the header first); false when no reader connected within 5 s or it left.
  bool Send(std::uint64_t k);

 private:
  ArmTrajectory trajectory_;
  ArmStreamOptions options_;
  int listen_fd_ = -1;
  int fd_ = -1;
  int port_ = 0;
  bool failed_ = false;
};

// A simulated user's hand on the arm, over a DrivenArmStream: the probe rests at its target;
// MoveTo(psi) sends, now, move_frames samples interpolating linearly in joint space from the
// last target to psi and then hold_frames samples still at psi. Defaults 150 and 60 frames: at
// the stream's 1 kHz, 60 ms moving and 150 ms still, more than acquire's 0.1 s stillness window.
// Frame indices start at first_frame (a multiple of hold + move frames: a second stream of one
// user continues the first's clock).
class MoveThenHoldArm {
 public:
  // Throws std::runtime_error when it cannot listen, std::invalid_argument for no hold frames.
  explicit MoveThenHoldArm(const calib::JointAngles& start, std::uint64_t first_frame = 0,
                           std::uint64_t hold_frames = 150, std::uint64_t move_frames = 60,
                           const ArmStreamOptions& options = {});
  int port() const { return stream_.port(); }
  // False when no reader connected or it left (DrivenArmStream::Send).
  bool MoveTo(const calib::JointAngles& psi);
  std::uint64_t next_frame() const { return next_frame_; }

 private:
  calib::JointAngles current_, target_;
  std::uint64_t hold_frames_, move_frames_, next_frame_;
  DrivenArmStream stream_;  // last: its trajectory reads the members above
};

// Writes a whole stream of options.count samples (count must be > 0) into a file (file:LOG).
// Throws std::runtime_error naming the path when it cannot be written.
void WriteArmStreamFile(const std::string& path, const ArmTrajectory& trajectory,
                        const ArmStreamOptions& options);

}  // namespace colocate::sim
