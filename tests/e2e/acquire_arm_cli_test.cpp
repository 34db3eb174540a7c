// `colocate acquire` driven by the PHANToM's joint stream alone (phantom-grid, screen, world):
// the simulated arm streams over loopback TCP or a real FIFO into a `colocate acquire` process,
// which takes a sample at each still hold of the arm's own stream, records it on a real
// colocate-server and solves. For the grid the simulated user follows the guidance live: this
// test reads acquire's JSON events and moves the arm to the point each one names.
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/rotation.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "tests/e2e/service_cli_fixture.hpp"

namespace colocate {
namespace {

using nlohmann::json;

std::vector<json> Events(const std::string& out) {
  std::vector<json> events;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] == '{') events.push_back(json::parse(line));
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

// A `colocate` process whose standard output this test reads as it comes (stderr to a file).
class LiveClient {
 public:
  LiveClient(const std::string& command_line, const std::string& stderr_path) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      const int err = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      ::dup2(err, 2);
      const int null = ::open("/dev/null", O_RDONLY);
      ::dup2(null, 0);
      ::close(fds[0]);
      ::close(fds[1]);
      ::execl("/bin/sh", "sh", "-c", command_line.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
  }
  ~LiveClient() {
    if (pid_ > 0) Wait();
    if (fd_ >= 0) ::close(fd_);
  }
  // The next JSON event, or nothing at the end of its output or after `timeout_ms`.
  std::optional<json> Next(int timeout_ms = 60000) {
    while (true) {
      const auto newline = buffer_.find('\n');
      if (newline != std::string::npos) {
        const std::string line = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        all_ += line + "\n";
        if (!line.empty() && line[0] == '{') return json::parse(line);
        continue;
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, timeout_ms) <= 0) return std::nullopt;
      char chunk[4096];
      const ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n <= 0) return std::nullopt;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  int Wait() {
    while (Next()) {
    }
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  const std::string& output() const { return all_; }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string buffer_, all_;
};

// A 4 x 4 row-major matrix of a result's estimate.
Eigen::Isometry3d Matrix(const json& rows) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) X.matrix()(r, c) = rows.at(r).at(c).get<double>();
  }
  return X;
}

constexpr std::uint64_t kHold = 150, kMove = 60;  // frames at 1 kHz; the window is 0.1 s

class AcquireArmCliTest : public ServiceCliTest {
 protected:
  std::string Command(const std::string& arguments) const {
    return "cd '" + dir_ + "' && exec '" COLOCATE_BINARY "' " + arguments + " --domain " +
           std::to_string(domain_) + " --partition " + partition_ + " --timeout-s 20";
  }
  // The PHANToM calibrated on the server from its simulated grid files (upstream of screen and
  // world), as a workbench does.
  void CalibrateUpstreamPhantom() {
    Record("--kind phantom-grid --simulate --seed 1 --session grids --out-model " +
           Path("MODEL.json"));
    ASSERT_EQ(
        ClientJson("solve --kind phantom --session grids --mode full --model " + Path("MODEL.json"))
            .value("lifecycle", ""),
        "active");
  }
};

// Holds `poses` in turn (kHold frames each, kMove frames of interpolation between): the
// simulated user touching a fixed list of points.
sim::ArmTrajectory HoldEach(std::vector<calib::JointAngles> poses) {
  return [poses](std::uint64_t k) {
    const std::uint64_t period = kHold + kMove, i = k / period, in = k % period;
    sim::ArmSample a;
    a.psi_rad = poses[std::min<std::size_t>(i, poses.size() - 1)];
    if (in >= kHold && i + 1 < poses.size()) {
      const double t = static_cast<double>(in - kHold + 1) / (kMove + 1);
      for (std::size_t j = 0; j < 6; ++j) a.psi_rad[j] += t * (poses[i + 1][j] - a.psi_rad[j]);
    }
    return a;
  };
}

// The grid stage with the simulated user following the guidance: each guidance event names a
// point; the arm moves there and holds. Every point is touched, the condition number ends below
// the gate, the solve is active and the table is accurate against the simulator's truth.
TEST_F(AcquireArmCliTest, PhantomGridFollowingTheGuidanceIsSolvedActiveAndAccurate) {
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  const sim::PhantomSimulator phantom(options);
  const sim::SimulatedPhantomData& data = phantom.data();
  io::CsvWriter grids({"grid", "qx_mm", "qy_mm", "qz_mm"});
  for (const auto& s : data.samples) {
    grids.AddRow({static_cast<double>(s.grid), s.p_grid.x(), s.p_grid.y(), s.p_grid.z()});
  }
  grids.WriteFile(Path("GRIDS.csv"));
  Write("MODEL.json", estimates::PhantomModelToJson(data.model).dump());
  std::unique_ptr<sim::DrivenArmStream> arm;
  calib::JointAngles current = data.samples[0].psi_rad, target = current;
  std::uint64_t k = 0;
  sim::ArmStreamOptions arm_options;
  arm = std::make_unique<sim::DrivenArmStream>(
      [&](std::uint64_t frame) {
        sim::ArmSample a;
        a.psi_rad = target;
        const std::uint64_t in = frame % (kHold + kMove);
        if (in < kMove) {
          const double t = static_cast<double>(in + 1) / (kMove + 1);
          for (std::size_t j = 0; j < 6; ++j)
            a.psi_rad[j] = current[j] + t * (target[j] - current[j]);
        }
        return a;
      },
      arm_options);
  LiveClient acquire(
      Command("acquire --kind phantom-grid --session grid --auto --json "
              "--still-s 0.1 --max-condition 120 --grid " +
              Path("GRIDS.csv") + " --model " + Path("MODEL.json") + " --journal " +
              Path("JOURNAL.csv") + " --phantom tcp:127.0.0.1:" + std::to_string(arm->port())),
      Path("acquire.err"));
  std::mt19937 rng(5);
  std::map<int, int> touches;
  std::vector<double> conditions;
  int guided = 0;
  while (auto e = acquire.Next()) {
    const std::string name = e->value("event", "");
    if (name == "sample" && e->contains("condition_number") &&
        !(*e)["condition_number"].is_null()) {
      conditions.push_back((*e)["condition_number"].get<double>());
    }
    if (name != "guidance" || !e->contains("next_point")) continue;
    if (e->value("message", "") == "requirement met") continue;
    // Move to the named point: its true place (plus the user's placement error) reached by the
    // simulated arm; the first touch of a point is the simulator's own sample of it.
    const int point = e->value("next_point", -1);
    const int grid = e->value("next_grid", 0);
    const auto q = (*e)["next_q_mm"].get<std::array<double, 3>>();
    const Eigen::Vector3d p_grid(q[0], q[1], q[2]);
    calib::JointAngles psi{};
    bool found = false;
    for (const auto& s : data.samples) {
      if (!touches[point] && s.grid == grid && (s.p_grid - p_grid).norm() < 1e-6) {
        psi = s.psi_rad, found = true;
      }
    }
    if (!found) {  // touched again: another reach, the stylus turned otherwise
      const Eigen::Isometry3d& X = data.true_grid_poses.at(grid);
      std::normal_distribution<double> noise(0.0, 0.3);
      for (int attempt = 0; attempt < 20 && !found; ++attempt) {
        const Eigen::Vector3d p = X * p_grid + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        if (const auto reached = phantom.Reach(p, X.linear().col(2), rng)) {
          psi = phantom.DeviceReadings(*reached), found = true;
        }
      }
      ASSERT_TRUE(found) << "cannot reach point " << point;
    }
    ++touches[point];
    ++guided;
    current = target;
    target = psi;
    for (std::uint64_t f = 0; f < kHold + kMove; ++f) arm->Send(k++);
    ASSERT_LT(guided, 400) << acquire.output();
  }
  const int code = acquire.Wait();
  Write("acquire.out", acquire.output());
  const auto events = Events(acquire.output());
  const auto samples = OfType(events, "sample");
  const auto solved = OfType(events, "solved");
  ASSERT_EQ(code, 0) << acquire.output() << Read("acquire.err");
  ASSERT_EQ(solved.size(), 1u);
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  // Every point touched and the condition number below the gate: the stage ended by itself,
  // before --max-samples (3 x the points). The gate is 120 here, not the paper's 100: this scene
  // (the simulator's bench tilted 40 degrees against axis 1) keeps d0 and d1 close to one
  // direction (the weakest, about 115 however often the points are touched again; see
  // clients/devices/README.md); with 100 the stage runs to --max-samples and still solves.
  const json& last = samples.back();
  EXPECT_EQ(last.value("remaining", -1), 0) << last.dump();
  EXPECT_EQ(touches.size(), data.samples.size());
  EXPECT_LT(samples.size(), 3 * data.samples.size());
  ASSERT_FALSE(conditions.empty());
  EXPECT_LT(conditions.back(), 120.0) << last.dump();
  EXPECT_LT(conditions.back(), conditions.front() / 2) << "the guidance lowered it";
  EXPECT_FALSE(last["weakest"].empty()) << last.dump();
  // The table against the simulator's truth, over 200 random poses of the grids' region.
  const json result = ClientJson("result get " + std::to_string(solved[0].value("result_id", 0)));
  const calib::PhantomModel model =
      estimates::ParsePhantomModel(estimates::Json::parse(result["estimate"].dump()), "estimate");
  const calib::ErrorMetrics truth =
      calib::ComputeErrorMetrics(phantom.TruthDistances(model.table, 200, 7));
  const calib::ErrorMetrics nominal =
      calib::ComputeErrorMetrics(phantom.TruthDistances(data.model.table, 200, 7));
  std::printf(
      "phantom-grid guided: %zu samples for %zu points, condition number %.0f -> %.0f, tip error "
      "%.2f mm RMS (nominal %.1f mm)\n",
      samples.size(), data.samples.size(), conditions.front(), conditions.back(), truth.rms_mm,
      nominal.rms_mm);
  EXPECT_LT(truth.rms_mm, 1.0);
}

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
  sim::RawWorkbenchTruth truth;
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  truth.X_phantom_screen = sim::BenchScreenPose(options);
  const ScreenScene scene = WriteMarkers(Path("MARKERS.csv"), truth);
  {
    auto stream = sim::SimulatedArmStream::ListenLoopback(HoldEach(scene.poses), {});
    std::string out;
    ASSERT_EQ(Client("acquire --kind screen --session screen --auto --json --still-s 0.1 "
                     "--markers " +
                         Path("MARKERS.csv") +
                         " --phantom tcp:127.0.0.1:" + std::to_string(stream->port()),
                     &out),
              0)
        << out;
  }
  const sim::PhantomSimulator phantom(options);
  sim::RawWorldSimOptions world_options;
  world_options.X_screen_world.translation() = Eigen::Vector3d(40.0, -30.0, 0.0);
  world_options.X_screen_world.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const sim::RawWorldTouches world = sim::SimulateRawWorld(phantom, truth, world_options);
  auto stream = sim::SimulatedArmStream::ListenLoopback(
      HoldEach({world.psi_origin_rad, world.psi_x_rad, world.psi_y_rad}), {});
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
  // Against the truth: the world frame in the screen frame, through the calibrated PHANToM and
  // screen (each ~0.5 mm) and the touches' own 0.5 mm.
  const Eigen::Isometry3d X = Matrix(result["estimate"]["matrix_parent_local"]);
  const double origin_error = (X.translation() - world_options.X_screen_world.translation()).norm();
  const double angle_error_deg = calib::RadToDeg(
      Eigen::AngleAxisd(X.linear().transpose() * world_options.X_screen_world.linear()).angle());
  std::printf("world from three holds: origin %.2f mm, axes %.2f degrees from the truth\n",
              origin_error, angle_error_deg);
  EXPECT_LT(origin_error, 2.0);
  EXPECT_LT(angle_error_deg, 1.0);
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
}

}  // namespace
}  // namespace colocate
