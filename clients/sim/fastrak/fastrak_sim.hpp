#pragma once

// A simulated Polhemus Fastrak on a pseudo-terminal, for tests and the demo: a thread holds the
// master side of `openpty`, answers the configuration commands (`U`/`u`, `F`/`f`, `O`, `H`, `l`),
// polls (`P`) and continuous mode (`C`/`c`), and sends records of the simulated workbench's
// tracker (clients/sim/tracker: its distortion field, a static error per held pose and a jitter
// per record) in the format and units it was told. A reader opens device_path() by name through
// the real serial code (clients/devices/serial). Faults on demand: garbage, dropped bytes, a
// pulled cable (the master closed), a device that stops answering.
#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "clients/devices/fastrak/fastrak_protocol.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::sim {

// Where a station's receiver truly is at one frame, in the transmitter frame. `pose_id` names
// the held pose it belongs to: the tracker's static error is drawn once per pose_id (it is a
// property of where the receiver is), the jitter once per record.
struct TrueReceiverPose {
  Eigen::Isometry3d X_transmitter_receiver = Eigen::Isometry3d::Identity();
  std::uint64_t pose_id = 0;
};
// The truth of station 1..4 at frame 0, 1, ... (one frame: a record from each enabled station).
using TruePoseFunction = std::function<TrueReceiverPose(int station, std::uint64_t frame)>;

// A trajectory that holds each pose for hold_frames, then moves to the next over move_frames
// (position linearly, rotation by slerp; moving frames get their own pose ids), repeating after
// the last pose. The same for every station.
TruePoseFunction HoldAndMove(std::vector<Eigen::Isometry3d> poses, std::uint64_t hold_frames,
                             std::uint64_t move_frames);

// Options of SimulatedFastrak.
struct SimulatedFastrakOptions {
  std::uint32_t seed = 1;
  // Apply the simulated tracker's distortion field (TrackerDistortionField). Default on.
  bool distort = true;
  TrackerDistortionParams distortion;
  // Static error per held pose, 3D RMS: defaults 0.8 mm and 0.15 degrees (the Fastrak's static
  // accuracy, as clients/sim/tracker).
  double position_noise_mm = 0.8;
  double orientation_noise_rad = 0.15 * 3.14159265358979323846 / 180.0;
  // Jitter per record (3D RMS): defaults 0.05 mm and 0.02 degrees (a still receiver's records
  // scatter much less than the device's accuracy).
  double jitter_mm = 0.05;
  double jitter_rad = 0.02 * 3.14159265358979323846 / 180.0;
  // Continuous mode's pace in frames per second; 0 (default): as fast as the reader reads (the
  // pseudo-terminal's buffer paces it). The device's real rate is 120 / stations.
  double frames_per_second = 0.0;
  // Send the next frame only once the reader has read the last (nothing queued on its side):
  // the stream then advances with the reader. Default off.
  bool paced_by_reader = false;
  // When set, called on the simulator's thread just before frame k is sent: another simulated
  // device (the arm's stream, DrivenArmStream) sends its sample k there, so the two streams
  // stay in step frame by frame (with paced_by_reader, within a frame at the reader).
  std::function<void(std::uint64_t frame)> on_frame;
  // After this many frames the simulator closes the line (a pulled cable); 0 (default): never.
  std::uint64_t disconnect_after_frames = 0;
};

// What the simulated device reports for one frame and station, before the format rounds it:
// what a decoded record must equal within the format's quantisation.
struct ReportedPose {
  Eigen::Vector3d p_transmitter_mm = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_transmitter_receiver = Eigen::Quaterniond::Identity();
};

// The simulated device. Starts serving on construction; stops and closes on destruction.
class SimulatedFastrak {
 public:
  // Throws std::runtime_error when no pseudo-terminal can be opened.
  SimulatedFastrak(TruePoseFunction truth, const SimulatedFastrakOptions& options = {});
  ~SimulatedFastrak();
  SimulatedFastrak(const SimulatedFastrak&) = delete;
  SimulatedFastrak& operator=(const SimulatedFastrak&) = delete;

  // The slave's name (/dev/pts/N): what a reader opens.
  const std::string& device_path() const { return slave_name_; }

  // Faults, applied before the next frame is sent.
  void InjectGarbage(const std::string& bytes);
  // Drops `count` bytes from the middle of the next frame's first record.
  void DropBytes(std::size_t count);
  // Closes the line now (a pulled cable): the reader sees a hang-up.
  void Disconnect();
  // A device that stops answering (true) or answers again (false).
  void SetMute(bool mute);

  // Deterministic: the same frame and station give the same pose whatever the format.
  ReportedPose Reported(int station, std::uint64_t frame) const;
  std::uint64_t frames_sent() const { return frames_sent_.load(); }
  // Frames the reader has read off the line (seen when nothing was left queued for it).
  std::uint64_t frames_delivered() const { return frames_delivered_.load(); }
  // The configuration as commanded so far.
  devices::fastrak::FastrakConfig config() const;
  bool continuous() const { return continuous_.load(); }

 private:
  void Serve();
  void HandleCommands(const std::string& bytes);
  void ApplyCommand(const std::string& command);
  std::string EncodeFrame(std::uint64_t frame);
  bool Flush();  // writes pending output; false when the line is closed

  TruePoseFunction truth_;
  SimulatedFastrakOptions options_;
  TrackerDistortionField field_;
  int master_ = -1;
  int slave_ = -1;
  std::string slave_name_;
  mutable std::mutex mutex_;
  devices::fastrak::FastrakConfig config_;
  std::string command_buffer_;
  std::string pending_;
  std::string garbage_;
  std::size_t drop_ = 0;
  std::atomic<bool> continuous_{false};
  std::atomic<bool> mute_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> disconnect_{false};
  std::atomic<std::uint64_t> frames_sent_{0};
  std::atomic<std::uint64_t> frames_delivered_{0};
  std::uint64_t next_frame_ = 0;
  // paced_by_reader: the last frame written and not yet seen read.
  bool awaiting_read_ = false;
  bool seen_queued_ = false;
  std::chrono::steady_clock::time_point written_at_;
  std::thread thread_;
};

}  // namespace colocate::sim
