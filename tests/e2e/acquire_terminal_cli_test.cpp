// `colocate acquire` without --auto under a pseudo-terminal, as a user at a terminal (or over
// ssh) runs it: its standard input is the slave of a pty this test holds the master of, and
// "pressing Enter" is writing a carriage return there (the terminal's line discipline turns it
// into the newline acquire counts). The presses are made at given records of the simulated
// Fastrak's stream (paced by the reader), so what is judged is the record stream, not the clock.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <regex>
#include <sstream>
#include <thread>

#include "calib/geometry/rotation.hpp"
#include "clients/sim/fastrak/fastrak_sim.hpp"
#include "tests/e2e/acquire_arm_support.hpp"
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

  // Runs `colocate <arguments>` with standard input, output and error all the slave of a new
  // pty of `columns` columns, as at a terminal over ssh, and returns its exit code; *out is
  // every byte it wrote to the terminal (read from the master as it comes, so that it never
  // blocks on a full pty), `on_line` sees each complete line as it arrives.
  int RunOnPty(const std::string& arguments, int columns, std::string* out,
               const std::function<void(const std::string&)>& on_line = {}) const {
    winsize size{};
    size.ws_row = 40;
    size.ws_col = static_cast<unsigned short>(columns);
    int master = -1, slave = -1;
    if (::openpty(&master, &slave, nullptr, nullptr, &size) != 0) return -2;
    return RunWithPty(arguments, master, slave, out, on_line);
  }
  // The same on a pty opened by the caller (both ends closed on return).
  int RunWithPty(const std::string& arguments, int master, int slave, std::string* out,
                 const std::function<void(const std::string&)>& on_line = {}) const {
    const std::string command = "cd '" + dir_ + "' && exec '" COLOCATE_BINARY "' " + arguments +
                                " --domain " + std::to_string(domain_) + " --partition " +
                                partition_ + " --timeout-s 20";
    const pid_t child = ::fork();
    if (child == 0) {
      ::setsid();
      for (int fd = 0; fd < 3; ++fd) ::dup2(slave, fd);
      ::close(master);
      ::close(slave);
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(slave);
    out->clear();
    std::size_t line_start = 0;
    int status = 0;
    bool exited = false;
    for (;;) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0) {
        char chunk[4096];
        const ssize_t n = ::read(master, chunk, sizeof chunk);
        if (n > 0) {
          out->append(chunk, static_cast<std::size_t>(n));
          for (std::size_t nl; (nl = out->find('\n', line_start)) != std::string::npos;) {
            if (on_line) on_line(out->substr(line_start, nl - line_start));
            line_start = nl + 1;
          }
          continue;
        }
        if (exited) break;  // EIO: every slave descriptor is closed
      }
      if (exited) break;
      if (::waitpid(child, &status, WNOHANG) == child) exited = true;
    }
    ::close(master);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

// The status lines drawn in `out`: the text after a "\r ESC[K" (erase the line) that is
// erased again by the next one, never ended by a newline (an event line printed after the
// clear ends with one: the terminal's "\r\n").
std::vector<std::string> StatusLines(const std::string& out) {
  std::vector<std::string> lines;
  const std::string clear = "\r\x1b[K";
  for (std::size_t at = out.find(clear); at != std::string::npos;) {
    const std::size_t from = at + clear.size();
    const std::size_t next = out.find(clear, from);
    const std::size_t end = std::min(next, out.find('\n', from));
    if (next != std::string::npos && end == next && next > from) {
      lines.push_back(out.substr(from, next - from));
    }
    at = next;
  }
  return lines;
}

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

// At a terminal the live status line is kept below the event lines with plain ANSI: drawn after
// "\r ESC[K" (erase the line), never longer than the terminal is wide, showing how far the
// last window is from still (mm, degrees), how long the stylus has been held, the samples so
// far, the spread (the coverage) and, from the fourth sample, the preliminary pivot; each event
// line is printed at the start of a cleared line; the whole stage still ends solved and active.
// Piped, and with --no-live at the terminal, the same run writes no escape byte at all.
TEST_F(AcquireTerminalCliTest, AtATerminalALiveStatusLineStaysBelowTheEventLines) {
  constexpr std::uint64_t kHold = 40, kMove = 12;
  const auto acquire = [&](const std::string& session, const std::string& more, std::string* out,
                           bool on_pty) {
    sim::SimulatedFastrakOptions options;
    options.distort = false;
    options.paced_by_reader = true;
    options.disconnect_after_frames = 30 * (kHold + kMove);  // a bound, if it never ended
    sim::SimulatedFastrak fake(sim::HoldAndMove(PivotPoses(), kHold, kMove), options);
    const std::string arguments = "acquire --kind pivot --auto --still-s 0.2 --pre-corrected " +
                                  more + " --session " + session +
                                  " --tracker fastrak:" + fake.device_path();
    return on_pty ? RunOnPty(arguments, 160, out) : Client(arguments, out);
  };
  std::string out;
  ASSERT_EQ(acquire("live", "", &out, true), 0) << out;
  const std::vector<std::string> status = StatusLines(out);
  ASSERT_GE(status.size(), 12u) << out;
  const std::regex live_line(
      R"(\[(still|moving)\] \d+\.\d\d mm \d+\.\d\d deg, held \d+\.\d/0\.2 s \| \d+ samples \| )"
      R"(spread \d+\.\d of 15\.0 degrees.*)");
  bool preliminary = false, moving = false, still = false;
  for (const std::string& line : status) {
    EXPECT_TRUE(std::regex_match(line, live_line)) << "[" << line << "]";
    EXPECT_LE(line.size(), 159u) << "wider than the terminal: " << line;
    moving |= line.rfind("[moving]", 0) == 0;
    still |= line.rfind("[still]", 0) == 0;
    // The preliminary pivot of the samples so far: close to the truth's tip (1.5, -2, 148).
    std::smatch m;
    if (std::regex_search(
            line, m,
            std::regex(R"(preliminary: tip \((-?\d+\.\d+), (-?\d+\.\d+), (-?\d+\.\d+)\) mm)"))) {
      preliminary = true;
      EXPECT_NEAR(std::stod(m[1]), kTip.x(), 1.0) << line;
      EXPECT_NEAR(std::stod(m[2]), kTip.y(), 1.0) << line;
      EXPECT_NEAR(std::stod(m[3]), kTip.z(), 1.0) << line;
    }
  }
  EXPECT_TRUE(preliminary) << out;
  std::printf("%zu status lines drawn; the last: %s\n", status.size(), status.back().c_str());
  EXPECT_TRUE(moving) << out;
  EXPECT_TRUE(still) << out;
  // The event lines still print, each at the start of a cleared line.
  for (int k = 1; k <= 12; ++k) {
    const std::string line = "sample " + std::to_string(k) + " durable";
    const std::size_t at = out.find(line);
    ASSERT_NE(at, std::string::npos) << line << "\n" << out;
    EXPECT_EQ(out.compare(at - 4, 4, "\r\x1b[K"), 0) << line;
  }
  // The stage ends solved and active, and the status line is cleared before the end.
  std::smatch solved;
  ASSERT_TRUE(std::regex_search(out, solved, std::regex(R"(pivot: result (\d+) active)"))) << out;
  bool active = false;
  const json history = ClientJson("history --kind pivot");
  for (const auto& r : history.at("results")) {
    active |= r.value("result_id", 0) == std::stoi(solved[1].str()) &&
              r.value("lifecycle", "") == "active";
  }
  EXPECT_TRUE(active) << "result " << solved[1] << " active on the server: " << history.dump();
  EXPECT_LT(out.rfind("\x1b[K"), solved.position(0)) << "a status line after the result";

  // Piped (popen): not one escape byte, nor a carriage return; the same events.
  ASSERT_EQ(acquire("piped", "", &out, false), 0) << out;
  EXPECT_EQ(out.find('\x1b'), std::string::npos) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos) << out;
  EXPECT_NE(out.find("sample 12 durable"), std::string::npos) << out;
  // --no-live at the terminal: none either.
  ASSERT_EQ(acquire("quiet", "--no-live", &out, true), 0) << out;
  EXPECT_EQ(out.find('\x1b'), std::string::npos) << out;
  EXPECT_NE(out.find("sample 12 durable"), std::string::npos) << out;
}

// The arm-driven kinds at a terminal (clients/cli/acquire_arm.cpp), without --auto: Enter on the
// pty takes a sample when the arm is still and is refused while it moves. The arm streams over a
// real FIFO; each press is made at a given sample of the arm's stream, once acquire has read every
// line before it (the FIFO empty) and so the arm's state at the press is known: the press falls
// 120 samples into each hold (the 0.1 s window, 100 samples, still) and 30 into each move.
TEST_F(AcquireTerminalCliTest, EnterAtTheArmKindsTakesASampleWhenStillAndIsRefusedWhileMoving) {
  using testing_arm::kHold;
  using testing_arm::kMove;
  constexpr std::uint64_t kPeriod = kHold + kMove, kStillPress = 120, kMovingPress = kHold + 30;
  // Four distinct arm poses (the corners of --width-mm/--height-mm; --no-solve: only the
  // samples matter here).
  std::vector<calib::JointAngles> poses;
  for (int i = 0; i < 4; ++i) {
    poses.push_back({0.1 * i, 0.2 - 0.05 * i, 0.3 + 0.04 * i, 0.1, -0.2 * i, 0.05 * i});
  }
  const std::string fifo = Path("joints.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Opened read-write so that the open does not wait for acquire.
  const int fd = ::open(fifo.c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  std::atomic<int> master{-1};  // the pty's master, set once acquire runs on it
  std::atomic<int> answers{0}, presses{0};
  std::atomic<bool> finished{false};
  const auto wait_for = [&](const std::function<bool()>& ready) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!ready() && !finished && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return ready();
  };
  const sim::ArmTrajectory hold = testing_arm::HoldEach(poses);
  // A bound: if the presses were not answered the stream ends (and acquire with it) instead of
  // waiting for Enter for ever.
  sim::ArmStreamOptions bound;
  bound.count = (poses.size() + 1) * kPeriod;
  sim::SimulatedArmStream stream(
      fd,
      [&](std::uint64_t k) {
        const std::uint64_t i = k / kPeriod, in = k % kPeriod;
        if (i < poses.size() &&
            (in == kStillPress || (in == kMovingPress && i + 1 < poses.size()))) {
          // Every line before sample k read by acquire: Enter now is at sample k - 1.
          const bool drained = wait_for([&] {
            int unread = 0;
            return ::ioctl(fd, FIONREAD, &unread) == 0 && unread == 0 && master >= 0;
          });
          const int before = answers;
          if (!drained || ::write(master, "\r", 1) != 1) return hold(k);
          ++presses;
          wait_for([&] { return answers > before; });  // taken or refused
        }
        return hold(k);
      },
      bound);
  // RunOnPty with the master made here, so that the stream's thread can press Enter on it.
  winsize size{};
  size.ws_col = 120;
  int slave = -1, pty_master = -1;
  ASSERT_EQ(::openpty(&pty_master, &slave, nullptr, nullptr, &size), 0);
  master = pty_master;
  std::string out;
  const int code = RunWithPty(
      "acquire --kind screen --session enter-arm --json --still-s 0.1 --no-solve --width-mm 600 "
      "--height-mm 400 --phantom stream:" +
          fifo,
      pty_master, slave, &out, [&](const std::string& line) {
        if (line.find("\"event\":\"sample\"") != std::string::npos ||
            line.find("\"event\":\"refused\"") != std::string::npos) {
          ++answers;
        }
      });
  finished = true;
  stream.Stop();
  EXPECT_EQ(code, 0) << out;
  std::vector<json> samples, refused;
  std::string trigger;
  for (const json& e : testing_arm::Events(out)) {
    const std::string name = e.value("event", "");
    if (name == "start") trigger = e.value("trigger", "");
    if (name == "sample") samples.push_back(e);
    if (name == "refused") refused.push_back(e);
  }
  EXPECT_EQ(trigger, "enter-or-button");
  EXPECT_EQ(presses.load(), 7);
  ASSERT_EQ(samples.size(), 4u) << out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].value("last_record", std::uint64_t{0}), i * kPeriod + kStillPress - 1)
        << "taken at the Enter inside hold " << i << "\n"
        << out;
  }
  ASSERT_EQ(refused.size(), 3u) << out;
  for (std::size_t i = 0; i < refused.size(); ++i) {
    EXPECT_NE(refused[i].value("reason", "").find("moving: the arm's joints spread"),
              std::string::npos)
        << refused[i].dump();
    EXPECT_EQ(refused[i].value("last_record", std::uint64_t{0}), i * kPeriod + kMovingPress - 1);
  }
}

}  // namespace
}  // namespace colocate
