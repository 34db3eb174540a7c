#pragma once

// A Fastrak on a serial line: configures it (fastrak_protocol.hpp's commands), polls it (`P`) or
// lets it stream (`C`/`c`), and decodes what arrives, stamping each record on arrival. Every
// received byte may be kept in a byte log (with its arrival time), which ReadFastrakLog decodes
// later with the same parser: a lab records once and calibrates later.
#include <chrono>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "clients/devices/fastrak/fastrak_protocol.hpp"
#include "clients/devices/serial/serial_port.hpp"

namespace colocate::devices::fastrak {

// The device answered nothing (or nothing decodable) in time.
class FastrakTimeout : public SerialError {
 public:
  using SerialError::SerialError;
};

// Writes a byte log: a header line naming the configuration, then chunks of received bytes
// (little-endian int64 arrival_us, uint32 size, the bytes). Flushed after each chunk.
class FastrakByteLog {
 public:
  // Throws std::runtime_error naming the path when it cannot be created.
  FastrakByteLog(const std::string& path, const FastrakConfig& config);
  void Append(const std::string& bytes, std::int64_t arrival_us);

 private:
  std::ofstream out_;
  std::string path_;
};

// Options of FastrakDevice.
struct FastrakDeviceOptions {
  FastrakConfig config;
  SerialOptions serial;
  // How long a poll waits for one record per enabled station before FastrakTimeout. Default 2 s.
  std::chrono::milliseconds reply_timeout{2000};
  // Pause after the configuration commands, for the device to apply them, during which what
  // arrives is read and discarded (records of the old configuration). Default 100 ms.
  std::chrono::milliseconds settle{100};
  // Empty (default): no byte log. Else every byte received is logged there.
  std::string byte_log_path;
};

// Microseconds since the Unix epoch, the arrival stamp of records.
std::int64_t NowUs();

// A configured Fastrak. Thread-compatible. Records already returned stay valid whatever happens
// to the line later; a pulled cable surfaces as SerialDisconnected from the next read.
class FastrakDevice {
 public:
  // Opens `path` (a serial port or a pseudo-terminal slave), sends the configuration and waits
  // `settle`. Throws SerialError (open/configure) or std::invalid_argument (a bad config).
  FastrakDevice(const std::string& path, const FastrakDeviceOptions& options);

  // One `P`: a record from every enabled station. Throws FastrakTimeout naming the stations
  // still missing, SerialDisconnected when the line goes.
  std::vector<FastrakRecord> Poll();
  void StartContinuous();
  void StopContinuous();
  // The records completed by the bytes that arrive within `timeout` (possibly none). Throws
  // SerialDisconnected when the line is gone.
  std::vector<FastrakRecord> Read(std::chrono::milliseconds timeout);

  const ParserStats& stats() const { return parser_.stats(); }
  const FastrakConfig& config() const { return options_.config; }
  const std::string& path() const { return port_.path(); }

 private:
  std::vector<FastrakRecord> ReadChunk(std::chrono::milliseconds timeout);

  FastrakDeviceOptions options_;
  SerialPort port_;
  FastrakParser parser_;
  std::unique_ptr<FastrakByteLog> log_;
};

// A byte log decoded: its configuration, the records and what the parser discarded.
struct FastrakLog {
  FastrakConfig config;
  std::vector<FastrakRecord> records;
  ParserStats stats;
  bool truncated = false;  // the last chunk was cut short (the recording stopped mid-write)
};

// Reads a byte log written by FastrakByteLog. Throws std::runtime_error naming the path and what
// is wrong (not a log, a bad header field).
FastrakLog ReadFastrakLog(const std::string& path);

// The header line of a log of `config` (without the newline), and its inverse.
std::string LogHeader(const FastrakConfig& config);
FastrakConfig ParseLogHeader(const std::string& line, const std::string& path);

}  // namespace colocate::devices::fastrak
