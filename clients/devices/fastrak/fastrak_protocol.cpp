#include "clients/devices/fastrak/fastrak_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"

namespace colocate::devices::fastrak {
namespace {

constexpr int kAsciiFieldWidth = 7;
constexpr int kPositionDecimals = 2;    // Sxxx.xx
constexpr int kQuaternionDecimals = 4;  // Sx.xxxx

int ValueCount(Item item) {
  switch (item) {
    case Item::kPosition:
    case Item::kEuler:
      return 3;
    case Item::kQuaternion:
      return 4;
    default:
      return 0;
  }
}

std::size_t ItemBytes(Item item, Format format) {
  switch (item) {
    case Item::kSpace:
    case Item::kStylus:
      return 1;
    case Item::kCrLf:
      return 2;
    default:
      return static_cast<std::size_t>(ValueCount(item)) *
             (format == Format::kAscii ? kAsciiFieldWidth : 4);
  }
}

// A right-aligned fixed-width ASCII number: spaces, an optional sign, digits, a point at
// width - decimals - 1, then exactly `decimals` digits.
bool ParseAsciiField(const char* f, int decimals, double* out) {
  const int point = kAsciiFieldWidth - decimals - 1;
  int i = 0;
  while (i < point && f[i] == ' ') ++i;
  if (i < point && (f[i] == '-' || f[i] == '+')) ++i;
  if (i >= point) return false;  // no digit before the point
  for (; i < point; ++i) {
    if (f[i] < '0' || f[i] > '9') return false;
  }
  if (f[point] != '.') return false;
  for (i = point + 1; i < kAsciiFieldWidth; ++i) {
    if (f[i] < '0' || f[i] > '9') return false;
  }
  char text[kAsciiFieldWidth + 1];
  std::memcpy(text, f, kAsciiFieldWidth);
  text[kAsciiFieldWidth] = '\0';
  *out = std::strtod(text, nullptr);
  return true;
}

float ReadFloatLe(const char* p) {
  std::uint32_t bits = 0;
  for (int i = 3; i >= 0; --i) {
    bits = (bits << 8) | static_cast<unsigned char>(p[i]);
  }
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

void AppendFloatLe(std::string* out, double value) {
  const float f = static_cast<float>(value);
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

void AppendAscii(std::string* out, double value, int decimals, const char* what) {
  if (std::abs(value) < 0.5 * std::pow(10.0, -decimals)) value = 0.0;  // never "-0.00"
  char text[32];
  std::snprintf(text, sizeof text, "%*.*f", kAsciiFieldWidth, decimals, value);
  if (std::strlen(text) != kAsciiFieldWidth) {
    throw std::invalid_argument(std::string("Fastrak record: ") + what + " " + text +
                                " does not fit the 7-character ASCII field");
  }
  out->append(text);
}

bool IsStationByte(char c) { return c >= '1' && c <= '4'; }
bool IsStatusByte(char c) { return c >= 0x20 && c <= 0x7e; }

}  // namespace

void FastrakConfig::Validate() const {
  if (EnabledStationCount() == 0) {
    throw std::invalid_argument("Fastrak stations: at least one of stations 1..4 must be enabled");
  }
  if (stylus && format == Format::kBinary) {
    throw std::invalid_argument(
        "Fastrak stylus: the stylus item is read in ASCII format only (its binary form is not "
        "decoded here)");
  }
  if (hemisphere.isZero()) {
    throw std::invalid_argument("Fastrak hemisphere: the vector must not be zero");
  }
}

std::vector<Item> FastrakConfig::OutputList() const {
  std::vector<Item> items{
      Item::kPosition, orientation == OrientationItem::kEuler ? Item::kEuler : Item::kQuaternion};
  if (stylus) items.push_back(Item::kStylus);
  items.push_back(Item::kCrLf);
  return items;
}

std::size_t FastrakConfig::RecordBytes() const {
  std::size_t bytes = 3;
  for (Item item : OutputList()) bytes += ItemBytes(item, format);
  return bytes;
}

int FastrakConfig::EnabledStationCount() const {
  int n = 0;
  for (bool on : stations) n += on ? 1 : 0;
  return n;
}

std::vector<std::string> ConfigurationCommands(const FastrakConfig& config) {
  config.Validate();
  std::vector<std::string> commands{std::string(1, kContinuousOff)};
  std::string list;
  for (Item item : config.OutputList()) list += "," + std::to_string(static_cast<int>(item));
  for (int s = 1; s <= 4; ++s) {
    const bool on = config.stations[static_cast<std::size_t>(s - 1)];
    commands.push_back("l" + std::to_string(s) + "," + (on ? "1" : "0") + "\r");
    if (!on) continue;
    commands.push_back("H" + std::to_string(s) + "," + std::to_string(config.hemisphere.x()) + "," +
                       std::to_string(config.hemisphere.y()) + "," +
                       std::to_string(config.hemisphere.z()) + "\r");
    commands.push_back("O" + std::to_string(s) + list + "\r");
  }
  commands.push_back(config.units == Units::kInches ? "U" : "u");
  commands.push_back(config.format == Format::kAscii ? "F" : "f");
  return commands;
}

Eigen::Quaterniond EulerDegToQuaternion(double azimuth_deg, double elevation_deg, double roll_deg) {
  Eigen::Quaterniond q =
      Eigen::AngleAxisd(calib::DegToRad(azimuth_deg), Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(calib::DegToRad(elevation_deg), Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(calib::DegToRad(roll_deg), Eigen::Vector3d::UnitX());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

Eigen::Vector3d QuaternionToEulerDeg(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const double cos_elevation = std::hypot(R(0, 0), R(1, 0));
  const double elevation = std::atan2(-R(2, 0), cos_elevation);
  if (cos_elevation < 1e-9) {
    // Gimbal lock: azimuth and roll turn about the same axis and only their difference (or sum)
    // is defined; the first and second columns are rounding noise there. Roll 0 is the choice:
    // then R(0,1) = -sin(azimuth) and R(1,1) = cos(azimuth) at elevation +90 and -90 alike.
    return {calib::RadToDeg(std::atan2(-R(0, 1), R(1, 1))), calib::RadToDeg(elevation), 0.0};
  }
  const double azimuth = std::atan2(R(1, 0), R(0, 0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return {calib::RadToDeg(azimuth), calib::RadToDeg(elevation), calib::RadToDeg(roll)};
}

double MillimetresPerUnit(Units units) { return units == Units::kInches ? 25.4 : 10.0; }

Eigen::Isometry3d FastrakRecord::X_transmitter_receiver() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q_transmitter_receiver.toRotationMatrix();
  X.translation() = p_transmitter_mm;
  return X;
}

FastrakParser::FastrakParser(const FastrakConfig& config)
    : config_(config), items_(config.OutputList()), record_bytes_(config.RecordBytes()) {
  config_.Validate();
}

std::optional<FastrakRecord> FastrakParser::Decode(const char* p) const {
  FastrakRecord r;
  r.station = p[1] - '0';
  r.status = p[2];
  const char* f = p + 3;
  const bool ascii = config_.format == Format::kAscii;
  const double mm = MillimetresPerUnit(config_.units);
  for (Item item : items_) {
    const std::size_t bytes = ItemBytes(item, config_.format);
    switch (item) {
      case Item::kSpace:
        if (f[0] != ' ') return std::nullopt;
        break;
      case Item::kCrLf:
        if (f[0] != '\r' || f[1] != '\n') return std::nullopt;
        break;
      case Item::kStylus:
        if (f[0] != '0' && f[0] != '1') return std::nullopt;
        r.stylus = f[0] == '1';
        break;
      case Item::kPosition:
      case Item::kEuler:
      case Item::kQuaternion: {
        const int n = ValueCount(item);
        const int decimals = item == Item::kQuaternion ? kQuaternionDecimals : kPositionDecimals;
        std::array<double, 4> v{};
        for (int i = 0; i < n; ++i) {
          if (ascii) {
            if (!ParseAsciiField(f + i * kAsciiFieldWidth, decimals, &v[i])) return std::nullopt;
          } else {
            v[i] = ReadFloatLe(f + 4 * i);
            if (!std::isfinite(v[i])) return std::nullopt;
          }
        }
        if (item == Item::kPosition) {
          for (int i = 0; i < 3; ++i) {
            if (std::abs(v[i]) >= 1000.0)
              return std::nullopt;  // beyond any field the device reports
          }
          r.p_transmitter_mm = Eigen::Vector3d(v[0], v[1], v[2]) * mm;
        } else if (item == Item::kEuler) {
          if (std::abs(v[0]) > 180.01 || std::abs(v[1]) > 90.01 || std::abs(v[2]) > 180.01) {
            return std::nullopt;
          }
          r.euler_deg = Eigen::Vector3d(v[0], v[1], v[2]);
          r.q_transmitter_receiver = EulerDegToQuaternion(v[0], v[1], v[2]);
        } else {
          const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
          if (std::abs(norm - 1.0) > calib::kRotationTolerance) return std::nullopt;
          r.quaternion_wxyz = v;
          Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
          q.normalize();
          if (q.w() < 0) q.coeffs() = -q.coeffs();
          r.q_transmitter_receiver = q;
        }
        break;
      }
    }
    f += bytes;
  }
  return r;
}

std::vector<FastrakRecord> FastrakParser::Feed(const char* data, std::size_t size,
                                               std::int64_t arrival_us) {
  buffer_.append(data, size);
  std::vector<FastrakRecord> out;
  std::size_t pos = 0;
  const auto discard = [&] {
    ++stats_.discarded_bytes;
    if (!skipping_) ++stats_.resyncs;
    skipping_ = true;
    ++pos;
  };
  while (pos < buffer_.size()) {
    const std::size_t left = buffer_.size() - pos;
    const char* p = buffer_.data() + pos;
    if (p[0] != '0') {
      discard();
      continue;
    }
    if (left >= 2 &&
        (!IsStationByte(p[1]) || !config_.stations[static_cast<std::size_t>(p[1] - '1')])) {
      discard();
      continue;
    }
    if (left >= 3 && !IsStatusByte(p[2])) {
      discard();
      continue;
    }
    if (left < record_bytes_) break;  // wait for the rest
    std::optional<FastrakRecord> r = Decode(p);
    if (!r) {
      discard();
      continue;
    }
    r->arrival_us = arrival_us;
    r->index = stats_.records++;
    skipping_ = false;
    out.push_back(*r);
    pos += record_bytes_;
  }
  buffer_.erase(0, pos);
  return out;
}

std::string EncodeRecord(const FastrakConfig& config, int station, char status,
                         const Eigen::Vector3d& p_transmitter_mm,
                         const Eigen::Quaterniond& q_transmitter_receiver, bool stylus) {
  config.Validate();
  if (station < 1 || station > 4) {
    throw std::invalid_argument("Fastrak record: station must be 1..4, got " +
                                std::to_string(station));
  }
  std::string out{'0', static_cast<char>('0' + station), status};
  const bool ascii = config.format == Format::kAscii;
  const auto put = [&](double value, int decimals, const char* what) {
    if (ascii) {
      AppendAscii(&out, value, decimals, what);
    } else {
      AppendFloatLe(&out, value);
    }
  };
  Eigen::Quaterniond q = q_transmitter_receiver.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  for (Item item : config.OutputList()) {
    switch (item) {
      case Item::kSpace:
        out.push_back(' ');
        break;
      case Item::kCrLf:
        out += "\r\n";
        break;
      case Item::kStylus:
        out.push_back(stylus ? '1' : '0');
        break;
      case Item::kPosition: {
        const Eigen::Vector3d p = p_transmitter_mm / MillimetresPerUnit(config.units);
        for (int i = 0; i < 3; ++i) put(p[i], kPositionDecimals, "position");
        break;
      }
      case Item::kEuler: {
        const Eigen::Vector3d e = QuaternionToEulerDeg(q);
        for (int i = 0; i < 3; ++i) put(e[i], kPositionDecimals, "angle");
        break;
      }
      case Item::kQuaternion:
        put(q.w(), kQuaternionDecimals, "quaternion");
        put(q.x(), kQuaternionDecimals, "quaternion");
        put(q.y(), kQuaternionDecimals, "quaternion");
        put(q.z(), kQuaternionDecimals, "quaternion");
        break;
    }
  }
  return out;
}

}  // namespace colocate::devices::fastrak
