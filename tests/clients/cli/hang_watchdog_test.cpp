// The watchdog every CLI and end-to-end test is armed with: a hang prints the stacks of the test
// process and of the processes it started, then aborts, instead of waiting for ctest's limit.
#include "tests/clients/cli/hang_watchdog.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace colocate::testing {
namespace {

[[noreturn]] __attribute__((noinline)) void StuckWithAChild() {
  // A child process that outlives the limit, as a hung `colocate` client would.
  // It keeps none of this process's descriptors, its standard ones included: the death test's
  // status pipe or ctest's output pipe held open would keep the test waiting 60 s for it.
  const pid_t child = ::fork();
  if (child == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    for (int fd = 0; fd < 3; ++fd) ::dup2(null, fd);
    for (int fd = 3; fd < 1024; ++fd) ::close(fd);
    ::execlp("sleep", "sleep", "60", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  if (const char* pid_file = std::getenv("HANG_TEST_CHILD_PID_FILE")) {
    std::ofstream(pid_file) << child << "\n";
  }
  for (;;) std::this_thread::sleep_for(std::chrono::seconds(10));
}

// Whether process `pid` is gone (or a zombie nobody reaped: killed, not running).
bool Gone(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  std::getline(stat, text);
  const std::size_t paren = text.rfind(')');
  return !stat || paren == std::string::npos || text.substr(paren + 2, 1) == "Z";
}

TEST(HangWatchdogDeathTest, AHungTestPrintsTheStacksOfItsProcessAndItsChildrenAndAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  // The death test's process runs this body again from the start: it must find the parent's
  // directory, not make its own.
  if (std::getenv("HANG_TEST_DIR") == nullptr) {
    const std::string made =
        std::string(::testing::TempDir()) + "hang_watchdog_" + std::to_string(::getpid());
    ::setenv("HANG_TEST_DIR", made.c_str(), 1);
  }
  const std::string dir = std::getenv("HANG_TEST_DIR");
  std::filesystem::create_directories(dir + "/s");
  {
    std::ofstream progress(dir + "/progress.txt");
    for (int line = 1; line <= 400; ++line) progress << "progress line " << line << "\n";
    std::ofstream(dir + "/s/acquire-link.log") << "sample 1205 durable\n";
  }
  const std::string pid_file = dir + "/child.pid";
  ::setenv("HANG_TEST_CHILD_PID_FILE", pid_file.c_str(), 1);
  EXPECT_DEATH(
      {
        HangWatchdog watchdog("Suite.Hung", std::chrono::seconds(2), dir);
        StuckWithAChild();
      },
      "HANG: Suite.Hung has run 2 s(.|\n)*==== process [0-9]+: [^\n]*hang_watchdog_test"
      "(.|\n)*[Tt]hread(.|\n)*==== process [0-9]+: sleep 60"
      "(.|\n)*---- the last [0-9]+ of [0-9]+ bytes of [^\n]*progress.txt\n"
      "(.|\n)*progress line 400\n"
      "(.|\n)*---- the last 20 of 20 bytes of [^\n]*s/acquire-link.log\nsample 1205 durable");
  ::unsetenv("HANG_TEST_CHILD_PID_FILE");
  ::unsetenv("HANG_TEST_DIR");
  // The child it started was killed with it, not left to run on.
  pid_t child = 0;
  std::ifstream(pid_file) >> child;
  ASSERT_GT(child, 0) << pid_file;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!Gone(child) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(Gone(child)) << "the hung test's child " << child << " still runs";
  std::filesystem::remove_all(dir);
}

TEST(HangWatchdogDeathTest, WithoutGdbTheWaitChannelOfEachThreadIsPrinted) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        HangWatchdog watchdog("Suite.NoGdb", std::chrono::seconds(1));
        ::setenv("PATH", "/nonexistent", 1);  // no gdb to be found
        for (;;) std::this_thread::sleep_for(std::chrono::seconds(10));
      },
      "HANG: Suite.NoGdb(.|\n)*==== process [0-9]+: [^\n]*hang_watchdog_test(.|\n)*-- thread "
      "[0-9]+ \\(hang_watchdog_t");
}

TEST(HangWatchdogTest, ATestThatEndsInTimeDisarmsIt) {
  const auto start = std::chrono::steady_clock::now();
  { HangWatchdog watchdog("Suite.Quick", std::chrono::seconds(60)); }
  // Destruction returned without waiting for the limit (and the process is alive to say so).
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
}

TEST(HangWatchdogTest, TheLimitComesFromTheEnvironmentOrIs300Seconds) {
  ::unsetenv("COLOCATE_TEST_HANG_S");
  EXPECT_EQ(HangLimit().count(), 300);
  ::setenv("COLOCATE_TEST_HANG_S", "42", 1);
  EXPECT_EQ(HangLimit().count(), 42);
  ::setenv("COLOCATE_TEST_HANG_S", "nonsense", 1);
  EXPECT_EQ(HangLimit().count(), 300);
  ::unsetenv("COLOCATE_TEST_HANG_S");
}

}  // namespace
}  // namespace colocate::testing
