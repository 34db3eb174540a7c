#pragma once

// Runs `colocate` as a user does, as a real process in a fresh directory of its own.
// COLOCATE_BINARY is the path of the built command (set by CMake).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "tests/clients/cli/hang_watchdog.hpp"

namespace colocate::testing {

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The process id too: two test runs on one machine (a developer's and CI's) must not share
    // a directory that one of them removes.
    dir_ = std::string(::testing::TempDir()) + "colocate_cli_" + info->test_suite_name() + "_" +
           info->name() + "_" + std::to_string(::getpid());
    for (char& c : dir_) {  // parameterised test names contain '/'
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '_' || c == '.')) {
        c = '_';
      }
    }
    watchdog_ = std::make_unique<HangWatchdog>(
        std::string(info->test_suite_name()) + "." + info->name(), HangLimit(), dir_);
    ASSERT_EQ(std::system(("rm -rf '" + dir_ + "' && mkdir -p '" + dir_ + "'").c_str()), 0);
  }
  // A passing test's directory is removed; a failing one's is kept to look at.
  void TearDown() override {
    if (!HasFailure()) std::system(("rm -rf '" + dir_ + "'").c_str());
    watchdog_.reset();
  }
  // Runs `colocate <arguments>` in the test directory; returns the exit code, stdout and
  // stderr together in *out; or, with `err` given, stdout alone in *out and stderr in *err (what
  // a script parsing --json output reads: Fast DDS's own log lines go to stderr).
  int Run(const std::string& arguments, std::string* out = nullptr,
          std::string* err = nullptr) const {
    const std::string stderr_path = dir_ + "/.colocate-stderr";
    const std::string command = "cd '" + dir_ + "' && '" COLOCATE_BINARY "' " + arguments +
                                (err != nullptr ? " 2>'" + stderr_path + "'" : " 2>&1") +
                                " </dev/null";
    FILE* pipe = popen(command.c_str(), "r");
    std::string text;
    char buffer[4096];
    while (pipe != nullptr && std::fgets(buffer, sizeof buffer, pipe) != nullptr) text += buffer;
    const int status = pipe != nullptr ? pclose(pipe) : -1;
    if (out != nullptr) *out = text;
    if (err != nullptr) {
      *err = Read(".colocate-stderr");
      std::remove(stderr_path.c_str());
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  bool Exists(const std::string& name) const {
    struct stat st;
    return stat(Path(name).c_str(), &st) == 0;
  }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name)) << text;
  }
  std::string Read(const std::string& name) const {
    std::ifstream in(Path(name));
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::string dir_;
  std::unique_ptr<HangWatchdog> watchdog_;  // armed from SetUp to the end of TearDown
};

}  // namespace colocate::testing
