// libFuzzer target: the bytes a device sends, decoded by the Fastrak record parser
// (clients/devices/fastrak/fastrak_protocol.hpp) and the PHANToM joint-stream line parser
// (clients/devices/phantom/joint_stream.hpp). Both are fed from a serial line, a pipe or a socket
// in pieces of whatever size the kernel hands over, so besides crashes and sanitizer reports a
// finding is:
// - a different result for the same bytes fed whole and fed in pieces (records, samples, or the
//   error a malformed line raises);
// - a Fastrak record outside the documented ranges (non-finite, beyond the device's field, a
//   rotation that is not a unit quaternion with w >= 0), or one whose re-encoding in the same
//   configuration does not decode to the same values within the format's rounding;
// - a joint sample whose line as the protocol spells it (FormatJointLine) does not read back.
// The first input byte picks the Fastrak configuration and the piece sizes; the rest is the
// stream. The joint-stream parser refuses with JointStreamError (acquire reports it); the Fastrak
// parser refuses nothing, it skips bytes.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "clients/devices/fastrak/fastrak_protocol.hpp"
#include "clients/devices/phantom/joint_stream.hpp"

namespace {

using namespace colocate::devices;

[[noreturn]] void Finding(const char* what) {
  std::fprintf(stderr, "fuzz: %s\n", what);
  std::abort();
}

// Piece sizes 1..16 from a small linear congruential sequence seeded by the selector byte.
std::vector<std::size_t> Pieces(std::size_t size, unsigned seed) {
  std::vector<std::size_t> out;
  std::uint32_t x = seed * 2654435761u + 1u;
  for (std::size_t at = 0; at < size;) {
    x = x * 1664525u + 1013904223u;
    const std::size_t n = std::min<std::size_t>(1 + (x >> 28), size - at);
    out.push_back(n);
    at += n;
  }
  return out;
}

fastrak::FastrakConfig ConfigFrom(unsigned selector) {
  fastrak::FastrakConfig c;
  c.units = (selector & 1) ? fastrak::Units::kInches : fastrak::Units::kCentimetres;
  c.format = (selector & 2) ? fastrak::Format::kBinary : fastrak::Format::kAscii;
  c.orientation =
      (selector & 4) ? fastrak::OrientationItem::kEuler : fastrak::OrientationItem::kQuaternion;
  c.stylus = c.format == fastrak::Format::kAscii && (selector & 8);
  c.stations = {true, (selector & 16) != 0, false, (selector & 32) != 0};
  return c;
}

void CheckRecord(const fastrak::FastrakConfig& config, const fastrak::FastrakRecord& r) {
  if (r.station < 1 || r.station > 4 || !config.stations[static_cast<std::size_t>(r.station - 1)])
    Finding("a Fastrak record of a station not enabled");
  const double limit_mm = 1000.0 * fastrak::MillimetresPerUnit(config.units);
  if (!r.p_transmitter_mm.allFinite() || r.p_transmitter_mm.cwiseAbs().maxCoeff() >= limit_mm)
    Finding("a Fastrak position non-finite or beyond the device's field");
  const Eigen::Quaterniond& q = r.q_transmitter_receiver;
  if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-9 || q.w() < 0)
    Finding("a Fastrak rotation that is not a unit quaternion with w >= 0");
  if (config.stylus != r.stylus.has_value()) Finding("a Fastrak stylus item present or missing");

  // Re-encoded as the device would send it, it decodes to the same values within the rounding
  // of the format (ASCII: 0.005 units, 0.005 degrees, 0.00005 per quaternion component).
  fastrak::FastrakParser again(config);
  const std::string bytes = fastrak::EncodeRecord(config, r.station, r.status, r.p_transmitter_mm,
                                                  q, r.stylus.value_or(false));
  const auto back = again.Feed(bytes.data(), bytes.size(), 0);
  if (back.size() != 1) Finding("a decoded Fastrak record does not decode again once re-encoded");
  const double mm = fastrak::MillimetresPerUnit(config.units);
  const bool ascii = config.format == fastrak::Format::kAscii;
  const double position_tolerance_mm = ascii ? 0.0051 * mm : 1e-4 * limit_mm;
  if ((back[0].p_transmitter_mm - r.p_transmitter_mm).cwiseAbs().maxCoeff() > position_tolerance_mm)
    Finding("a re-encoded Fastrak position decodes to another value");
  if (back[0].q_transmitter_receiver.angularDistance(q) > 1e-3)
    Finding("a re-encoded Fastrak orientation decodes to another rotation");
  if (back[0].station != r.station || back[0].status != r.status || back[0].stylus != r.stylus)
    Finding("a re-encoded Fastrak header or stylus decodes to another value");
}

void FuzzFastrak(unsigned selector, const char* data, std::size_t size) {
  const fastrak::FastrakConfig config = ConfigFrom(selector);
  fastrak::FastrakParser whole(config);
  const auto records = whole.Feed(data, size, 0);
  fastrak::FastrakParser pieces(config);
  std::vector<fastrak::FastrakRecord> pieced;
  std::size_t at = 0;
  for (std::size_t n : Pieces(size, selector)) {
    for (auto& r : pieces.Feed(data + at, n, 0)) pieced.push_back(r);
    at += n;
  }
  if (pieced.size() != records.size() || pieces.pending_bytes() != whole.pending_bytes() ||
      pieces.stats().discarded_bytes != whole.stats().discarded_bytes)
    Finding("the Fastrak parser frames the same bytes differently fed whole and in pieces");
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (records[i].index != i || pieced[i].index != i)
      Finding("a Fastrak record index out of order");
    if (records[i].station != pieced[i].station ||
        records[i].p_transmitter_mm != pieced[i].p_transmitter_mm ||
        records[i].q_transmitter_receiver.coeffs() != pieced[i].q_transmitter_receiver.coeffs())
      Finding("a Fastrak record decodes differently fed whole and in pieces");
    CheckRecord(config, records[i]);
  }
  if (whole.pending_bytes() >= config.RecordBytes())
    Finding("the Fastrak parser holds a whole record's bytes undecided");
}

// What a joint-stream parser makes of the bytes: its samples, or the error it raised (then the
// samples are those returned before it).
struct JointOutcome {
  std::vector<phantom::JointSample> samples;
  std::optional<std::string> error;
};

JointOutcome ParseJoints(const char* data, const std::vector<std::size_t>& pieces) {
  JointOutcome out;
  phantom::JointStreamParser parser("fuzz");
  try {
    std::size_t at = 0;
    for (std::size_t n : pieces) {
      for (auto& s : parser.Feed(data + at, n, 0)) out.samples.push_back(s);
      at += n;
    }
    parser.Finish();
  } catch (const phantom::JointStreamError& e) {
    out.error = e.what();
  }
  return out;
}

bool SameSample(const phantom::JointSample& a, const phantom::JointSample& b) {
  return a.t_us == b.t_us && a.psi_rad == b.psi_rad && a.buttons == b.buttons && a.index == b.index;
}

void FuzzJointStream(unsigned selector, const char* data, std::size_t size) {
  const JointOutcome whole = ParseJoints(data, {size});
  const JointOutcome pieced = ParseJoints(data, Pieces(size, selector));
  if (whole.error != pieced.error) {
    std::fprintf(stderr, "whole: %s\npieces: %s\n", whole.error.value_or("(none)").c_str(),
                 pieced.error.value_or("(none)").c_str());
    Finding("the joint-stream parser judges the same bytes differently fed whole and in pieces");
  }
  // Fed whole, a failing Feed returns nothing; in pieces, what came before the bad line.
  if (!whole.error) {
    if (whole.samples.size() != pieced.samples.size())
      Finding("the joint-stream parser returns different samples fed whole and in pieces");
    for (std::size_t i = 0; i < whole.samples.size(); ++i) {
      if (!SameSample(whole.samples[i], pieced.samples[i]))
        Finding("a joint sample parses differently fed whole and in pieces");
    }
  }
  // Each sample, spelled as the protocol says, reads back (9 decimals: within 1e-9 rad).
  std::string respelled;
  for (const auto& s : pieced.samples) respelled += phantom::FormatJointLine(s);
  const JointOutcome back = ParseJoints(respelled.data(), {respelled.size()});
  if (back.error) {
    std::fprintf(stderr, "%s\n", back.error->c_str());
    Finding("a parsed joint sample, spelled by FormatJointLine, is refused");
  }
  if (back.samples.size() != pieced.samples.size())
    Finding("respelled joint samples lost or added");
  for (std::size_t i = 0; i < back.samples.size(); ++i) {
    const auto& a = back.samples[i];
    const auto& b = pieced.samples[i];
    bool same = a.t_us == b.t_us && a.buttons == b.buttons;
    for (std::size_t j = 0; j < 6; ++j)
      same = same && std::abs(a.psi_rad[j] - b.psi_rad[j]) <= 1e-9;
    if (!same) Finding("a respelled joint sample reads back as another value");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const unsigned selector = data[0];
  const char* stream = reinterpret_cast<const char*>(data + 1);
  // Neither parser throws anything but JointStreamError (caught in ParseJoints): any exception
  // escaping here, EncodeRecord refusing a decoded record included, aborts as a finding.
  FuzzFastrak(selector, stream, size - 1);
  FuzzJointStream(selector, stream, size - 1);
  return 0;
}
