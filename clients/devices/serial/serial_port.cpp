#include "clients/devices/serial/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

namespace colocate::devices {
namespace {

speed_t BaudConstant(int baud, const std::string& path) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    default:
      throw SerialError("serial port " + path + ": baud " + std::to_string(baud) +
                        " is not one of 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200");
  }
}

std::string Reason() { return std::strerror(errno); }

}  // namespace

SerialPort SerialPort::Open(const std::string& path, const SerialOptions& options) {
  const speed_t speed = BaudConstant(options.baud, path);
  if (options.write_timeout.count() <= 0) {
    throw SerialError("serial port " + path + ": write_timeout must be positive, got " +
                      std::to_string(options.write_timeout.count()) + " ms");
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw SerialError("serial port " + path + ": cannot open: " + Reason());
  SerialPort port(fd, path, options.write_timeout);
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    throw SerialError("serial port " + path + ": not a terminal device: " + Reason());
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 ||
      ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    throw SerialError("serial port " + path + ": cannot configure raw 8N1 at " +
                      std::to_string(options.baud) + " baud: " + Reason());
  }
  return port;
}

SerialPort::SerialPort(SerialPort&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      write_timeout_(other.write_timeout_) {}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    write_timeout_ = other.write_timeout_;
  }
  return *this;
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

void SerialPort::Write(const std::string& bytes) {
  std::size_t done = 0;
  // A line that takes no byte for write_timeout_ is an error, not a wait without end.
  auto give_up = std::chrono::steady_clock::now() + write_timeout_;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      give_up = std::chrono::steady_clock::now() + write_timeout_;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          give_up - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        throw SerialError("serial port " + path_ + ": the line took no byte for " +
                          std::to_string(write_timeout_.count()) + " ms (" +
                          std::to_string(bytes.size() - done) + " of " +
                          std::to_string(bytes.size()) +
                          " bytes unsent: the device is not reading, or flow is stopped)");
      }
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, static_cast<int>(std::min<long>(left.count(), 1000)));
      if (p.revents & (POLLHUP | POLLERR)) {
        throw SerialDisconnected("serial port " + path_ + ": the line hung up while writing");
      }
      continue;
    }
    if (n < 0 && (errno == EIO || errno == ENXIO)) {
      throw SerialDisconnected("serial port " + path_ + ": the line is gone (" + Reason() + ")");
    }
    throw SerialError("serial port " + path_ + ": write failed: " + Reason());
  }
}

std::string SerialPort::Read(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  int ready;
  do {
    ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
  } while (ready < 0 && errno == EINTR);
  if (ready < 0) throw SerialError("serial port " + path_ + ": poll failed: " + Reason());
  if (ready == 0) return {};
  char buffer[4096];
  const ssize_t n = ::read(fd_, buffer, sizeof buffer);
  if (n > 0) return std::string(buffer, static_cast<std::size_t>(n));
  if (n < 0 && (errno == EAGAIN || errno == EINTR) && !(p.revents & (POLLHUP | POLLERR))) {
    return {};
  }
  if (n == 0 || (n < 0 && (errno == EIO || errno == ENXIO || errno == EAGAIN))) {
    throw SerialDisconnected("serial port " + path_ +
                             ": the line was closed (cable pulled, device switched off, or the "
                             "other end of the pseudo-terminal closed)");
  }
  throw SerialError("serial port " + path_ + ": read failed: " + Reason());
}

}  // namespace colocate::devices
