// The Fastrak record formats against values worked by hand from the manual's formats and the
// stated conventions (fastrak_protocol.hpp): never computed with the code under test.
#include "clients/devices/fastrak/fastrak_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace colocate::devices::fastrak {
namespace {

const double kHalfSqrt2 = std::sqrt(0.5);

FastrakConfig Config(Units units, Format format, OrientationItem orientation) {
  FastrakConfig c;
  c.units = units;
  c.format = format;
  c.orientation = orientation;
  return c;
}

std::vector<FastrakRecord> FeedAll(FastrakParser& parser, const std::string& bytes) {
  return parser.Feed(bytes.data(), bytes.size(), 42);
}

void ExpectQuaternion(const Eigen::Quaterniond& q, double w, double x, double y, double z) {
  EXPECT_NEAR(q.w(), w, 1e-9);
  EXPECT_NEAR(q.x(), x, 1e-9);
  EXPECT_NEAR(q.y(), y, 1e-9);
  EXPECT_NEAR(q.z(), z, 1e-9);
}

TEST(FastrakProtocol, AsciiFieldsThatTouchAreSplitByWidthCentimetresToMillimetres) {
  FastrakParser parser(Config(Units::kCentimetres, Format::kAscii, OrientationItem::kEuler));
  // x = -4.09 cm and y = -155.33 cm touch; z = 12.50 cm; azimuth 90 degrees.
  const auto records = FeedAll(parser, "01   -4.09-155.33  12.50  90.00   0.00   0.00\r\n");
  ASSERT_EQ(records.size(), 1u);
  const FastrakRecord& r = records[0];
  EXPECT_EQ(r.station, 1);
  EXPECT_EQ(r.status, ' ');
  EXPECT_EQ(r.arrival_us, 42);
  EXPECT_NEAR(r.p_transmitter_mm.x(), -40.9, 1e-9);
  EXPECT_NEAR(r.p_transmitter_mm.y(), -1553.3, 1e-9);
  EXPECT_NEAR(r.p_transmitter_mm.z(), 125.0, 1e-9);
  // Azimuth 90 about z: cos 45, 0, 0, sin 45.
  ExpectQuaternion(r.q_transmitter_receiver, kHalfSqrt2, 0, 0, kHalfSqrt2);
  ASSERT_TRUE(r.euler_deg);
  EXPECT_NEAR(r.euler_deg->x(), 90.0, 1e-12);
}

TEST(FastrakProtocol, EulerAnglesComposeZThenYThenX) {
  // Elevation 90 alone is a rotation about y: the receiver's x axis points along -z.
  const Eigen::Quaterniond el = EulerDegToQuaternion(0, 90, 0);
  ExpectQuaternion(el, kHalfSqrt2, 0, kHalfSqrt2, 0);
  // Roll 90 alone is about x: the receiver's y axis points along +z.
  ExpectQuaternion(EulerDegToQuaternion(0, 0, 90), kHalfSqrt2, kHalfSqrt2, 0, 0);
  // Azimuth 90 then elevation 90: Rz(90) Ry(90). By hand: Ry(90) takes x to -z, Rz(90) keeps
  // -z, so x -> -z; Ry(90) keeps y, Rz(90) takes y to -x, so y -> -x; z -> x -> y.
  const Eigen::Matrix3d R = EulerDegToQuaternion(90, 90, 0).toRotationMatrix();
  EXPECT_TRUE(R.col(0).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12)) << R;
  EXPECT_TRUE(R.col(1).isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12)) << R;
  EXPECT_TRUE(R.col(2).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12)) << R;
  // The same as a quaternion, worked by hand: (c,0,0,s)(c,0,s,0) with c = s = sqrt(1/2) is
  // (1/2, -1/2, 1/2, 1/2).
  ExpectQuaternion(EulerDegToQuaternion(90, 90, 0), 0.5, -0.5, 0.5, 0.5);
}

TEST(FastrakProtocol, QuaternionIsSentWFirstAndInchesAre25Point4Millimetres) {
  FastrakConfig c = Config(Units::kInches, Format::kAscii, OrientationItem::kQuaternion);
  c.stations = {false, true, false, false};
  FastrakParser parser(c);
  const auto records = FeedAll(parser, "02    1.00   2.00  -3.00 0.5000-0.5000 0.5000 0.5000\r\n");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].station, 2);
  EXPECT_NEAR(records[0].p_transmitter_mm.x(), 25.4, 1e-9);
  EXPECT_NEAR(records[0].p_transmitter_mm.y(), 50.8, 1e-9);
  EXPECT_NEAR(records[0].p_transmitter_mm.z(), -76.2, 1e-9);
  ExpectQuaternion(records[0].q_transmitter_receiver, 0.5, -0.5, 0.5, 0.5);
}

TEST(FastrakProtocol, BinaryFieldsAreLittleEndianIeeeFloats) {
  FastrakParser parser(Config(Units::kCentimetres, Format::kBinary, OrientationItem::kQuaternion));
  // 1.0f = 0x3F800000, -2.5f = 0xC0200000, 10.0f = 0x41200000, 0.0f, least significant first.
  const std::string one("\x00\x00\x80\x3f", 4), m25("\x00\x00\x20\xc0", 4),
      ten("\x00\x00\x20\x41", 4), zero("\x00\x00\x00\x00", 4);
  const std::string record =
      std::string("01 ") + one + m25 + ten + one + zero + zero + zero + "\r\n";
  ASSERT_EQ(record.size(), 3u + 12 + 16 + 2);
  const auto records = FeedAll(parser, record);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].p_transmitter_mm, Eigen::Vector3d(10.0, -25.0, 100.0));
  ExpectQuaternion(records[0].q_transmitter_receiver, 1, 0, 0, 0);
}

TEST(FastrakProtocol, GarbageAndACutRecordAreSkippedAndTheNextRecordsFramed) {
  FastrakParser parser(Config(Units::kCentimetres, Format::kAscii, OrientationItem::kEuler));
  const std::string fields = "   1.00   2.00   3.00   0.00   0.00   0.00\r\n";
  const std::string good = "01 " + fields;
  // Garbage that looks like a header, a record with 5 bytes dropped, a field with a letter.
  const std::string cut = "01 " + fields.substr(0, 10) + fields.substr(15);
  std::string bad_field = good;
  bad_field[12] = 'X';
  const std::string stream = "01 \x7f\x02zz" + good + cut + bad_field + good + good;
  // Fed in pieces of 5 bytes: records split across reads are framed all the same.
  std::vector<FastrakRecord> records;
  for (std::size_t i = 0; i < stream.size(); i += 5) {
    const std::string piece = stream.substr(i, 5);
    for (auto& r : parser.Feed(piece.data(), piece.size(), static_cast<std::int64_t>(i))) {
      records.push_back(r);
    }
  }
  ASSERT_EQ(records.size(), 3u);
  for (const auto& r : records) {
    EXPECT_EQ(r.p_transmitter_mm, Eigen::Vector3d(10, 20, 30));
  }
  EXPECT_EQ(records[0].index, 0u);
  EXPECT_EQ(records[2].index, 2u);
  EXPECT_EQ(parser.stats().discarded_bytes, 7 + cut.size() + bad_field.size());
  EXPECT_EQ(parser.stats().resyncs, 2u);
  // A record's stamp is the arrival of the piece holding its last byte.
  const std::size_t end_of_first = 7 + good.size() - 1;
  EXPECT_EQ(records[0].arrival_us, static_cast<std::int64_t>(end_of_first / 5 * 5));
}

// Seeded random garbage (bytes of every value, runs that start like a header) between 300
// records, fed in random pieces: every record comes out, in order and exact, and nothing else.
TEST(FastrakProtocol, RandomGarbageBetweenRecordsNeverLosesOrInventsOne) {
  for (const Format format : {Format::kAscii, Format::kBinary}) {
    FastrakConfig c = Config(Units::kCentimetres, format, OrientationItem::kQuaternion);
    c.stations = {true, true, false, false};
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> byte(0, 255), run(0, 12), coin(0, 3);
    std::string stream;
    std::vector<std::string> records;
    for (int i = 0; i < 300; ++i) {
      for (int g = run(rng); g > 0; --g) {
        stream.push_back(coin(rng) == 0 ? '0' : static_cast<char>(byte(rng)));
        if (coin(rng) == 0) stream += "01 ";  // a header with nothing valid behind it
      }
      const int station = 1 + i % 2;
      const std::string record = EncodeRecord(
          c, station, ' ', Eigen::Vector3d(10.0 * i - 1500.0, 3.0 * i, -2.0 * i),
          EulerDegToQuaternion(i % 360 - 180.0, (i * 7) % 170 - 85.0, (i * 13) % 360 - 180.0));
      records.push_back(record);
      stream += record;
    }
    FastrakParser parser(c);
    std::vector<FastrakRecord> got;
    std::uniform_int_distribution<std::size_t> piece(1, 64);
    for (std::size_t at = 0; at < stream.size();) {
      const std::size_t n = std::min(piece(rng), stream.size() - at);
      for (auto& r : parser.Feed(stream.data() + at, n, 0)) got.push_back(r);
      at += n;
    }
    ASSERT_EQ(got.size(), records.size()) << (format == Format::kAscii ? "ascii" : "binary");
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].station, 1 + static_cast<int>(i % 2));
      EXPECT_NEAR(got[i].p_transmitter_mm.x(), 10.0 * i - 1500.0, 0.06) << i;
    }
  }
}

TEST(FastrakProtocol, RecordsOfADisabledStationAreNotTaken) {
  FastrakParser parser(Config(Units::kCentimetres, Format::kAscii, OrientationItem::kEuler));
  const auto records =
      FeedAll(parser, "03 " + std::string("   1.00   2.00   3.00   0.00   0.00   0.00\r\n"));
  EXPECT_TRUE(records.empty());
}

TEST(FastrakProtocol, ConfigurationCommandsAsTheManualSpellsThem) {
  FastrakConfig c = Config(Units::kInches, Format::kBinary, OrientationItem::kEuler);
  c.stations = {true, false, true, false};
  const std::vector<std::string> expected{"c",      "l1,1\r", "H1,1,0,0\r", "O1,2,4,1\r",
                                          "l2,0\r", "l3,1\r", "H3,1,0,0\r", "O3,2,4,1\r",
                                          "l4,0\r", "U",      "f"};
  EXPECT_EQ(ConfigurationCommands(c), expected);
  c.orientation = OrientationItem::kQuaternion;
  c.units = Units::kCentimetres;
  c.format = Format::kAscii;
  c.stations = {true, false, false, false};
  EXPECT_EQ(ConfigurationCommands(c),
            (std::vector<std::string>{"c", "l1,1\r", "H1,1,0,0\r", "O1,2,11,1\r", "l2,0\r",
                                      "l3,0\r", "l4,0\r", "u", "F"}));
}

TEST(FastrakProtocol, EncodedRecordsAreWhatTheParserReads) {
  FastrakConfig c = Config(Units::kInches, Format::kAscii, OrientationItem::kEuler);
  const std::string text = EncodeRecord(c, 1, ' ', Eigen::Vector3d(-103.886, -3945.382, 25.4),
                                        EulerDegToQuaternion(90, 0, 0));
  // -103.886 mm = -4.09 in, -3945.382 mm = -155.33 in: the fields touch, as the device's do.
  EXPECT_EQ(text, "01   -4.09-155.33   1.00  90.00   0.00   0.00\r\n");
}

// Found by tests/fuzz/device_streams_fuzz: at elevation +-90 degrees (gimbal lock) azimuth and
// roll turn about the same axis, and the Euler angles of the encoder came from atan2 of rounding
// noise, so the simulated Fastrak sent another rotation. By hand: Rz(30) Ry(90) takes the
// receiver's y axis to Rz(30) y = (-sin 30, cos 30, 0) = (-0.5, 0.866, 0); roll 0 is the choice.
TEST(FastrakProtocol, EulerAnglesAtGimbalLockKeepTheRotation) {
  for (double elevation : {90.0, -90.0}) {
    const Eigen::Quaterniond q = EulerDegToQuaternion(30, elevation, 0);
    const Eigen::Vector3d e = QuaternionToEulerDeg(q);
    EXPECT_NEAR(e.x(), 30.0, 1e-6) << elevation;
    EXPECT_NEAR(e.y(), elevation, 1e-6);
    EXPECT_NEAR(e.z(), 0.0, 1e-6);
    FastrakConfig c = Config(Units::kCentimetres, Format::kAscii, OrientationItem::kEuler);
    const std::string text = EncodeRecord(c, 1, ' ', Eigen::Vector3d(100, 200, 300), q);
    FastrakParser parser(c);
    const auto records = FeedAll(parser, text);
    ASSERT_EQ(records.size(), 1u) << text;
    EXPECT_LT(records[0].q_transmitter_receiver.angularDistance(q), 1e-4) << text;
    const Eigen::Vector3d y = records[0].q_transmitter_receiver * Eigen::Vector3d::UnitY();
    EXPECT_NEAR(y.x(), -0.5, 1e-4);
    EXPECT_NEAR(y.y(), std::sqrt(0.75), 1e-4);
  }
  // The fuzzer's input: azimuth 1, elevation 90, roll 0 read, re-encoded, read again.
  FastrakConfig c = Config(Units::kCentimetres, Format::kAscii, OrientationItem::kEuler);
  FastrakParser parser(c);
  const auto first = FeedAll(parser, "01   10.00  20.00  30.00   1.00  90.00   0.00\r\n");
  ASSERT_EQ(first.size(), 1u);
  const std::string again =
      EncodeRecord(c, 1, ' ', first[0].p_transmitter_mm, first[0].q_transmitter_receiver);
  const auto second = FeedAll(parser, again);
  ASSERT_EQ(second.size(), 1u) << again;
  EXPECT_LT(second[0].q_transmitter_receiver.angularDistance(first[0].q_transmitter_receiver), 1e-4)
      << again;
}

TEST(FastrakProtocol, BadConfigurationsNameTheField) {
  FastrakConfig c;
  c.stations = {false, false, false, false};
  EXPECT_THROW(
      {
        try {
          c.Validate();
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("stations"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  FastrakConfig b;
  b.format = Format::kBinary;
  b.stylus = true;
  EXPECT_THROW(b.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::devices::fastrak
