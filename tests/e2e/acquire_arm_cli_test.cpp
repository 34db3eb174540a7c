// `colocate acquire` driven by the PHANToM's joint stream alone (phantom-grid, screen, world):
// the simulated arm streams over loopback TCP or a real FIFO into a `colocate acquire` process,
// which takes a sample at each still hold of the arm's own stream, records it on a real
// colocate-server and solves. The grid stage's tests are in acquire_grid_cli_test.cpp.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <sstream>

#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/rotation.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "tests/e2e/acquire_arm_support.hpp"

namespace colocate {
namespace {

using namespace testing_arm;  // NOLINT

// The screen's markers touched in order over a real FIFO, raw (has_joints): the server computes
// the tips with the active PHANToM result; the registration is active and close to the truth.
TEST_F(AcquireArmCliTest, ScreenMarkersOverAFifoAreSolvedActiveAndAccurate) {
  CalibrateUpstreamPhantom();
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  const sim::PhantomSimulator phantom(options);
  sim::RawWorkbenchTruth truth;
  truth.X_phantom_screen = sim::BenchScreenPose(options);
  const auto touches = sim::SimulateRawScreen(phantom, truth);
  io::CsvWriter markers({"sx_mm", "sy_mm"});
  std::vector<calib::JointAngles> poses;
  for (const auto& t : touches) {
    markers.AddRow({t.p_screen_mm.x(), t.p_screen_mm.y()});
    poses.push_back(t.psi_rad);
  }
  markers.WriteFile(Path("MARKERS.csv"));
  const std::string fifo = Path("joints.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Opened read-write so that the open does not wait for acquire; lines block until it reads.
  sim::SimulatedArmStream stream(::open(fifo.c_str(), O_RDWR | O_CLOEXEC), HoldEach(poses), {});
  std::string out;
  const int code = Client(
      "acquire --kind screen --session screen --auto --json --still-s 0.1 "
      "--markers " +
          Path("MARKERS.csv") + " --phantom stream:" + fifo,
      &out);
  ASSERT_EQ(code, 0) << out;
  const auto events = Events(out);
  const auto samples = OfType(events, "sample");
  ASSERT_EQ(samples.size(), touches.size()) << out;
  // Guidance named each marker in turn, with its screen coordinates.
  const auto guidance = OfType(events, "guidance");
  ASSERT_GE(guidance.size(), touches.size());
  for (std::size_t i = 0; i < touches.size(); ++i) {
    const auto p = guidance[i]["next_screen_mm"].get<std::array<double, 2>>();
    EXPECT_NEAR(p[0], touches[i].p_screen_mm.x(), 1e-9) << guidance[i].dump();
    EXPECT_NEAR(p[1], touches[i].p_screen_mm.y(), 1e-9) << guidance[i].dump();
  }
  const auto solved = OfType(events, "solved");
  ASSERT_EQ(solved.size(), 1u) << out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  const json result = ClientJson("result get " + std::to_string(solved[0].value("result_id", 0)));
  // Against the truth: where the estimate puts each marker's true place (PHANToM frame) on the
  // screen, through the calibrated PHANToM (~0.3 mm) and the touches' 0.5 mm noise.
  const Eigen::Isometry3d X_screen_phantom = Matrix(result["estimate"]["X_screen_phantom"]);
  calib::ErrorMetrics errors;
  std::vector<double> distances;
  for (const auto& t : touches) {
    const Eigen::Vector3d p_phantom =
        truth.X_phantom_screen * Eigen::Vector3d(t.p_screen_mm.x(), t.p_screen_mm.y(), 0.0);
    distances.push_back(
        (X_screen_phantom * p_phantom - Eigen::Vector3d(t.p_screen_mm.x(), t.p_screen_mm.y(), 0))
            .norm());
  }
  errors = calib::ComputeErrorMetrics(distances);
  std::printf("screen over a FIFO: %zu markers, the truth's markers %.2f mm RMS (max %.2f) off\n",
              samples.size(), errors.rms_mm, errors.max_mm);
  EXPECT_LT(errors.rms_mm, 1.5);
}

// The simulated screen's markers (4 x 3) and the joint readings that touch them.
struct ScreenScene {
  std::vector<sim::RawScreenTouch> touches;
  std::vector<calib::JointAngles> poses;
};
ScreenScene WriteMarkers(const std::string& path, const sim::RawWorkbenchTruth& truth) {
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  const sim::PhantomSimulator phantom(options);
  ScreenScene scene;
  scene.touches = sim::SimulateRawScreen(phantom, truth);
  io::CsvWriter markers({"sx_mm", "sy_mm"});
  for (const auto& t : scene.touches) {
    markers.AddRow({t.p_screen_mm.x(), t.p_screen_mm.y()});
    scene.poses.push_back(t.psi_rad);
  }
  markers.WriteFile(path);
  return scene;
}

// The screen acquired from seed 1's markers (written to `markers_path`) over loopback TCP and
// solved active, with `client` running `colocate` against the test's server.
void AcquireTheScreen(const std::function<int(const std::string&, std::string*)>& client,
                      const std::string& markers_path) {
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  sim::RawWorkbenchTruth truth;
  truth.X_phantom_screen = sim::BenchScreenPose(options);
  const ScreenScene scene = WriteMarkers(markers_path, truth);
  auto stream = sim::SimulatedArmStream::ListenLoopback(HoldEach(scene.poses), {});
  std::string out;
  ASSERT_EQ(client("acquire --kind screen --session screen --auto --json --still-s 0.1 "
                   "--markers " +
                       markers_path + " --phantom tcp:127.0.0.1:" + std::to_string(stream->port()),
                   &out),
            0)
      << out;
}

// A world frame to touch: at (40, -30, 0) mm in the screen frame, turned 0.3 rad about z, with
// the raw joint readings that touch its origin, x and y points (seed 1's PHANToM).
struct WorldScene {
  Eigen::Isometry3d X_screen_world = Eigen::Isometry3d::Identity();
  sim::RawWorldTouches touches;
};
WorldScene SimulateAWorld() {
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  sim::RawWorkbenchTruth truth;
  truth.X_phantom_screen = sim::BenchScreenPose(options);
  const sim::PhantomSimulator phantom(options);
  sim::RawWorldSimOptions world_options;
  world_options.X_screen_world.translation() = Eigen::Vector3d(40.0, -30.0, 0.0);
  world_options.X_screen_world.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  WorldScene scene;
  scene.X_screen_world = world_options.X_screen_world;
  scene.touches = sim::SimulateRawWorld(phantom, truth, world_options);
  return scene;
}

// A stored world result against the truth: the world frame in the screen frame, through the
// calibrated PHANToM and screen (each ~0.5 mm) and the touches' own 0.5 mm.
void ExpectTheWorldOfTheTruth(const json& result, const Eigen::Isometry3d& X_screen_world,
                              const char* what) {
  const Eigen::Isometry3d X = Matrix(result["estimate"]["matrix_parent_local"]);
  const double origin_error = (X.translation() - X_screen_world.translation()).norm();
  const double angle_error_deg =
      calib::RadToDeg(Eigen::AngleAxisd(X.linear().transpose() * X_screen_world.linear()).angle());
  std::printf("%s: origin %.2f mm, axes %.2f degrees from the truth\n", what, origin_error,
              angle_error_deg);
  EXPECT_LT(origin_error, 2.0);
  EXPECT_LT(angle_error_deg, 1.0);
}

// Without --auto a sample is taken on the stylus button, only while still: the arm presses it
// 30 frames into each move (refused, the spread measured) and 120 frames into each hold (taken).
TEST_F(AcquireArmCliTest, TheButtonWhileMovingIsRefusedAndWhileStillTakesTheSample) {
  sim::RawWorkbenchTruth truth;
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  truth.X_phantom_screen = sim::BenchScreenPose(options);
  const ScreenScene scene = WriteMarkers(Path("MARKERS.csv"), truth);
  const sim::ArmTrajectory hold = HoldEach(scene.poses);
  auto stream = sim::SimulatedArmStream::ListenLoopback(
      [hold](std::uint64_t k) {
        sim::ArmSample a = hold(k);
        const std::uint64_t in = k % (kHold + kMove);
        a.buttons = (in == 120 || in == kHold + 30) ? 1u : 0u;
        return a;
      },
      {});
  std::string out;
  ASSERT_EQ(
      Client("acquire --kind screen --session pressed --json --still-s 0.1 --no-solve "
             "--markers " +
                 Path("MARKERS.csv") + " --phantom tcp:127.0.0.1:" + std::to_string(stream->port()),
             &out),
      0)
      << out;
  const auto events = Events(out);
  const auto samples = OfType(events, "sample"), refused = OfType(events, "refused");
  ASSERT_EQ(samples.size(), scene.touches.size()) << out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].value("last_record", std::uint64_t{0}), i * (kHold + kMove) + 120)
        << "taken at the press inside hold " << i;
  }
  ASSERT_EQ(refused.size(), scene.touches.size() - 1) << out;
  for (const auto& r : refused) {
    EXPECT_NE(r.value("reason", "").find("moving"), std::string::npos) << r.dump();
    EXPECT_EQ(r.value("last_record", std::uint64_t{0}) % (kHold + kMove), kHold + 30);
  }
}

// The arm's stream stops after five markers: what was acknowledged is kept (exit 1, the message
// says to rerun), and the same command resumes at the sixth marker and ends solved and active.
TEST_F(AcquireArmCliTest, AStreamThatStopsKeepsWhatWasAcknowledgedAndARerunResumes) {
  CalibrateUpstreamPhantom();
  sim::RawWorkbenchTruth truth;
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  truth.X_phantom_screen = sim::BenchScreenPose(options);
  const ScreenScene scene = WriteMarkers(Path("MARKERS.csv"), truth);
  const std::string command =
      "acquire --kind screen --session cut --auto --json --still-s 0.1 "
      "--device-timeout-s 1 --markers " +
      Path("MARKERS.csv") + " --phantom tcp:127.0.0.1:";
  std::string out;
  {
    sim::ArmStreamOptions cut;
    cut.count = 5 * (kHold + kMove) + 50;  // inside the sixth hold, before its window fills
    auto stream = sim::SimulatedArmStream::ListenLoopback(HoldEach(scene.poses), cut);
    EXPECT_EQ(Client(command + std::to_string(stream->port()), &out), 1) << out;
    EXPECT_NE(out.find("run the same command again to resume"), std::string::npos) << out;
    EXPECT_EQ(OfType(Events(out), "sample").size(), 5u) << out;
  }
  std::vector<calib::JointAngles> rest(scene.poses.begin() + 5, scene.poses.end());
  auto stream = sim::SimulatedArmStream::ListenLoopback(HoldEach(rest), {});
  ASSERT_EQ(Client(command + std::to_string(stream->port()), &out), 0) << out;
  const auto events = Events(out);
  EXPECT_EQ(OfType(events, "start")[0].value("resumed_from_seq", -1), 5);
  const auto guidance = OfType(events, "guidance");
  ASSERT_FALSE(guidance.empty());
  EXPECT_EQ(guidance[0].value("touched", -1), 5) << guidance[0].dump();
  EXPECT_NEAR(guidance[0]["next_screen_mm"][0].get<double>(), scene.touches[5].p_screen_mm.x(),
              1e-9);
  const auto samples = OfType(events, "sample");
  ASSERT_EQ(samples.size(), scene.touches.size() - 5) << out;
  EXPECT_EQ(samples.front().value("seq", -1), 5);
  const auto solved = OfType(events, "solved");
  ASSERT_EQ(solved.size(), 1u) << out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  EXPECT_EQ(solved[0].value("samples", 0), static_cast<int>(scene.touches.size()));
}

// The world frame: origin, x and y points in order over loopback TCP, one sample of three
// holds; solved with the active PHANToM and screen results.
TEST_F(AcquireArmCliTest, TheWorldFrameFromThreeHoldsIsSolvedActive) {
  CalibrateUpstreamPhantom();
  ASSERT_NO_FATAL_FAILURE(
      AcquireTheScreen([this](const std::string& a, std::string* out) { return Client(a, out); },
                       Path("MARKERS.csv")));
  const WorldScene world = SimulateAWorld();
  auto stream = sim::SimulatedArmStream::ListenLoopback(
      HoldEach({world.touches.psi_origin_rad, world.touches.psi_x_rad, world.touches.psi_y_rad}),
      {});
  std::string out;
  ASSERT_EQ(Client("acquire --kind world --session world --app lab --auto --json --still-s 0.1 "
                   "--phantom tcp:127.0.0.1:" +
                       std::to_string(stream->port()),
                   &out),
            0)
      << out;
  const auto events = Events(out);
  const auto held = OfType(events, "held");
  ASSERT_EQ(held.size(), 2u) << out;  // the origin and the x point; the y point makes the sample
  const auto guidance = OfType(events, "guidance");
  ASSERT_GE(guidance.size(), 3u);
  EXPECT_NE(guidance[0].value("message", "").find("origin"), std::string::npos);
  EXPECT_NE(guidance[1].value("message", "").find("x axis"), std::string::npos);
  EXPECT_NE(guidance[2].value("message", "").find("y axis"), std::string::npos);
  ASSERT_EQ(OfType(events, "sample").size(), 1u) << out;
  const auto solved = OfType(events, "solved");
  ASSERT_EQ(solved.size(), 1u) << out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  const json result = ClientJson("result get " + std::to_string(solved[0].value("result_id", 0)));
  ExpectTheWorldOfTheTruth(result, world.X_screen_world, "world from three holds");
}

// The world's first two holds are durable as they are taken: the acquire process killed after
// the origin (the arm then moving toward the x point) keeps it; the resumed run, its arm's
// stream cut after the x point, keeps that too; the third run touches only the y point and
// the one sample of the three holds is solved active and as accurate as without the cuts.
TEST_F(AcquireArmCliTest, TheWorldFramesHoldsSurviveAKillAndACutAndTheSessionResumes) {
  CalibrateUpstreamPhantom();
  ASSERT_NO_FATAL_FAILURE(
      AcquireTheScreen([this](const std::string& a, std::string* out) { return Client(a, out); },
                       Path("MARKERS.csv")));
  const WorldScene world = SimulateAWorld();
  const std::string command =
      "acquire --kind world --session world --app lab --auto --json --still-s 0.1 "
      "--device-timeout-s 1 --phantom tcp:127.0.0.1:";

  // 1: the origin held, then the arm moving for ever: killed after the origin's hold.
  {
    const calib::JointAngles origin = world.touches.psi_origin_rad;
    auto stream = sim::SimulatedArmStream::ListenLoopback(
        [origin](std::uint64_t k) {
          sim::ArmSample a;
          a.psi_rad = origin;
          if (k >= kHold) {  // away from the origin, swinging by 0.01 rad: never still again
            a.psi_rad[0] += 0.05 + 0.01 * std::sin(0.1 * static_cast<double>(k));
          }
          return a;
        },
        {});
    LiveClient client(Command(command + std::to_string(stream->port())), Path("kill.err"));
    std::optional<json> e;
    while ((e = client.Next()) && e->value("event", "") != "held") {
    }
    ASSERT_TRUE(e) << client.output();
    ::kill(client.pid(), SIGKILL);
    EXPECT_NE(client.Wait(), 0);
    EXPECT_TRUE(Exists("colocate-acquire-world.world-holds.csv")) << client.output();
  }
  // 2: resumed with the origin; the x point held, then the stream cut inside the y point's hold.
  std::string out;
  {
    sim::ArmStreamOptions cut;
    cut.count = (kHold + kMove) + 50;
    auto stream = sim::SimulatedArmStream::ListenLoopback(
        HoldEach({world.touches.psi_x_rad, world.touches.psi_y_rad}), cut);
    EXPECT_EQ(Client(command + std::to_string(stream->port()), &out), 1) << out;
    const auto events = Events(out);
    EXPECT_EQ(OfType(events, "start").at(0).value("restored_holds", -1), 1) << out;
    EXPECT_NE(OfType(events, "guidance").at(0).value("message", "").find("x axis"),
              std::string::npos)
        << out;
    EXPECT_EQ(OfType(events, "held").size(), 1u) << out;
    EXPECT_TRUE(OfType(events, "sample").empty()) << out;
    EXPECT_NE(out.find("run the same command again to resume"), std::string::npos) << out;
  }
  // 3: resumed with both; the y point makes the sample (the stream bounded: a resume that lost
  // the holds ends instead of waiting for more).
  sim::ArmStreamOptions bound;
  bound.count = 2 * (kHold + kMove);
  auto stream = sim::SimulatedArmStream::ListenLoopback(HoldEach({world.touches.psi_y_rad}), bound);
  ASSERT_EQ(Client(command + std::to_string(stream->port()), &out), 0) << out;
  const auto events = Events(out);
  EXPECT_EQ(OfType(events, "start").at(0).value("restored_holds", -1), 2) << out;
  EXPECT_NE(OfType(events, "guidance").at(0).value("message", "").find("y axis"), std::string::npos)
      << out;
  EXPECT_TRUE(OfType(events, "held").empty()) << out;
  ASSERT_EQ(OfType(events, "sample").size(), 1u) << out;
  const auto solved = OfType(events, "solved");
  ASSERT_EQ(solved.size(), 1u) << out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  EXPECT_FALSE(Exists("colocate-acquire-world.world-holds.csv")) << "the journal is used up";
  const json result = ClientJson("result get " + std::to_string(solved[0].value("result_id", 0)));
  ExpectTheWorldOfTheTruth(result, world.X_screen_world,
                           "world from three holds over a kill and a cut");
}

// Without a markers file the four corners of --width-mm/--height-mm are touched, named in the
// order `colocate record` knows them (lower_left, lower_right, upper_right, upper_left).
TEST_F(AcquireArmCliTest, TheFourCornersOfTheScreenSizeAreNamedInTurn) {
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  const sim::PhantomSimulator phantom(options);
  const Eigen::Isometry3d X_phantom_screen = sim::BenchScreenPose(options);
  const std::vector<Eigen::Vector2d> corners = {{-300, -200}, {300, -200}, {300, 200}, {-300, 200}};
  std::mt19937 rng(3);
  std::vector<calib::JointAngles> poses;
  for (const auto& c : corners) {
    const auto psi = phantom.Reach(X_phantom_screen * Eigen::Vector3d(c.x(), c.y(), 0.0),
                                   X_phantom_screen.linear().col(2), rng);
    ASSERT_TRUE(psi);
    poses.push_back(phantom.DeviceReadings(*psi));
  }
  auto stream = sim::SimulatedArmStream::ListenLoopback(HoldEach(poses), {});
  std::string out;
  ASSERT_EQ(Client("acquire --kind screen --session corners --auto --json --still-s 0.1 "
                   "--no-solve --width-mm 600 --height-mm 400 --phantom tcp:127.0.0.1:" +
                       std::to_string(stream->port()),
                   &out),
            0)
      << out;
  const auto events = Events(out);
  ASSERT_EQ(OfType(events, "sample").size(), 4u) << out;
  const auto guidance = OfType(events, "guidance");
  const char* names[] = {"lower_left", "lower_right", "upper_right", "upper_left"};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(guidance[i].value("next_marker", ""), names[i]) << guidance[i].dump();
    const auto p = guidance[i]["next_screen_mm"].get<std::array<double, 2>>();
    EXPECT_EQ(p[0], corners[i].x());
    EXPECT_EQ(p[1], corners[i].y());
  }
}

// A recorded stream (file:LOG) is read to its end with the same decisions: the world frame's
// three holds from a file give the one sample, as live.
TEST_F(AcquireArmCliTest, ARecordedStreamFileGivesTheSameHolds) {
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  const sim::PhantomSimulator phantom(options);
  sim::RawWorkbenchTruth truth;
  truth.X_phantom_screen = sim::BenchScreenPose(options);
  const sim::RawWorldTouches world = sim::SimulateRawWorld(phantom, truth, {});
  sim::ArmStreamOptions file_options;
  file_options.count = 3 * (kHold + kMove);
  sim::WriteArmStreamFile(Path("ARM.log"),
                          HoldEach({world.psi_origin_rad, world.psi_x_rad, world.psi_y_rad}),
                          file_options);
  std::string out;
  ASSERT_EQ(Client("acquire --kind world --session logged --app lab --auto --json --still-s 0.1 "
                   "--no-solve --phantom file:" +
                       Path("ARM.log"),
                   &out),
            0)
      << out;
  const auto events = Events(out);
  EXPECT_EQ(OfType(events, "held").size(), 2u) << out;
  const auto samples = OfType(events, "sample");
  ASSERT_EQ(samples.size(), 1u) << out;
  EXPECT_EQ(samples[0].value("last_record", 0), 2 * (kHold + kMove) + 99) << out;
}

TEST_F(AcquireArmCliTest, UsageErrorsNameTheOption) {
  std::string out;
  EXPECT_EQ(Client("acquire --kind screen --session s --width-mm 300 --height-mm 200", &out), 2);
  EXPECT_NE(out.find("--phantom"), std::string::npos) << out;
  EXPECT_EQ(Client("acquire --kind phantom-grid --session s --phantom tcp:127.0.0.1:1", &out), 2);
  EXPECT_NE(out.find("--grid"), std::string::npos) << out;
  EXPECT_EQ(Client("acquire --kind screen --session s --phantom tcp:127.0.0.1:1", &out), 2);
  EXPECT_NE(out.find("--markers"), std::string::npos) << out;
  EXPECT_EQ(Client("acquire --kind world --session s --phantom tcp:127.0.0.1:1", &out), 2);
  EXPECT_NE(out.find("--app"), std::string::npos) << out;
  EXPECT_EQ(Client("acquire --kind world --app a --session s --phantom tcp:127.0.0.1:1 --tracker "
                   "fastrak:/dev/null",
                   &out),
            2);
  EXPECT_NE(out.find("--tracker does not apply"), std::string::npos) << out;
  EXPECT_EQ(
      Client("acquire --kind world --app a --session s --phantom tcp:127.0.0.1:1 --grid G", &out),
      2);
  EXPECT_NE(out.find("--grid does not apply"), std::string::npos) << out;
  // --grid-id keeps one grid of the file; a grid the file does not have is named.
  Write("GRIDS.csv", "grid,qx_mm,qy_mm,qz_mm,psi1_rad\n1,0,0,0,0.1\n2,0,0,0,0.2\n");
  Write("MODEL.json", "{}");
  EXPECT_NE(Client("acquire --kind phantom-grid --session s --grid GRIDS.csv --grid-id 3 --model "
                   "MODEL.json --phantom tcp:127.0.0.1:1",
                   &out),
            0);
  EXPECT_NE(out.find("GRIDS.csv: no grid points of grid 3"), std::string::npos) << out;
}

}  // namespace
}  // namespace colocate
