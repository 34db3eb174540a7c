// `colocate acquire` without --auto under a pseudo-terminal, as a user at a terminal (or over
// ssh) runs it: its standard input is the slave of a pty this test holds the master of, and
// "pressing Enter" is writing a carriage return there (the terminal's line discipline turns it
// into the newline acquire counts). The presses are made at given records of the simulated
// Fastrak's stream (paced by the reader), so what is judged is the record stream, not the clock.
#include <fcntl.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <atomic>
#include <sstream>

#include "calib/geometry/rotation.hpp"
#include "clients/sim/fastrak/fastrak_sim.hpp"
#include "tests/e2e/service_cli_fixture.hpp"

namespace colocate {
namespace {

using nlohmann::json;

const Eigen::Vector3d kTip(1.5, -2.0, 148.0);      // p_receiver_tip, truth
const Eigen::Vector3d kPivot(40.0, 310.0, 280.0);  // p_transmitter_pivot, truth

// The stylus pivoting about kPivot, tilted 15..35 degrees at 16 azimuths, twisted +-40.
std::vector<Eigen::Isometry3d> PivotPoses() {
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 16; ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() =
        (Eigen::AngleAxisd(calib::DegToRad(360.0 * i / 16), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(calib::DegToRad(15.0 + 10.0 * (i % 3)), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(calib::DegToRad(i % 2 ? 40.0 : -40.0), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(calib::kPi, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    X.translation() = kPivot - X.linear() * kTip;
    poses.push_back(X);
  }
  return poses;
}

class AcquireTerminalCliTest : public ServiceCliTest {
 protected:
  // Runs `colocate <arguments>` with its standard input the slave of a new pty (stdout and stderr
  // to a file) and returns its exit code; `master` is the pty's master, open until it returns.
  int RunUnderPty(const std::string& arguments, int master, int slave, std::string* out) const {
    const std::string command = "cd '" + dir_ + "' && exec '" COLOCATE_BINARY "' " + arguments +
                                " --domain " + std::to_string(domain_) + " --partition " +
                                partition_ + " --timeout-s 20 >acquire.out 2>&1";
    const pid_t child = ::fork();
    if (child == 0) {
      ::setsid();
      ::dup2(slave, 0);
      ::close(master);
      ::close(slave);
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    *out = Read("acquire.out");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

// Enter at record 30 of each hold (the 0.2 s window, 24 records, lies inside the 40-record hold)
// and again at record 45, while the stylus moves: each hold gives one sample, taken at its
// press, and each move one refusal; the stage ends by itself when met, solves and activates.
TEST_F(AcquireTerminalCliTest, EnterTakesASampleWhenStillAndIsRefusedWhileMoving) {
  constexpr std::uint64_t kHold = 40, kMove = 12, kPeriod = kHold + kMove;
  int master = -1, slave = -1;
  ASSERT_EQ(::openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  std::atomic<int> presses{0};
  sim::SimulatedFastrakOptions options;
  options.distort = false;
  options.paced_by_reader = true;
  // A bound: if the presses were never taken, the line goes after 30 holds and acquire fails,
  // instead of waiting for Enter for ever.
  options.disconnect_after_frames = 30 * kPeriod;
  options.on_frame = [&](std::uint64_t k) {
    const std::uint64_t in = k % kPeriod;
    if (in == 30 || in == 45) {
      if (::write(master, "\r", 1) == 1) ++presses;
    }
  };
  sim::SimulatedFastrak fake(sim::HoldAndMove(PivotPoses(), kHold, kMove), options);
  // The echo of the line discipline comes back on the master: drain it so it never fills.
  ::fcntl(master, F_SETFL, O_NONBLOCK);
  std::string out;
  const int code = RunUnderPty(
      "acquire --kind pivot --session enter --json --still-s 0.2 --pre-corrected --tracker "
      "fastrak:" +
          fake.device_path(),
      master, slave, &out);
  char drain[4096];
  while (::read(master, drain, sizeof drain) > 0) {
  }
  ::close(slave);
  ::close(master);
  ASSERT_EQ(code, 0) << out;
  std::vector<json> samples, refusals, solved;
  std::string trigger;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '{') continue;
    const json e = json::parse(line);
    const std::string name = e.value("event", "");
    if (name == "start") trigger = e.value("trigger", "");
    if (name == "sample") samples.push_back(e);
    if (name == "refused") refusals.push_back(e);
    if (name == "solved") solved.push_back(e);
  }
  EXPECT_EQ(trigger, "enter-or-button");
  ASSERT_GE(samples.size(), 12u) << out;  // --min-samples' default for pivot
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::uint64_t last = samples[i].value("last_record", std::uint64_t{0});
    EXPECT_EQ(last / kPeriod, i) << "one sample per hold, taken on its Enter\n" << out;
    // Taken at the press: the record the press was written before, or one or two after.
    EXPECT_GE(last % kPeriod, 29u) << i;
    EXPECT_LE(last % kPeriod, 33u) << i;
  }
  ASSERT_GE(refusals.size(), samples.size() - 1) << out;
  EXPECT_NE(refusals[0].value("reason", "").find("moving"), std::string::npos) << out;
  EXPECT_GE(presses.load(), static_cast<int>(2 * samples.size() - 1));
  ASSERT_EQ(solved.size(), 1u) << out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
}

}  // namespace
}  // namespace colocate
