// The PHANToM joint stream: the simulated arm streams its readings over a FIFO, a loopback TCP
// socket and a file; the reader gets them back exactly (9 decimals) in every case.
#include "clients/devices/phantom/joint_stream.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fcntl.h>

#include <filesystem>

#include "calib/phantom/phantom_model.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate {
namespace {

using devices::phantom::JointSample;
using devices::phantom::JointStreamSource;
using std::chrono::milliseconds;

// The simulated arm's grid samples as an absolute-joint-3 device reports them; the button is
// pressed on every fifth sample.
struct ArmFixture {
  sim::PhantomSimulatorOptions options;
  sim::PhantomSimulator simulator{Options()};
  static sim::PhantomSimulatorOptions Options() {
    sim::PhantomSimulatorOptions o;
    o.joint3 = calib::Joint3Convention::kAbsolute;
    return o;
  }
  sim::ArmTrajectory Trajectory() const {
    return [this](std::uint64_t k) {
      const auto& samples = simulator.data().samples;
      sim::ArmSample a;
      a.psi_rad = samples[k % samples.size()].psi_rad;
      a.buttons = k % 5 == 4 ? 1u : 0u;
      return a;
    };
  }
};

std::vector<JointSample> ReadAll(JointStreamSource& source, std::size_t want) {
  std::vector<JointSample> out;
  while (out.size() < want && !source.at_end()) {
    for (auto& s : source.Read(milliseconds(2000))) out.push_back(s);
  }
  return out;
}

void ExpectStream(const std::vector<JointSample>& got, const ArmFixture& arm,
                  const sim::ArmStreamOptions& options) {
  const auto trajectory = arm.Trajectory();
  for (std::size_t k = 0; k < got.size(); ++k) {
    const sim::ArmSample want = trajectory(k);
    EXPECT_EQ(got[k].index, k);
    EXPECT_EQ(got[k].t_us, options.t0_us + static_cast<std::int64_t>(k) * options.period_us);
    EXPECT_EQ(got[k].button_pressed(), k % 5 == 4) << k;
    for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(got[k].psi_rad[j], want.psi_rad[j], 5e-10);
  }
}

TEST(JointStream, TheSimulatedArmOverAFifoArrivesExactlyWithItsJoint3Convention) {
  ArmFixture arm;
  const std::string fifo = ::testing::TempDir() + "joints_" + std::to_string(::getpid());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  JointStreamSource source("stream:" + fifo);  // a reader first: the writer's open then succeeds
  sim::ArmStreamOptions options;
  options.count = 500;
  options.joint3_absolute = true;
  sim::SimulatedArmStream arm_stream(::open(fifo.c_str(), O_WRONLY | O_CLOEXEC), arm.Trajectory(),
                                     options);
  const auto got = ReadAll(source, 500);
  ASSERT_EQ(got.size(), 500u);
  ExpectStream(got, arm, options);
  ASSERT_TRUE(source.parser().joint3_absolute());
  EXPECT_TRUE(*source.parser().joint3_absolute());
  // Absolute psi3 converted as the model file says gives the table's angles back.
  const calib::JointAngles table =
      calib::ToTableJointAngles(got[0].psi_rad, calib::Joint3Convention::kAbsolute);
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_NEAR(table[j], arm.simulator.data().TableConventionSamples()[0].psi_rad[j], 1e-9);
  }
  // The sender is done and closed: a clear error, and what was read stays.
  try {
    while (true) source.Read(milliseconds(2000));
  } catch (const devices::phantom::JointStreamClosed& e) {
    EXPECT_NE(std::string(e.what()).find("closed"), std::string::npos) << e.what();
  }
  std::filesystem::remove(fifo);
}

TEST(JointStream, AFifoWhoseWriterStartsLaterOrRestartsIsWaitedFor) {
  ArmFixture arm;
  const std::string fifo = ::testing::TempDir() + "late_" + std::to_string(::getpid());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  JointStreamSource source("stream:" + fifo);
  EXPECT_TRUE(source.Read(milliseconds(10)).empty());  // no writer yet: nothing, no error
  // An adapter that opened the FIFO and went away before sending anything (restarted): still
  // waited for, not taken for the end of the stream.
  ::close(::open(fifo.c_str(), O_WRONLY | O_CLOEXEC));
  EXPECT_TRUE(source.Read(milliseconds(10)).empty());
  EXPECT_TRUE(source.Read(milliseconds(10)).empty());
  sim::ArmStreamOptions options;
  options.count = 50;
  sim::SimulatedArmStream late(::open(fifo.c_str(), O_WRONLY | O_CLOEXEC), arm.Trajectory(),
                               options);
  EXPECT_EQ(ReadAll(source, 50).size(), 50u);
  std::filesystem::remove(fifo);
}

TEST(JointStream, OverLoopbackTcp) {
  ArmFixture arm;
  sim::ArmStreamOptions options;
  options.count = 3000;
  auto server = sim::SimulatedArmStream::ListenLoopback(arm.Trajectory(), options);
  JointStreamSource source("tcp:127.0.0.1:" + std::to_string(server->port()));
  const auto got = ReadAll(source, 3000);
  ASSERT_EQ(got.size(), 3000u);
  ExpectStream(got, arm, options);
}

TEST(JointStream, FromARecordedFile) {
  ArmFixture arm;
  const std::string path = ::testing::TempDir() + "joints_" + std::to_string(::getpid()) + ".txt";
  sim::ArmStreamOptions options;
  options.count = 120;
  sim::WriteArmStreamFile(path, arm.Trajectory(), options);
  JointStreamSource source("file:" + path);
  const auto got = ReadAll(source, 1000000);
  EXPECT_TRUE(source.at_end());
  ASSERT_EQ(got.size(), 120u);
  ExpectStream(got, arm, options);
  std::filesystem::remove(path);
}

TEST(JointStream, OnlyLoopbackIsAccepted) {
  try {
    JointStreamSource source("tcp:192.168.1.5:7000");
    FAIL();
  } catch (const devices::phantom::JointStreamError& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1 only"), std::string::npos) << e.what();
  }
  EXPECT_THROW(JointStreamSource("serial:/dev/ttyS0"), devices::phantom::JointStreamError);
}

TEST(JointStream, AMalformedLineNamesItsLineAndField) {
  devices::phantom::JointStreamParser parser("test");
  const std::string text =
      "# colocate-joints 1 joint3=relative\n"
      "100 0.1 0.2 0.3 0.4 0.5 0.6 0\n"
      "200 0.1 0.2 zero 0.4 0.5 0.6 1\n";
  try {
    parser.Feed(text.data(), text.size(), 0);
    FAIL();
  } catch (const devices::phantom::JointStreamError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3: field psi3 'zero'"), std::string::npos)
        << e.what();
  }
  // A buttons mask beyond 32 bits is refused, not read modulo 2^32 (4294967297 would have been
  // a pressed button).
  devices::phantom::JointStreamParser wide("test");
  const std::string wide_text = "100 0 0 0 0 0 0 4294967297\n";
  try {
    wide.Feed(wide_text.data(), wide_text.size(), 0);
    ADD_FAILURE() << "buttons 4294967297 taken";
  } catch (const devices::phantom::JointStreamError& e) {
    EXPECT_NE(std::string(e.what()).find("line 1: field buttons '4294967297'"), std::string::npos)
        << e.what();
  }
  devices::phantom::JointStreamParser backwards("test");
  const std::string back = "200 0 0 0 0 0 0 0\n100 0 0 0 0 0 0 0\n";
  EXPECT_THROW(backwards.Feed(back.data(), back.size(), 0), devices::phantom::JointStreamError);
}

// Found by tests/fuzz/device_streams_fuzz: the 4096-byte line limit held only for a line still
// unfinished at the end of a read, so a long line was refused or taken depending on how the
// kernel cut the stream. Now it is refused however it arrives, naming its line.
TEST(JointStream, ALineOverTheLimitIsRefusedWholeOrInPieces) {
  for (const std::string& long_line :
       {"#" + std::string(5000, 'x'), "100" + std::string(5000, ' ') + "0 0 0 0 0 0 0"}) {
    const std::string text = "50 0 0 0 0 0 0 0\n" + long_line + "\n200 0 0 0 0 0 0 0\n";
    for (std::size_t piece : {text.size(), std::size_t{7}}) {
      devices::phantom::JointStreamParser parser("test");
      std::size_t samples = 0;
      try {
        for (std::size_t at = 0; at < text.size(); at += piece) {
          samples += parser.Feed(text.data() + at, std::min(piece, text.size() - at), 0).size();
        }
        ADD_FAILURE() << "a " << long_line.size() << "-byte line taken, fed in pieces of " << piece;
      } catch (const devices::phantom::JointStreamError& e) {
        EXPECT_NE(std::string(e.what()).find("test line 2: longer than 4096 bytes"),
                  std::string::npos)
            << e.what();
      }
      EXPECT_LE(samples, 1u);
    }
  }
}

}  // namespace
}  // namespace colocate
