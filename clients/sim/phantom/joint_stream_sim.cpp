#include "clients/sim/phantom/joint_stream_sim.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include "clients/devices/phantom/joint_stream.hpp"

namespace colocate::sim {
namespace {

std::string Line(const ArmTrajectory& trajectory, const ArmStreamOptions& options,
                 std::uint64_t k) {
  const ArmSample a = trajectory(k);
  devices::phantom::JointSample s;
  s.t_us = options.t0_us + static_cast<std::int64_t>(k) * options.period_us;
  s.psi_rad = a.psi_rad;
  s.buttons = a.buttons;
  return devices::phantom::FormatJointLine(s);
}

// Writes all of `text` unless stopped or the reader left; false then.
bool WriteAll(int fd, const std::string& text, const std::atomic<bool>& stop) {
  std::size_t done = 0;
  while (done < text.size()) {
    if (stop) return false;
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == ENOTSOCK) {
      const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
      if (w > 0) {
        done += static_cast<std::size_t>(w);
        continue;
      }
      if (w < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      return false;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    return false;
  }
  return true;
}

// Each line leaves at once (no Nagle delay of up to 40 ms): a joint stream is only as timely as
// its sender makes it.
bool NoDelay(int fd) {
  const int one = 1;
  return ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one) == 0;
}

}  // namespace

SimulatedArmStream::SimulatedArmStream(ArmTrajectory trajectory, const ArmStreamOptions& options)
    : trajectory_(std::move(trajectory)), options_(options) {}

SimulatedArmStream::SimulatedArmStream(int fd, ArmTrajectory trajectory,
                                       const ArmStreamOptions& options)
    : SimulatedArmStream(std::move(trajectory), options) {
  std::signal(SIGPIPE, SIG_IGN);  // a reader that leaves ends the stream, not the process
  thread_ = std::thread([this, fd] { Run(fd); });
}

std::unique_ptr<SimulatedArmStream> SimulatedArmStream::ListenLoopback(
    ArmTrajectory trajectory, const ArmStreamOptions& options) {
  std::unique_ptr<SimulatedArmStream> owner(new SimulatedArmStream(std::move(trajectory), options));
  SimulatedArmStream* stream = owner.get();
  stream->listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  if (stream->listen_fd_ < 0 ||
      ::bind(stream->listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(stream->listen_fd_, 1) != 0 ||
      ::getsockname(stream->listen_fd_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    const std::string reason = std::strerror(errno);
    throw std::runtime_error("simulated arm: cannot listen on 127.0.0.1: " + reason);
  }
  stream->port_ = ntohs(address.sin_port);
  stream->thread_ = std::thread([stream] {
    while (!stream->stop_) {
      pollfd p{stream->listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const int fd = ::accept(stream->listen_fd_, nullptr, nullptr);
      if (fd >= 0 && NoDelay(fd)) {
        stream->Run(fd);
        return;
      }
    }
  });
  return owner;
}

SimulatedArmStream::~SimulatedArmStream() {
  Stop();
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void SimulatedArmStream::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void SimulatedArmStream::Run(int fd) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  bool ok = WriteAll(fd, devices::phantom::JointStreamHeader(options_.joint3_absolute), stop_);
  for (std::uint64_t k = 0; ok && (options_.count == 0 || k < options_.count); ++k) {
    if (options_.samples_per_second > 0) {
      std::this_thread::sleep_until(
          start + std::chrono::microseconds(static_cast<long>(1e6 * static_cast<double>(k) /
                                                              options_.samples_per_second)));
    }
    ok = WriteAll(fd, Line(trajectory_, options_, k), stop_);
    if (ok) ++sent_;
  }
  ::close(fd);
}

DrivenArmStream::DrivenArmStream(ArmTrajectory trajectory, const ArmStreamOptions& options)
    : trajectory_(std::move(trajectory)), options_(options) {
  std::signal(SIGPIPE, SIG_IGN);
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  if (listen_fd_ < 0 ||
      ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(listen_fd_, 1) != 0 ||
      ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    const std::string reason = std::strerror(errno);
    if (listen_fd_ >= 0) ::close(listen_fd_);
    throw std::runtime_error("simulated arm: cannot listen on 127.0.0.1: " + reason);
  }
  port_ = ntohs(address.sin_port);
}

DrivenArmStream::~DrivenArmStream() {
  if (fd_ >= 0) ::close(fd_);
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

bool DrivenArmStream::Send(std::uint64_t k) {
  if (failed_) return false;
  const std::atomic<bool> never{false};
  if (fd_ < 0) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0 || (fd_ = ::accept(listen_fd_, nullptr, nullptr)) < 0 ||
        !NoDelay(fd_) ||
        !WriteAll(fd_, devices::phantom::JointStreamHeader(options_.joint3_absolute), never)) {
      failed_ = true;
      return false;
    }
  }
  failed_ = !WriteAll(fd_, Line(trajectory_, options_, k), never);
  return !failed_;
}

void WriteArmStreamFile(const std::string& path, const ArmTrajectory& trajectory,
                        const ArmStreamOptions& options) {
  if (options.count == 0) throw std::invalid_argument("WriteArmStreamFile: count must be > 0");
  std::ofstream out(path, std::ios::trunc);
  out << devices::phantom::JointStreamHeader(options.joint3_absolute);
  for (std::uint64_t k = 0; k < options.count; ++k) out << Line(trajectory, options, k);
  out.close();
  if (!out) throw std::runtime_error("simulated arm: cannot write " + path);
}

MoveThenHoldArm::MoveThenHoldArm(const calib::JointAngles& start, std::uint64_t first_frame,
                                 std::uint64_t hold_frames, std::uint64_t move_frames,
                                 const ArmStreamOptions& options)
    : current_(start),
      target_(start),
      hold_frames_(hold_frames),
      move_frames_(move_frames),
      next_frame_(first_frame),
      stream_(
          [this](std::uint64_t frame) {
            ArmSample a;
            a.psi_rad = target_;
            const std::uint64_t in = frame % (hold_frames_ + move_frames_);
            if (in < move_frames_) {
              const double t = static_cast<double>(in + 1) / static_cast<double>(move_frames_ + 1);
              for (std::size_t j = 0; j < a.psi_rad.size(); ++j) {
                a.psi_rad[j] = current_[j] + t * (target_[j] - current_[j]);
              }
            }
            return a;
          },
          options) {
  if (hold_frames == 0) throw std::invalid_argument("MoveThenHoldArm: hold_frames must be > 0");
  if (first_frame % (hold_frames + move_frames) != 0) {
    throw std::invalid_argument("MoveThenHoldArm: first_frame " + std::to_string(first_frame) +
                                " is not a multiple of hold_frames + move_frames (" +
                                std::to_string(hold_frames + move_frames) + ")");
  }
}

bool MoveThenHoldArm::MoveTo(const calib::JointAngles& psi) {
  current_ = target_;
  target_ = psi;
  // The clock advances by a whole move and hold even when the reader is gone: the next move
  // (or the next stream's first_frame) starts on a period's boundary.
  const std::uint64_t first = next_frame_;
  next_frame_ += hold_frames_ + move_frames_;
  for (std::uint64_t k = first; k < next_frame_; ++k) {
    if (!stream_.Send(k)) return false;
  }
  return true;
}

}  // namespace colocate::sim
