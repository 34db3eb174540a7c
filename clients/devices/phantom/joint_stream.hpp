#pragma once

// The PHANToM joint stream: a small text protocol that carries an arm's joint readings from
// whatever talks to the arm (an OpenHaptics adapter, openhaptics_adapter.cpp; the simulated arm)
// to Colocate, over a pipe, a loopback TCP socket or a file. One line per sample:
//
//   <t_us> <psi1> <psi2> <psi3> <psi4> <psi5> <psi6> <buttons>\n
//
// - t_us: the sample's time in integer microseconds (the sender's clock; increasing).
// - psi1..psi6: joint readings in radians, in the convention of the model file (MODEL.json):
//   psi1..psi3 the base, shoulder and elbow encoders, psi4..psi6 the gimbal; psi3 relative to
//   link 2 when the model says "joint3": "relative", absolute (from the base) when it says
//   "absolute". Signs as the model's table: a positive reading turns its joint about the
//   table's z_j axis.
// - buttons: a decimal bit mask of at most 32 bits, bit 0 the stylus button (1 pressed).
// Fields are separated by spaces or tabs; '#' starts a comment line; an empty line is skipped.
// The first line may be a header `# colocate-joints 1 joint3=relative|absolute`, which says how
// psi3 is sent (the reader checks it against the model's).
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "calib/phantom/forward_kinematics.hpp"

namespace colocate::devices::phantom {

// One line of the stream.
struct JointSample {
  std::int64_t t_us = 0;
  calib::JointAngles psi_rad{};
  unsigned buttons = 0;
  std::int64_t arrival_us = 0;  // when the reader received its line
  std::uint64_t index = 0;      // 0, 1, ... in stream order
  bool button_pressed() const { return (buttons & 1u) != 0; }
};

// A line that is not a sample; the message names the source, the line number and the field.
class JointStreamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The sender closed the stream (or the socket broke) before the reader was done with it.
class JointStreamClosed : public JointStreamError {
 public:
  using JointStreamError::JointStreamError;
};

// The line of a sample as the protocol spells it (what senders write).
std::string FormatJointLine(const JointSample& sample);
// The header line (with its newline) for a stream whose psi3 is absolute or relative.
std::string JointStreamHeader(bool joint3_absolute);

// Splits bytes into lines and parses them. Throws JointStreamError on a malformed line (or one
// over 4096 bytes, however the bytes were cut into Feed calls); after that the parser is spent
// (the lines before the bad one are still buffered): make a new one to read on.
class JointStreamParser {
 public:
  explicit JointStreamParser(std::string source_name) : source_(std::move(source_name)) {}
  std::vector<JointSample> Feed(const char* data, std::size_t size, std::int64_t arrival_us);
  // What the header said about psi3, if there was a header.
  std::optional<bool> joint3_absolute() const { return joint3_absolute_; }
  // Throws JointStreamError when bytes of an unfinished line remain (a cut last line).
  void Finish() const;

 private:
  std::optional<JointSample> ParseLine(const std::string& line);
  std::string source_;
  std::string partial_;
  std::uint64_t line_number_ = 0;
  std::uint64_t samples_ = 0;
  std::int64_t last_t_us_ = 0;
  std::optional<bool> joint3_absolute_;
};

// A source of joint samples, opened from a specification:
//   stream:PATH            a pipe (FIFO) or character device, read live
//   tcp:127.0.0.1:PORT     a loopback TCP server the reader connects to (loopback only)
//   file:LOG               a recorded stream, read to its end
class JointStreamSource {
 public:
  // Throws JointStreamError naming the specification and the reason (bad form, a host other
  // than 127.0.0.1, cannot open or connect).
  explicit JointStreamSource(const std::string& spec);
  ~JointStreamSource();
  JointStreamSource(const JointStreamSource&) = delete;
  JointStreamSource& operator=(const JointStreamSource&) = delete;

  // The samples whose lines arrive within `timeout` (possibly none). At the end of a file:
  // returns what is left and then sets at_end(). A FIFO gives nothing while no writer has sent
  // anything yet (none opened it, or one opened and left: an adapter restarted); a pipe or socket
  // closed by the sender after sending throws JointStreamClosed (what was returned before stays
  // valid).
  std::vector<JointSample> Read(std::chrono::milliseconds timeout);
  bool at_end() const { return at_end_; }
  bool is_file() const { return is_file_; }
  const JointStreamParser& parser() const { return parser_; }

 private:
  std::string spec_;
  int fd_ = -1;
  bool is_file_ = false;
  bool is_fifo_ = false;
  bool seen_data_ = false;  // a FIFO's end of file before any data: no writer has sent yet
  bool at_end_ = false;
  JointStreamParser parser_;
};

}  // namespace colocate::devices::phantom
