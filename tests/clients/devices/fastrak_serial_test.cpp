// The Fastrak reader through the real serial code path: the simulated Fastrak serves the master
// side of a pseudo-terminal, the reader opens its slave by name with termios (SerialPort).
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "calib/geometry/rotation.hpp"
#include "clients/devices/fastrak/fastrak_device.hpp"
#include "clients/sim/fastrak/fastrak_sim.hpp"

namespace colocate {
namespace {

namespace fastrak = devices::fastrak;
using std::chrono::milliseconds;

// A few poses inside the simulated workbench's interaction region (transmitter frame, mm).
std::vector<Eigen::Isometry3d> Poses() {
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 5; ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(-200.0 + 90.0 * i, 150.0 + 40.0 * i, 200.0 + 30.0 * i);
    X.linear() = (Eigen::AngleAxisd(0.3 * i - 0.5, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(0.2 * i - 0.4, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(0.5 - 0.25 * i, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    poses.push_back(X);
  }
  return poses;
}

fastrak::FastrakDeviceOptions Options(fastrak::Units units, fastrak::Format format,
                                      fastrak::OrientationItem orientation,
                                      std::array<bool, 4> stations = {true, false, false, false}) {
  fastrak::FastrakDeviceOptions o;
  o.config.units = units;
  o.config.format = format;
  o.config.orientation = orientation;
  o.config.stations = stations;
  o.settle = milliseconds(50);
  return o;
}

// The largest error a format's rounding allows: per coordinate half the last digit, in mm; the
// rotation, in degrees, for three Euler angles or four quaternion components off by half their
// last digit (a rotation error of at most 2 |dq|).
struct Quantisation {
  double position_mm;
  double rotation_deg;
};
Quantisation FormatQuantisation(const fastrak::FastrakConfig& c) {
  if (c.format == fastrak::Format::kBinary) return {1e-3, 1e-3};  // float: ~7 digits
  const double unit_mm = fastrak::MillimetresPerUnit(c.units);
  const double position = 0.005 * unit_mm * std::sqrt(3.0) + 1e-9;
  const double rotation = c.orientation == fastrak::OrientationItem::kEuler
                              ? 3 * 0.005
                              : calib::RadToDeg(2 * 0.00005 * 2);  // 2|dq|, |dq| <= 2 * 0.00005
  return {position, rotation + 1e-6};
}

double AngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return calib::RadToDeg(a.angularDistance(b));
}

struct FormatCase {
  fastrak::Units units;
  fastrak::Format format;
  fastrak::OrientationItem orientation;
};

std::vector<fastrak::FastrakRecord> PollFrames(const FormatCase& c, int frames,
                                               sim::SimulatedFastrak* fake) {
  fastrak::FastrakDevice device(fake->device_path(), Options(c.units, c.format, c.orientation));
  std::vector<fastrak::FastrakRecord> out;
  for (int i = 0; i < frames; ++i) {
    for (auto& r : device.Poll()) out.push_back(r);
  }
  return out;
}

TEST(FastrakSerial, InchesEulerBinaryGiveTheSamePosesAsCentimetresQuaternionsAscii) {
  const std::vector<FormatCase> cases = {
      {fastrak::Units::kCentimetres, fastrak::Format::kAscii,
       fastrak::OrientationItem::kQuaternion},
      {fastrak::Units::kInches, fastrak::Format::kAscii, fastrak::OrientationItem::kEuler},
      {fastrak::Units::kInches, fastrak::Format::kBinary, fastrak::OrientationItem::kEuler},
      {fastrak::Units::kCentimetres, fastrak::Format::kBinary,
       fastrak::OrientationItem::kQuaternion},
      {fastrak::Units::kInches, fastrak::Format::kAscii, fastrak::OrientationItem::kQuaternion},
  };
  const int frames = 24;
  std::vector<std::vector<fastrak::FastrakRecord>> runs;
  for (const FormatCase& c : cases) {
    // The same seeded workbench each time: the same frames report the same poses.
    sim::SimulatedFastrak fake(sim::HoldAndMove(Poses(), 3, 2));
    runs.push_back(PollFrames(c, frames, &fake));
    ASSERT_EQ(runs.back().size(), static_cast<std::size_t>(frames));
    const Quantisation q = FormatQuantisation(fake.config());
    EXPECT_EQ(fake.config().units, c.units);
    EXPECT_EQ(fake.config().format, c.format);
    for (int k = 0; k < frames; ++k) {
      const sim::ReportedPose truth = fake.Reported(1, static_cast<std::uint64_t>(k));
      const fastrak::FastrakRecord& r = runs.back()[static_cast<std::size_t>(k)];
      const Eigen::Vector3d d = r.p_transmitter_mm - truth.p_transmitter_mm;
      EXPECT_LE(d.norm(), q.position_mm) << "case " << runs.size() - 1 << " frame " << k;
      EXPECT_LE(AngleDeg(r.q_transmitter_receiver, truth.q_transmitter_receiver), q.rotation_deg)
          << "case " << runs.size() - 1 << " frame " << k;
    }
  }
  // Pairwise: every format against the first (mm, quaternions), within both quantisations.
  for (std::size_t i = 1; i < runs.size(); ++i) {
    for (int k = 0; k < frames; ++k) {
      const auto& a = runs[0][static_cast<std::size_t>(k)];
      const auto& b = runs[i][static_cast<std::size_t>(k)];
      EXPECT_LE((a.p_transmitter_mm - b.p_transmitter_mm).norm(), 0.09 + 0.23);
      EXPECT_LE(AngleDeg(a.q_transmitter_receiver, b.q_transmitter_receiver), 0.03);
    }
  }
}

TEST(FastrakSerial, ContinuousModeStreamsEveryEnabledStationInTurn) {
  sim::SimulatedFastrak fake(sim::HoldAndMove(Poses(), 4, 4));
  fastrak::FastrakDevice device(
      fake.device_path(),
      Options(fastrak::Units::kCentimetres, fastrak::Format::kBinary,
              fastrak::OrientationItem::kQuaternion, {true, true, false, true}));
  device.StartContinuous();
  std::vector<fastrak::FastrakRecord> records;
  while (records.size() < 300) {
    for (auto& r : device.Read(milliseconds(2000))) records.push_back(r);
  }
  device.StopContinuous();
  const int order[] = {1, 2, 4};
  for (std::size_t i = 0; i < 300; ++i) {
    ASSERT_EQ(records[i].station, order[i % 3]) << "record " << i;
    EXPECT_EQ(records[i].index, i);
    const sim::ReportedPose truth = fake.Reported(records[i].station, i / 3);
    EXPECT_LE((records[i].p_transmitter_mm - truth.p_transmitter_mm).norm(), 1e-3);
  }
  EXPECT_EQ(device.stats().discarded_bytes, 0u);
}

// The frame a record came from, or -1: the first frame whose reported pose it matches.
int MatchingFrame(const sim::SimulatedFastrak& fake, const fastrak::FastrakRecord& r) {
  for (std::uint64_t f = 0; f < fake.frames_sent(); ++f) {
    if ((fake.Reported(r.station, f).p_transmitter_mm - r.p_transmitter_mm).norm() < 0.1) {
      return static_cast<int>(f);
    }
  }
  return -1;
}

// paced_by_reader: the stream advances with its reader (the demo's link keeps the arm in step by
// it). A reader that reads every 20 ms finds one frame waiting each time, not the backlog an
// unpaced stream queues in the pseudo-terminal; a frame read the moment it arrives is not
// waited for (some reads may find two: the simulator cannot always see a frame arrive, and on a
// loaded machine the pseudo-terminal may pass a frame on late; an unpaced stream fills every
// read).
TEST(FastrakSerial, PacedByTheReaderASlowReaderFindsOneFrameWaitingAndNoneLost) {
  sim::SimulatedFastrakOptions options;
  options.paced_by_reader = true;
  sim::SimulatedFastrak fake(sim::HoldAndMove(Poses(), 4, 4), options);
  fastrak::FastrakDevice device(fake.device_path(),
                                Options(fastrak::Units::kCentimetres, fastrak::Format::kBinary,
                                        fastrak::OrientationItem::kQuaternion));
  device.StartContinuous();
  std::vector<fastrak::FastrakRecord> records;
  int reads = 0, reads_with_more_than_one = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (reads < 40 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(milliseconds(20));
    const auto got = device.Read(milliseconds(2000));
    if (got.empty()) continue;
    if (!records.empty()) {  // the first read may find what came before continuous mode began
      ++reads;
      if (got.size() > 1) ++reads_with_more_than_one;
    }
    records.insert(records.end(), got.begin(), got.end());
  }
  device.StopContinuous();
  ASSERT_EQ(reads, 40) << "the stream stalled";
  EXPECT_LE(reads_with_more_than_one, 10) << "of " << reads << " reads";
  // Every frame sent arrived once and in order: record i is the simulator's frame i (each
  // frame's own jitter, 0.05 mm, tells frames of one hold apart; binary floats keep 1e-3 mm).
  for (std::size_t i = 0; i < records.size(); ++i) {
    const sim::ReportedPose sent = fake.Reported(1, i);
    ASSERT_LE((records[i].p_transmitter_mm - sent.p_transmitter_mm).norm(), 1e-3)
        << "record " << i << " is not frame " << i << ": a frame lost or repeated";
  }
}

TEST(FastrakSerial, GarbageAndDroppedBytesResynchroniseWithoutAWrongRecord) {
  // A large jitter, so that every frame's pose is told apart from the others'.
  sim::SimulatedFastrakOptions sim_options;
  sim_options.jitter_mm = 5.0;
  sim::SimulatedFastrak fake(sim::HoldAndMove(Poses(), 2, 3), sim_options);
  auto options = Options(fastrak::Units::kCentimetres, fastrak::Format::kAscii,
                         fastrak::OrientationItem::kEuler);
  options.reply_timeout = milliseconds(500);
  fastrak::FastrakDevice device(fake.device_path(), options);
  std::vector<fastrak::FastrakRecord> records;
  for (int i = 0; i < 10; ++i) {
    for (auto& r : device.Poll()) records.push_back(r);
  }
  fake.InjectGarbage(std::string("01 \x01\xff garbage 0", 16));
  fake.DropBytes(6);
  // The poll whose record was cut yields nothing: it times out, and the next poll resumes.
  EXPECT_THROW(device.Poll(), fastrak::FastrakTimeout);
  for (int i = 0; i < 10; ++i) {
    for (auto& r : device.Poll()) records.push_back(r);
  }
  ASSERT_EQ(records.size(), 20u);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const int frame = MatchingFrame(fake, records[i]);
    // Frame 10 was cut; the others arrive in order, each decoded right.
    EXPECT_EQ(frame, static_cast<int>(i < 10 ? i : i + 1)) << "record " << i;
  }
  EXPECT_GE(device.stats().discarded_bytes, 16u);
  EXPECT_GE(device.stats().resyncs, 1u);
}

TEST(FastrakSerial, APulledCableIsAClearErrorAndWhatWasReadIsKept) {
  sim::SimulatedFastrakOptions options;
  options.disconnect_after_frames = 37;
  sim::SimulatedFastrak fake(sim::HoldAndMove(Poses(), 5, 5), options);
  fastrak::FastrakDevice device(fake.device_path(),
                                Options(fastrak::Units::kInches, fastrak::Format::kAscii,
                                        fastrak::OrientationItem::kQuaternion));
  device.StartContinuous();
  std::vector<fastrak::FastrakRecord> records;
  std::string error;
  try {
    // Bounded: a line that goes silent instead of hanging up fails the test, not hangs it.
    for (int quiet = 0; quiet < 3;) {
      const auto got = device.Read(milliseconds(2000));
      quiet = got.empty() ? quiet + 1 : 0;
      records.insert(records.end(), got.begin(), got.end());
    }
  } catch (const devices::SerialDisconnected& e) {
    error = e.what();
  }
  EXPECT_NE(error.find(fake.device_path()), std::string::npos) << error;
  EXPECT_NE(error.find("closed"), std::string::npos) << error;
  ASSERT_EQ(records.size(), 37u);
  EXPECT_LE((records[36].p_transmitter_mm - fake.Reported(1, 36).p_transmitter_mm).norm(), 0.23);
}

TEST(FastrakSerial, ADeviceThatStopsAnsweringTimesOutNamingTheStation) {
  sim::SimulatedFastrak fake(sim::HoldAndMove(Poses(), 5, 5));
  auto options = Options(fastrak::Units::kCentimetres, fastrak::Format::kAscii,
                         fastrak::OrientationItem::kQuaternion);
  options.reply_timeout = milliseconds(300);
  fastrak::FastrakDevice device(fake.device_path(), options);
  EXPECT_EQ(device.Poll().size(), 1u);
  fake.SetMute(true);
  try {
    device.Poll();
    FAIL() << "a mute device answered";
  } catch (const fastrak::FastrakTimeout& e) {
    EXPECT_NE(std::string(e.what()).find("station(s) 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not answering"), std::string::npos) << e.what();
  }
  fake.SetMute(false);
  EXPECT_EQ(device.Poll().size(), 1u);
}

TEST(FastrakSerial, AByteLogDecodesToTheSameRecordsLater) {
  const std::string path = ::testing::TempDir() + "fastrak_" + std::to_string(::getpid()) + ".log";
  sim::SimulatedFastrak fake(sim::HoldAndMove(Poses(), 3, 3));
  auto options = Options(fastrak::Units::kInches, fastrak::Format::kBinary,
                         fastrak::OrientationItem::kEuler, {true, true, false, false});
  options.byte_log_path = path;
  std::vector<fastrak::FastrakRecord> live;
  {
    fastrak::FastrakDevice device(fake.device_path(), options);
    for (int i = 0; i < 15; ++i) {
      for (auto& r : device.Poll()) live.push_back(r);
    }
  }
  const fastrak::FastrakLog log = fastrak::ReadFastrakLog(path);
  EXPECT_EQ(log.config.units, fastrak::Units::kInches);
  EXPECT_EQ(log.config.format, fastrak::Format::kBinary);
  ASSERT_EQ(log.records.size(), live.size());
  for (std::size_t i = 0; i < live.size(); ++i) {
    EXPECT_EQ(log.records[i].station, live[i].station);
    EXPECT_EQ(log.records[i].arrival_us, live[i].arrival_us);
    EXPECT_EQ(log.records[i].p_transmitter_mm, live[i].p_transmitter_mm);
  }
  std::filesystem::remove(path);
}

TEST(FastrakSerial, AMissingPortIsNamed) {
  try {
    fastrak::FastrakDevice device("/dev/no-such-fastrak", fastrak::FastrakDeviceOptions{});
    FAIL();
  } catch (const devices::SerialError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/no-such-fastrak"), std::string::npos);
  }
}

}  // namespace
}  // namespace colocate
