// `colocate acquire` end to end: the simulated Fastrak serves a pseudo-terminal in this process,
// `colocate acquire` (a separate process) opens its slave by name through the real serial code,
// takes a sample at each still hold, records it on a real colocate-server and solves.
#include <Eigen/Geometry>
#include <cstdio>
#include <sstream>

#include "calib/geometry/rotation.hpp"
#include "clients/sim/fastrak/fastrak_sim.hpp"
#include "tests/e2e/service_cli_fixture.hpp"

namespace colocate {
namespace {

using nlohmann::json;

const Eigen::Vector3d kTip(1.5, -2.0, 148.0);      // p_receiver_tip, truth
const Eigen::Vector3d kPivot(40.0, 310.0, 280.0);  // p_transmitter_pivot, truth

// Stylus poses pivoting about kPivot: tilted 15..35 degrees from the vertical at 16 azimuths,
// twisted about the stylus's own axis by +-40 degrees; `first` rotates the list.
std::vector<Eigen::Isometry3d> PivotPoses(int first = 0) {
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < 16; ++k) {
    const int i = (k + first) % 16;
    const double azimuth = calib::DegToRad(360.0 * i / 16);
    const double tilt = calib::DegToRad(15.0 + 10.0 * (i % 3));
    const double twist = calib::DegToRad(i % 2 ? 40.0 : -40.0);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = (Eigen::AngleAxisd(azimuth, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(twist, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(calib::kPi, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    X.translation() = kPivot - X.linear() * kTip;
    poses.push_back(X);
  }
  return poses;
}

// Holds of 100 frames (60 make the default 0.5 s window at 120 records/s), moves of 40.
constexpr std::uint64_t kHold = 100, kMove = 40;

std::vector<json> Events(const std::string& out) {
  std::vector<json> events;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '{') continue;
    events.push_back(json::parse(line));
  }
  return events;
}

std::vector<json> OfType(const std::vector<json>& events, const std::string& name) {
  std::vector<json> out;
  for (const auto& e : events) {
    if (e.value("event", "") == name) out.push_back(e);
  }
  return out;
}

class AcquireCliTest : public ServiceCliTest {
 protected:
  sim::SimulatedFastrakOptions Undistorted() const {
    sim::SimulatedFastrakOptions o;
    o.distort = false;  // the readings are used as given (--pre-corrected): no tracker stage
    return o;
  }
};

TEST_F(AcquireCliTest, APivotStageFromTheSimulatedFastrakIsAcquiredSolvedAndActive) {
  sim::SimulatedFastrak fake(sim::HoldAndMove(PivotPoses(), kHold, kMove), Undistorted());
  std::string out;
  const int code = Client(
      "acquire --kind pivot --session stylus --auto --json --pre-corrected "
      "--tracker fastrak:" +
          fake.device_path() + ",units=in,format=binary,orientation=euler",
      &out);
  ASSERT_EQ(code, 0) << out;
  const auto events = Events(out);
  const auto samples = OfType(events, "sample");
  ASSERT_GE(samples.size(), 12u) << out;  // --min-samples' default
  ASSERT_LE(samples.size(), 16u) << out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].value("seq", -1), static_cast<int>(i));
    EXPECT_TRUE(samples[i].value("durable", false));
    EXPECT_LE(samples[i].value("deviation_mm", 99.0), 1.0);
    // One sample per hold: each one's window lies inside a hold of its own.
    const auto last = samples[i].value("last_record", std::uint64_t{0});
    EXPECT_LT(last % (kHold + kMove), kHold) << "sample " << i << " taken while moving";
    if (i > 0) {
      EXPECT_NE(last / (kHold + kMove),
                samples[i - 1].value("last_record", std::uint64_t{0}) / (kHold + kMove));
    }
  }
  EXPECT_GE(samples.back().value("spread_deg", 0.0), 15.0);
  ASSERT_EQ(OfType(events, "solved").size(), 1u);
  const json solved = OfType(events, "solved")[0];
  EXPECT_EQ(solved.value("lifecycle", ""), "active") << solved.dump();
  // The configuration the reader sent is what the device streamed.
  EXPECT_EQ(fake.config().units, devices::fastrak::Units::kInches);
  EXPECT_EQ(fake.config().format, devices::fastrak::Format::kBinary);

  // The server holds the tip: within the noise of 12 poses of the truth.
  const json result = ClientJson("result get " + std::to_string(solved.value("result_id", 0)));
  const json tip = result["estimate"]["tip_offset_mm"];
  const json pivot = result["estimate"]["pivot_mm"];
  ASSERT_TRUE(tip.is_array() && pivot.is_array()) << result.dump(2);
  EXPECT_LT((Eigen::Vector3d(tip[0], tip[1], tip[2]) - kTip).norm(), 2.0) << tip.dump();
  EXPECT_LT((Eigen::Vector3d(pivot[0], pivot[1], pivot[2]) - kPivot).norm(), 2.0) << pivot.dump();
}

// Hotspot by touch at one fixed point: the hand turned between holds (the pivot test's
// orientations) with its hotspot kept on kPivot. The server's offset is the truth within noise.
TEST_F(AcquireCliTest, ATouchStageAtOneFixedPointIsAcquiredSolvedAndActive) {
  const Eigen::Vector3d p_receiver_hotspot(12.0, -38.0, 55.0);
  std::vector<Eigen::Isometry3d> poses = PivotPoses();
  for (auto& X : poses) X.translation() = kPivot - X.linear() * p_receiver_hotspot;
  sim::SimulatedFastrak fake(sim::HoldAndMove(poses, kHold, kMove), Undistorted());
  std::string out;
  const int code = Client(
      "acquire --kind touch --session hand --auto --json --pre-corrected --point 40,310,280 "
      "--tracker fastrak:" +
          fake.device_path(),
      &out);
  ASSERT_EQ(code, 0) << out;
  const auto events = Events(out);
  const auto samples = OfType(events, "sample");
  ASSERT_GE(samples.size(), 8u) << out;  // --min-samples' default for touch
  ASSERT_LE(samples.size(), 16u) << out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].value("seq", -1), static_cast<int>(i));
    const auto last = samples[i].value("last_record", std::uint64_t{0});
    EXPECT_LT(last % (kHold + kMove), kHold) << "touch " << i << " taken while moving";
  }
  EXPECT_GE(samples.back().value("spread_deg", 0.0), 15.0);
  // Guidance after each touch until the spread is met names the point.
  const auto guidance = OfType(events, "guidance");
  ASSERT_FALSE(guidance.empty());
  EXPECT_NE(guidance[0].value("message", "").find("(40.0, 310.0, 280.0) mm"), std::string::npos)
      << guidance[0].dump();
  const json solved = OfType(events, "solved").at(0);
  EXPECT_EQ(solved.value("lifecycle", ""), "active") << solved.dump();
  const json result = ClientJson("result get " + std::to_string(solved.value("result_id", 0)));
  const json c = result["estimate"]["hotspot_offset_mm"];
  ASSERT_TRUE(c.is_array()) << result.dump(2);
  const double error = (Eigen::Vector3d(c[0], c[1], c[2]) - p_receiver_hotspot).norm();
  std::printf("touch: %zu touches, hotspot %.3f mm from the truth\n", samples.size(), error);
  EXPECT_LT(error, 2.0) << c.dump();
}

// The tip and pivot of a stored pivot result.
std::pair<Eigen::Vector3d, Eigen::Vector3d> TipAndPivot(const json& result) {
  const json& e = result["estimate"];
  return {Eigen::Vector3d(e["tip_offset_mm"][0], e["tip_offset_mm"][1], e["tip_offset_mm"][2]),
          Eigen::Vector3d(e["pivot_mm"][0], e["pivot_mm"][1], e["pivot_mm"][2])};
}

TEST_F(AcquireCliTest, InchesEulerAndBinaryGiveTheSameCalibrationAsCentimetresAndQuaternions) {
  const char* const formats[] = {
      "units=cm,format=ascii,orientation=quaternion", "units=in,format=ascii,orientation=euler",
      "units=in,format=binary,orientation=euler", "units=cm,format=binary,orientation=quaternion"};
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> results;
  std::vector<int> counts;
  for (int i = 0; i < 4; ++i) {
    // The same seeded workbench each time: the same poses, static errors and jitter.
    sim::SimulatedFastrak fake(sim::HoldAndMove(PivotPoses(), kHold, kMove), Undistorted());
    std::string out;
    ASSERT_EQ(Client("acquire --kind pivot --session format-" + std::to_string(i) +
                         " --auto --json --pre-corrected --tracker fastrak:" + fake.device_path() +
                         "," + formats[i],
                     &out),
              0)
        << out;
    const json solved = OfType(Events(out), "solved").at(0);
    counts.push_back(solved.value("samples", 0));
    results.push_back(
        TipAndPivot(ClientJson("result get " + std::to_string(solved.value("result_id", 0)))));
  }
  for (int i = 1; i < 4; ++i) {
    EXPECT_EQ(counts[i], counts[0]) << formats[i];
    std::printf("%s: tip %.4f mm, pivot %.4f mm from the cm/quaternion/ascii run\n", formats[i],
                (results[i].first - results[0].first).norm(),
                (results[i].second - results[0].second).norm());
    // The formats round to 0.01 in (0.25 mm) or 0.01 cm and 0.01 degree per record; a sample
    // averages 60 jittered records, so what is left is far below that (measured < 0.01 mm).
    EXPECT_LT((results[i].first - results[0].first).norm(), 0.05) << formats[i];
    EXPECT_LT((results[i].second - results[0].second).norm(), 0.05) << formats[i];
  }
}

TEST_F(AcquireCliTest, AByteLogRecordedLiveCalibratesTheSameLater) {
  const std::string log = Path("fastrak.log");
  std::string out;
  json live;
  {
    sim::SimulatedFastrak fake(sim::HoldAndMove(PivotPoses(), kHold, kMove), Undistorted());
    ASSERT_EQ(
        Client("acquire --kind pivot --session live --auto --json --pre-corrected "
               "--byte-log " +
                   log + " --tracker fastrak:" + fake.device_path() + ",units=in,format=binary",
               &out),
        0)
        << out;
    live = OfType(Events(out), "solved").at(0);
  }
  // Later, without the device: the log through the same parser into another session.
  ASSERT_EQ(Client("acquire --kind pivot --session later --auto --json --pre-corrected "
                   "--tracker fastrak-log:" +
                       log,
                   &out),
            0)
      << out;
  const json later = OfType(Events(out), "solved").at(0);
  EXPECT_EQ(later.value("samples", 0), live.value("samples", -1));
  const auto a =
      TipAndPivot(ClientJson("result get " + std::to_string(live.value("result_id", 0))));
  const auto b =
      TipAndPivot(ClientJson("result get " + std::to_string(later.value("result_id", 0))));
  EXPECT_LT((a.first - b.first).norm(), 1e-9);
  EXPECT_LT((a.second - b.second).norm(), 1e-9);
}

TEST_F(AcquireCliTest, APulledCableKeepsWhatWasRecordedAndTheSameCommandResumes) {
  const std::string command =
      "acquire --kind pivot --session stylus --auto --json --pre-corrected --tracker fastrak:";
  std::string out;
  int first_count = 0;
  {
    sim::SimulatedFastrakOptions options = Undistorted();
    options.disconnect_after_frames = 5 * (kHold + kMove) + 70;  // inside the sixth hold
    sim::SimulatedFastrak fake(sim::HoldAndMove(PivotPoses(), kHold, kMove), options);
    EXPECT_EQ(Client(command + fake.device_path(), &out), 1) << out;
    const auto events = Events(out);
    first_count = static_cast<int>(OfType(events, "sample").size());
    EXPECT_EQ(first_count, 6) << out;  // the sixth hold's window completed before the pull
    ASSERT_EQ(OfType(events, "device-error").size(), 1u) << out;
    EXPECT_NE(OfType(events, "device-error")[0].value("message", "").find("closed"),
              std::string::npos)
        << out;
    EXPECT_NE(out.find("run the same command again to resume"), std::string::npos) << out;
    EXPECT_TRUE(OfType(events, "solved").empty());
  }
  // The device is back (a new line): the same command numbers on and finishes the stage (the
  // user carries on with the poses after the sixth).
  sim::SimulatedFastrak fake(sim::HoldAndMove(PivotPoses(6), kHold, kMove), Undistorted());
  ASSERT_EQ(Client(command + fake.device_path(), &out), 0) << out;
  const auto events = Events(out);
  ASSERT_EQ(OfType(events, "start").size(), 1u) << out;
  EXPECT_EQ(OfType(events, "start")[0].value("resumed_from_seq", -1), first_count);
  const auto samples = OfType(events, "sample");
  ASSERT_FALSE(samples.empty());
  EXPECT_EQ(samples.front().value("seq", -1), first_count);
  EXPECT_GE(OfType(events, "solved").at(0).value("samples", 0), 12);
  EXPECT_EQ(OfType(events, "solved").at(0).value("lifecycle", ""), "active");
}

TEST_F(AcquireCliTest, ADeviceThatStopsAnsweringIsNamedAndNothingIsSolved) {
  sim::SimulatedFastrak fake(sim::HoldAndMove(PivotPoses(), kHold, kMove), Undistorted());
  fake.SetMute(true);
  std::string out;
  EXPECT_EQ(Client("acquire --kind pivot --session mute --auto --pre-corrected "
                   "--device-timeout-s 1 --tracker fastrak:" +
                       fake.device_path(),
                   &out),
            1)
      << out;
  EXPECT_NE(out.find("stopped answering"), std::string::npos) << out;
  EXPECT_NE(out.find("0 sample(s) are durable"), std::string::npos) << out;
}

TEST_F(AcquireCliTest, UsageErrorsNameTheOption) {
  std::string out;
  EXPECT_EQ(Run("acquire --kind pivot --session s --auto --tracker serial:/dev/ttyS0", &out), 2);
  EXPECT_NE(out.find("--tracker must be fastrak:DEVICE"), std::string::npos) << out;
  EXPECT_EQ(Run("acquire --kind pivot --session s --auto --tracker fastrak:/dev/x,units=mm", &out),
            2);
  EXPECT_NE(out.find("units=mm: must be cm or in"), std::string::npos) << out;
  EXPECT_EQ(Run("acquire --kind touch --session s --auto --tracker fastrak:/dev/x", &out), 2);
  EXPECT_NE(out.find("--kind touch needs --point X,Y,Z"), std::string::npos) << out;
  EXPECT_EQ(
      Run("acquire --kind touch --session s --auto --point 1,2 --tracker fastrak:/dev/x", &out), 2);
  EXPECT_NE(out.find("--point"), std::string::npos) << out;
  EXPECT_EQ(
      Run("acquire --kind pivot --session s --auto --point 1,2,3 --tracker fastrak:/dev/x", &out),
      2);
  EXPECT_NE(out.find("--point applies to --kind touch only"), std::string::npos) << out;
  EXPECT_EQ(Run("acquire --kind projector-grid --session s --auto --tracker fastrak:/dev/x", &out),
            2);
  EXPECT_NE(out.find("not acquired from devices yet"), std::string::npos) << out;
}

}  // namespace
}  // namespace colocate
