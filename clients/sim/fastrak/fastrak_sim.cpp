#include "clients/sim/fastrak/fastrak_sim.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <random>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"

namespace colocate::sim {

namespace fastrak = devices::fastrak;

TruePoseFunction HoldAndMove(std::vector<Eigen::Isometry3d> poses, std::uint64_t hold_frames,
                             std::uint64_t move_frames) {
  if (poses.empty() || hold_frames == 0) {
    throw std::invalid_argument("HoldAndMove: needs at least one pose and hold_frames >= 1");
  }
  return [poses = std::move(poses), hold_frames, move_frames](int, std::uint64_t frame) {
    const std::uint64_t period = hold_frames + move_frames;
    const std::uint64_t k = frame / period;
    const std::uint64_t in = frame % period;
    const Eigen::Isometry3d& a = poses[k % poses.size()];
    TrueReceiverPose out;
    if (in < hold_frames) {
      out.X_transmitter_receiver = a;
      out.pose_id = 2 * k;
      return out;
    }
    const Eigen::Isometry3d& b = poses[(k + 1) % poses.size()];
    const double t =
        static_cast<double>(in - hold_frames + 1) / static_cast<double>(move_frames + 1);
    const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
    out.X_transmitter_receiver.linear() = qa.slerp(t, qb).toRotationMatrix();
    out.X_transmitter_receiver.translation() = (1 - t) * a.translation() + t * b.translation();
    out.pose_id = 2 * k + 1 + (frame << 20);  // every moving frame its own error
    return out;
  };
}

SimulatedFastrak::SimulatedFastrak(TruePoseFunction truth, const SimulatedFastrakOptions& options)
    : truth_(std::move(truth)), options_(options), field_(options.distortion) {
  char name[256] = {};
  if (::openpty(&master_, &slave_, name, nullptr, nullptr) != 0) {
    throw std::runtime_error(std::string("simulated Fastrak: openpty failed: ") +
                             std::strerror(errno));
  }
  slave_name_ = name;
  // The line discipline must not echo or translate: raw, as the device's UART is.
  termios tio{};
  ::tcgetattr(slave_, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(slave_, TCSANOW, &tio);
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  // Child processes (the reader under test) must not inherit the master: a master kept open
  // elsewhere would hide the hang-up of a pulled cable.
  ::fcntl(master_, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave_, F_SETFD, FD_CLOEXEC);
  // Power-up state of a Fastrak: inches, ASCII, station 1, items 2,4,1.
  config_.units = fastrak::Units::kInches;
  config_.format = fastrak::Format::kAscii;
  config_.orientation = fastrak::OrientationItem::kEuler;
  thread_ = std::thread([this] { Serve(); });
}

SimulatedFastrak::~SimulatedFastrak() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
}

void SimulatedFastrak::InjectGarbage(const std::string& bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  garbage_ += bytes;
}
void SimulatedFastrak::DropBytes(std::size_t count) {
  std::lock_guard<std::mutex> lock(mutex_);
  drop_ += count;
}
void SimulatedFastrak::Disconnect() { disconnect_ = true; }
void SimulatedFastrak::SetMute(bool mute) { mute_ = mute; }

fastrak::FastrakConfig SimulatedFastrak::config() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return config_;
}

ReportedPose SimulatedFastrak::Reported(int station, std::uint64_t frame) const {
  const TrueReceiverPose truth = truth_(station, frame);
  Eigen::Isometry3d X = options_.distort ? field_.Distort(truth.X_transmitter_receiver)
                                         : truth.X_transmitter_receiver;
  std::mt19937 pose_rng(options_.seed * 7919u + static_cast<std::uint32_t>(truth.pose_id) * 31u +
                        static_cast<std::uint32_t>(truth.pose_id >> 32) +
                        static_cast<std::uint32_t>(station));
  std::mt19937 record_rng(options_.seed * 104729u + static_cast<std::uint32_t>(frame) * 4u +
                          static_cast<std::uint32_t>(station));
  const Eigen::Vector3d dp = GaussianVector(pose_rng, options_.position_noise_mm) +
                             GaussianVector(record_rng, options_.jitter_mm);
  const Eigen::Vector3d dr = GaussianVector(pose_rng, options_.orientation_noise_rad) +
                             GaussianVector(record_rng, options_.jitter_rad);
  ReportedPose out;
  out.p_transmitter_mm = X.translation() + dp;
  out.q_transmitter_receiver = Eigen::Quaterniond(calib::ExpRotation(dr) * X.linear());
  if (out.q_transmitter_receiver.w() < 0) {
    out.q_transmitter_receiver.coeffs() = -out.q_transmitter_receiver.coeffs();
  }
  return out;
}

std::string SimulatedFastrak::EncodeFrame(std::uint64_t frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string out = garbage_;
  garbage_.clear();
  bool first = true;
  for (int s = 1; s <= 4; ++s) {
    if (!config_.stations[static_cast<std::size_t>(s - 1)]) continue;
    const ReportedPose pose = Reported(s, frame);
    std::string record =
        fastrak::EncodeRecord(config_, s, ' ', pose.p_transmitter_mm, pose.q_transmitter_receiver);
    if (first && drop_ > 0) {
      const std::size_t at = std::min<std::size_t>(5, record.size());
      const std::size_t n = std::min(drop_, record.size() - at);
      record.erase(at, n);
      drop_ -= n;
    }
    first = false;
    out += record;
  }
  return out;
}

void SimulatedFastrak::ApplyCommand(const std::string& command) {
  // Called with mutex_ held. Multi-character commands: letter, fields separated by commas.
  const char letter = command[0];
  std::vector<int> fields;
  std::istringstream in(command.substr(1));
  std::string field;
  while (std::getline(in, field, ',')) {
    try {
      fields.push_back(std::stoi(field));
    } catch (const std::exception&) {
      return;  // the device ignores a malformed command
    }
  }
  if (fields.empty() || fields[0] < 1 || fields[0] > 4) return;
  const auto station = static_cast<std::size_t>(fields[0] - 1);
  if (letter == 'l' && fields.size() == 2) {
    config_.stations[station] = fields[1] == 1;
  } else if (letter == 'O') {
    bool euler = false, quaternion = false, stylus = false;
    for (std::size_t i = 1; i < fields.size(); ++i) {
      euler |= fields[i] == 4;
      quaternion |= fields[i] == 11;
      stylus |= fields[i] == 16;
    }
    if (euler != quaternion) {
      config_.orientation =
          euler ? fastrak::OrientationItem::kEuler : fastrak::OrientationItem::kQuaternion;
    }
    config_.stylus = stylus;
  } else if (letter == 'H' && fields.size() == 4) {
    config_.hemisphere = Eigen::Vector3i(fields[1], fields[2], fields[3]);
  }
}

void SimulatedFastrak::HandleCommands(const std::string& bytes) {
  std::uint64_t polls = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (char c : bytes) {
      if (!command_buffer_.empty()) {  // inside a multi-character command
        if (c == '\r' || c == '\n') {
          ApplyCommand(command_buffer_);
          command_buffer_.clear();
        } else {
          command_buffer_.push_back(c);
        }
        continue;
      }
      switch (c) {
        case 'U':
          config_.units = fastrak::Units::kInches;
          break;
        case 'u':
          config_.units = fastrak::Units::kCentimetres;
          break;
        case 'F':
          config_.format = fastrak::Format::kAscii;
          break;
        case 'f':
          config_.format = fastrak::Format::kBinary;
          break;
        case 'C':
          continuous_ = true;
          break;
        case 'c':
          continuous_ = false;
          break;
        case 'P':
          ++polls;
          break;
        case 'l':
        case 'O':
        case 'H':
          command_buffer_.push_back(c);
          break;
        default:
          break;  // other commands and line ends: ignored
      }
    }
  }
  if (mute_) return;
  for (std::uint64_t i = 0; i < polls; ++i) {
    pending_ += EncodeFrame(next_frame_++);
    ++frames_sent_;
  }
}

bool SimulatedFastrak::Flush() {
  while (!pending_.empty()) {
    const ssize_t n = ::write(master_, pending_.data(), pending_.size());
    if (n > 0) {
      pending_.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return true;  // full: the reader is behind
    return false;
  }
  return true;
}

constexpr std::chrono::microseconds kUnseenFrameReadAfter{1000};

void SimulatedFastrak::Serve() {
  using Clock = std::chrono::steady_clock;
  auto next_due = Clock::now();
  while (!stop_) {
    if (disconnect_ || (options_.disconnect_after_frames > 0 &&
                        frames_sent_ >= options_.disconnect_after_frames && pending_.empty())) {
      // What the line already carried reaches the host first (a pty's hang-up flushes what is
      // queued): wait, up to 5 s, until nothing has been queued on the host's side for 50 ms.
      const auto give_up = Clock::now() + std::chrono::seconds(5);
      auto empty_since = Clock::now();
      while (Clock::now() < give_up && Clock::now() - empty_since < std::chrono::milliseconds(50)) {
        int queued = 0;
        if (::ioctl(slave_, FIONREAD, &queued) != 0) break;
        if (queued > 0) empty_since = Clock::now();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      ::close(master_);
      ::close(slave_);  // the line is gone: nothing holds the pseudo-terminal open
      master_ = slave_ = -1;
      return;
    }
    // Paced by the reader: a frame counts as read once its bytes have been seen queued on the
    // reader's side and then gone, or, never seen, after kUnseenFrameReadAfter: a reader blocked
    // in poll takes a frame before this loop looks (nearly always, on an idle machine), and a
    // longer wait there is the whole cost of a frame (5 ms held the serial demo's 4000-hold link
    // to 9 holds/s; 1 ms gives 43). Shorter risks sending the next frame while the last is
    // still in the pseudo-terminal's flip buffer (not yet on the reader's side).
    int queued = 0;
    if (pending_.empty() && ::ioctl(slave_, FIONREAD, &queued) == 0) {
      if (queued > 0) seen_queued_ = true;
      if (awaiting_read_ && queued == 0 &&
          (seen_queued_ || Clock::now() - written_at_ > kUnseenFrameReadAfter)) {
        awaiting_read_ = false;
      }
      if (queued == 0 && !awaiting_read_) frames_delivered_ = frames_sent_.load();
    }
    const bool reader_behind = options_.paced_by_reader && (awaiting_read_ || !pending_.empty());
    const bool want_frame =
        continuous_ && !mute_ && pending_.empty() && !reader_behind &&
        (options_.disconnect_after_frames == 0 || frames_sent_ < options_.disconnect_after_frames);
    int timeout_ms = 20;
    if (want_frame && options_.frames_per_second > 0) {
      const auto wait =
          std::chrono::duration_cast<std::chrono::milliseconds>(next_due - Clock::now());
      timeout_ms = static_cast<int>(std::max<long>(0, wait.count()));
    } else if (want_frame) {
      timeout_ms = 0;
    }
    pollfd p{master_, static_cast<short>(POLLIN | (pending_.empty() ? 0 : POLLOUT)), 0};
    if (reader_behind) {
      const timespec brief{0, 100'000};  // 0.1 ms: the reader's progress shows no event here
      ::ppoll(&p, 1, &brief, nullptr);
    } else {
      ::poll(&p, 1, timeout_ms);
    }
    if (p.revents & POLLIN) {
      char buffer[256];
      const ssize_t n = ::read(master_, buffer, sizeof buffer);
      if (n > 0) HandleCommands(std::string(buffer, static_cast<std::size_t>(n)));
    }
    if (want_frame && (options_.frames_per_second <= 0 || Clock::now() >= next_due)) {
      if (options_.on_frame) options_.on_frame(next_frame_);
      pending_ += EncodeFrame(next_frame_++);
      ++frames_sent_;
      if (options_.frames_per_second > 0) {
        next_due += std::chrono::microseconds(static_cast<long>(1e6 / options_.frames_per_second));
      }
    }
    const bool had_pending = !pending_.empty();
    if (!Flush()) return;
    if (had_pending && pending_.empty() && options_.paced_by_reader) {
      awaiting_read_ = true;
      seen_queued_ = false;
      written_at_ = Clock::now();
    }
  }
}

}  // namespace colocate::sim
