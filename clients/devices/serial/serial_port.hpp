#pragma once

// A serial line through POSIX termios (no libserialport: Debian's refuses pseudo-terminals,
// which lack modem lines). Opens a real port (/dev/ttyS0, /dev/ttyUSB0) or a pseudo-terminal's
// slave by name alike: raw 8N1, no flow control, CLOCAL (modem lines ignored).
#include <chrono>
#include <stdexcept>
#include <string>

namespace colocate::devices {

// A port that cannot be opened or configured, or a read or write that failed; the message names
// the path and the system's reason.
class SerialError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The line is gone: end of file or a hang-up (a pulled cable, a device switched off, the other
// end of a pseudo-terminal closed). Bytes read before it were returned by earlier reads.
class SerialDisconnected : public SerialError {
 public:
  using SerialError::SerialError;
};

// Options of SerialPort::Open.
struct SerialOptions {
  // Bits per second: 1200, 2400, 4800, 9600, 19200, 38400, 57600 or 115200. Default 9600 (the
  // Fastrak's factory setting). A pseudo-terminal accepts and ignores it.
  int baud = 9600;
  // How long a write may wait for the line to take a byte before it is an error (the device not
  // reading, or flow stopped). Default 2000 ms: a command is a few bytes, taken at once by a
  // device that is alive. Must be positive.
  std::chrono::milliseconds write_timeout{2000};
};

// An open serial line. Move-only; closes on destruction. Invariant: fd() is an open descriptor
// configured raw (or -1 after a move).
class SerialPort {
 public:
  // Throws SerialError naming the path and the reason (no such device, permission, not a tty,
  // an unsupported baud rate).
  static SerialPort Open(const std::string& path, const SerialOptions& options = {});

  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort();

  // Writes all of `bytes`. Throws SerialDisconnected, or SerialError when the line takes no
  // byte for SerialOptions::write_timeout.
  void Write(const std::string& bytes);
  // The bytes available within `timeout` (empty when none arrived). Throws SerialDisconnected
  // when the line is gone and nothing is left to read.
  std::string Read(std::chrono::milliseconds timeout);

  const std::string& path() const { return path_; }
  int fd() const { return fd_; }

 private:
  SerialPort(int fd, std::string path, std::chrono::milliseconds write_timeout)
      : fd_(fd), path_(std::move(path)), write_timeout_(write_timeout) {}
  int fd_ = -1;
  std::string path_;
  std::chrono::milliseconds write_timeout_{2000};
};

}  // namespace colocate::devices
