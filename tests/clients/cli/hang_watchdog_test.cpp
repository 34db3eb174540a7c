// The watchdog every CLI and end-to-end test is armed with: a hang prints the stacks of the test
// process and of the processes it started, then aborts, instead of waiting for ctest's limit.
#include "tests/clients/cli/hang_watchdog.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

namespace colocate::testing {
namespace {

[[noreturn]] __attribute__((noinline)) void StuckWithAChild() {
  // A child process that outlives the limit, as a hung `colocate` client would.
  // It keeps none of this process's descriptors, its standard ones included: the death test's
  // status pipe or ctest's output pipe held open would keep the test waiting 60 s for it.
  if (::fork() == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    for (int fd = 0; fd < 3; ++fd) ::dup2(null, fd);
    for (int fd = 3; fd < 1024; ++fd) ::close(fd);
    ::execlp("sleep", "sleep", "60", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (;;) std::this_thread::sleep_for(std::chrono::seconds(10));
}

TEST(HangWatchdogDeathTest, AHungTestPrintsTheStacksOfItsProcessAndItsChildrenAndAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        HangWatchdog watchdog("Suite.Hung", std::chrono::seconds(2));
        StuckWithAChild();
      },
      "HANG: Suite.Hung has run 2 s(.|\n)*==== process [0-9]+: [^\n]*hang_watchdog_test"
      "(.|\n)*[Tt]hread(.|\n)*==== process [0-9]+: sleep 60");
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
