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
  // When set, sample k is sent only once ready(k) is true: another simulated device's stream
  // (a SimulatedFastrak's frames_delivered() > k) then leads this one, frame by frame.
  std::function<bool(std::uint64_t k)> ready;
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

// Writes a whole stream of options.count samples (count must be > 0) into a file (file:LOG).
// Throws std::runtime_error naming the path when it cannot be written.
void WriteArmStreamFile(const std::string& path, const ArmTrajectory& trajectory,
                        const ArmStreamOptions& options);

}  // namespace colocate::sim
