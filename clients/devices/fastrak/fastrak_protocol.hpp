#pragma once

// The Polhemus Fastrak serial protocol (3SPACE FASTRAK User Manual, OPM00PI002 rev. G): the
// configuration commands a host sends, and the framing and decoding of the system data records
// the device answers with. Pure: bytes in, records out; the serial port is fastrak_device.hpp.
//
// Conventions (what the decoded FastrakRecord holds):
// - Position: item 2, x,y,z of the receiver in the transmitter frame, in the units the device was
//   told (`U` inches, `u` centimetres), converted to millimetres (1 in = 25.4 mm, 1 cm = 10 mm).
// - Euler angles: item 4, azimuth, elevation, roll in degrees. The receiver's orientation in the
//   transmitter frame is R = Rz(azimuth) * Ry(elevation) * Rx(roll) (Fastrak's Z-Y-X order:
//   azimuth about the transmitter's z, then elevation about the new y, then roll about the new
//   x). R maps receiver coordinates into transmitter coordinates.
// - Quaternion: item 11, Q0..Q3 with Q0 the scalar part (the device sends w, x, y, z) of the
//   same rotation R; the record's q_transmitter_receiver is that quaternion, w first as the
//   project's files are, sign chosen with w >= 0.
// - ASCII fields are fixed width and right-aligned, so neighbours may touch: Sxxx.xx (7
//   characters: sign or space, digits, point, 2 decimals) for positions and angles, Sx.xxxx (7)
//   for quaternion components. Binary fields are IEEE-754 single floats, least significant byte
//   first (the manual's Intel order).
// - A record is '0', the station '1'..'4', a status byte (space, or the last BIT error code as a
//   printable character), then the output list's items in order.
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace colocate::devices::fastrak {

enum class Units { kInches, kCentimetres };
enum class Format { kAscii, kBinary };
enum class OrientationItem { kEuler, kQuaternion };

// Output-list items this reader understands (the manual's item numbers).
enum class Item : int {
  kSpace = 0,        // one ASCII space
  kCrLf = 1,         // carriage return, line feed
  kPosition = 2,     // x, y, z
  kEuler = 4,        // azimuth, elevation, roll (degrees)
  kQuaternion = 11,  // Q0 (w), Q1, Q2, Q3
  kStylus = 16,      // stylus switch, '0' or '1' (ASCII format only here)
};

// What a host configures the device to send, and so what the parser expects. Invariants (checked
// by Validate): at least one station enabled; the output list holds position and one
// orientation; the stylus item only in ASCII.
struct FastrakConfig {
  // Default centimetres (what the device powers up in is inches; the reader always sends it).
  Units units = Units::kCentimetres;
  // Default ASCII (the device's power-up format).
  Format format = Format::kAscii;
  // Default quaternions (no gimbal lock near elevation +-90 degrees).
  OrientationItem orientation = OrientationItem::kQuaternion;
  // Stations 1..4 enabled: default station 1 only.
  std::array<bool, 4> stations{true, false, false, false};
  // Append the stylus switch (item 16) to every record. Default off.
  bool stylus = false;
  // Hemisphere of operation (the `H` command's vector), transmitter frame. Default +x.
  Eigen::Vector3i hemisphere = Eigen::Vector3i(1, 0, 0);

  // Throws std::invalid_argument naming the field and the reason.
  void Validate() const;
  // The output list sent with `O`: position, orientation, [stylus], CR LF.
  std::vector<Item> OutputList() const;
  // Bytes of one record (header included) in this configuration.
  std::size_t RecordBytes() const;
  int EnabledStationCount() const;
};

// The commands that put a device into `config` (in the order to send them): continuous off,
// station enables, hemisphere and output list per enabled station, units, format. Each string is
// one command as sent on the wire (multi-character ones end in CR).
std::vector<std::string> ConfigurationCommands(const FastrakConfig& config);
inline constexpr char kPollCommand = 'P';
inline constexpr char kContinuousOn = 'C';
inline constexpr char kContinuousOff = 'c';

// The rotation of Fastrak Euler angles (degrees, conventions above) as a unit quaternion.
Eigen::Quaterniond EulerDegToQuaternion(double azimuth_deg, double elevation_deg, double roll_deg);
// Millimetres per unit the device reports in.
double MillimetresPerUnit(Units units);

// One decoded system data record.
struct FastrakRecord {
  int station = 1;              // 1..4
  char status = ' ';            // ' ' or the device's last BIT error code
  std::int64_t arrival_us = 0;  // when its last byte was handed to the parser
  std::uint64_t index = 0;      // its position among the records this parser produced (0, 1, ...)
  Eigen::Vector3d p_transmitter_mm = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_transmitter_receiver = Eigen::Quaterniond::Identity();
  // What the device sent, before conversion (one of the two is set).
  std::optional<Eigen::Vector3d> euler_deg;
  std::optional<std::array<double, 4>> quaternion_wxyz;
  std::optional<bool> stylus;

  Eigen::Isometry3d X_transmitter_receiver() const;
};

// Counts of what the parser has seen; `discarded_bytes` are bytes that belonged to no valid
// record (garbage, a record cut by dropped bytes, command echoes).
struct ParserStats {
  std::uint64_t records = 0;
  std::uint64_t discarded_bytes = 0;
  std::uint64_t resyncs = 0;  // times it had to skip bytes to find the next record
};

// Frames and decodes a byte stream of records. Feed it bytes as they arrive; complete records
// come out in order. A candidate record is accepted only if every field parses in its fixed
// format (ASCII) or is a plausible value (binary: finite, |position| within the device's
// range, angles in range, |q| = 1 within 1e-3); otherwise one byte is discarded and the search
// moves on, so garbage, dropped bytes and a start mid-record resynchronise by themselves.
class FastrakParser {
 public:
  // Throws std::invalid_argument for an invalid config.
  explicit FastrakParser(const FastrakConfig& config);

  // Appends bytes received at arrival_us and returns the records they complete.
  std::vector<FastrakRecord> Feed(const char* data, std::size_t size, std::int64_t arrival_us);
  // Bytes held waiting for the rest of a record.
  std::size_t pending_bytes() const { return buffer_.size(); }
  const ParserStats& stats() const { return stats_; }
  const FastrakConfig& config() const { return config_; }

 private:
  // Decodes a record at buffer_[0..record_bytes_) or returns nothing if it is not one.
  std::optional<FastrakRecord> Decode(const char* p) const;

  FastrakConfig config_;
  std::vector<Item> items_;
  std::size_t record_bytes_ = 0;
  std::string buffer_;
  ParserStats stats_;
  bool skipping_ = false;
};

// Encodes one record as the device would send it (used by the simulated Fastrak and by tests of
// the framing). p_transmitter_mm is converted to the config's units and rounded to the format's
// precision; the orientation item is the config's.
std::string EncodeRecord(const FastrakConfig& config, int station, char status,
                         const Eigen::Vector3d& p_transmitter_mm,
                         const Eigen::Quaterniond& q_transmitter_receiver, bool stylus = false);

// Fastrak Euler angles (degrees: azimuth, elevation in [-90, 90], roll) of a rotation; the
// inverse of EulerDegToQuaternion away from elevation +-90. At elevation +-90 (gimbal lock) the
// roll is 0 and the azimuth carries the rest, so the angles still give back the rotation.
Eigen::Vector3d QuaternionToEulerDeg(const Eigen::Quaterniond& q);

}  // namespace colocate::devices::fastrak
