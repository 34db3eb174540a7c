#pragma once

// What the tests of `colocate acquire` driven by the arm share: a client process read live, the
// JSON events of an output, the fixture (a real server), and the simulated arm holding poses.
#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "clients/sim/phantom/grid_touch_sim.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "tests/e2e/service_cli_fixture.hpp"

namespace colocate::testing_arm {

using nlohmann::json;

inline std::vector<json> Events(const std::string& out) {
  std::vector<json> events;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] == '{') events.push_back(json::parse(line));
  }
  return events;
}

inline std::vector<json> OfType(const std::vector<json>& events, const std::string& name) {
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
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string buffer_, all_;
};

// A 4 x 4 row-major matrix of a result's estimate.
inline Eigen::Isometry3d Matrix(const json& rows) {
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
inline sim::ArmTrajectory HoldEach(std::vector<calib::JointAngles> poses) {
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

// The simulated workbench with its bench nearer the arm (its centre 400 mm in front of the base
// and 300 mm below it instead of 520 and 380): the arrangement in which the scaled condition
// number follows the paper's pattern, the bench grid alone above 150 and both grids below 100
// (165-207 and 93-99 for seeds 1-5, every point once). With the default bench the base row's
// weakest direction (d0, d1, alpha0), which only grid 1 constrains, keeps both grids near 115-130.
inline sim::PhantomSimulatorOptions NearBenchScene(std::uint32_t seed) {
  sim::PhantomSimulatorOptions options;
  options.seed = seed;
  options.bench_center_x_mm = 400.0;
  options.bench_center_z_mm = -300.0;
  return options;
}

// What a guided grid acquisition gave: acquire's exit code, its output (stdout and stderr) and
// its JSON events.
struct GuidedGridRun {
  int code = -1;
  std::string out;
  std::vector<json> events;
};

// The simulated user of `colocate acquire --kind phantom-grid`: reads acquire's JSON events and
// moves the simulated arm (over loopback TCP) to every point a guidance event names, holding it
// there (sim::GridToucher: the first touch of a point is the simulator's own sample of it, a
// later one another reach with the stylus turned otherwise). `touches` counts the touches per
// point index of the guidance.
class GuidedGridUser {
 public:
  explicit GuidedGridUser(const sim::PhantomSimulator& phantom)
      : phantom_(phantom), toucher_(phantom) {}
  // Runs `command` (acquire ... --json --auto, without --phantom) with the arm's stream appended
  // as --phantom tcp:127.0.0.1:PORT. With stop_after > 0 the arm's stream closes after that many
  // samples. With wrong_at > 0 the user first touches another grid point after that many samples,
  // and the right one once acquire refuses it.
  GuidedGridRun Run(const std::string& command, const std::string& stderr_path,
                    std::size_t stop_after = 0, std::size_t wrong_at = 0) {
    const auto& data = phantom_.data();
    // The clock continues from the user's last run (a resumed session's second stream).
    auto arm =
        std::make_unique<sim::MoveThenHoldArm>(data.samples[0].psi_rad, next_frame_, kHold, kMove);
    LiveClient acquire(command + " --phantom tcp:127.0.0.1:" + std::to_string(arm->port()),
                       stderr_path);
    std::size_t samples = 0;
    int guided = 0;
    std::optional<calib::JointAngles> right;  // where the user should have gone
    const auto move_to = [&](const calib::JointAngles& psi) { arm->MoveTo(psi); };
    while (auto e = acquire.Next()) {
      const std::string name = e->value("event", "");
      if (name == "sample" && ++samples == stop_after) break;
      if (name == "refused" && right) {
        move_to(*right);
        right.reset();
        continue;
      }
      if (name != "guidance" || e->value("message", "") == "requirement met") continue;
      const int point = e->value("next_point", -1), grid = e->value("next_grid", 0);
      const auto q = (*e)["next_q_mm"].get<std::array<double, 3>>();
      const Eigen::Vector3d p_grid(q[0], q[1], q[2]);
      const auto touched = toucher_.Touch(point, grid, p_grid);
      EXPECT_TRUE(touched.has_value()) << "cannot reach point " << point;
      calib::JointAngles psi = touched.value_or(calib::JointAngles{});
      if (wrong_at > 0 && samples == wrong_at) {
        // The simulator's touch of the next point in its list instead (127 mm or more away).
        std::size_t i = 0;
        while ((data.samples[i].p_grid - p_grid).norm() > 1e-6 || data.samples[i].grid != grid) ++i;
        right = psi;
        psi = data.samples[(i + 1) % data.samples.size()].psi_rad;
        wrong_at = 0;
      }
      move_to(psi);
      if (++guided > 400) break;
    }
    next_frame_ = arm->next_frame();
    arm.reset();  // the stream closes
    GuidedGridRun run;
    run.code = acquire.Wait();
    std::ifstream err(stderr_path);
    run.out = acquire.output() + std::string(std::istreambuf_iterator<char>(err), {});
    run.events = Events(acquire.output());
    return run;
  }
  const std::map<int, int>& touches() const { return toucher_.touches(); }

 private:
  const sim::PhantomSimulator& phantom_;
  sim::GridToucher toucher_;
  std::uint64_t next_frame_ = 0;
};

}  // namespace colocate::testing_arm
