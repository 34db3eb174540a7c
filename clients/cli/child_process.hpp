#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace colocate::cli {

// A program run by `colocate demo` (the server, an application): fork + exec with stdout read
// through a pipe and stderr appended to a log file. Nothing else of this process crosses exec
// (Fast DDS sockets are not close-on-exec). The destructor kills a child still running
// (SIGKILL), so no demo leaves a server behind.
class ChildProcess {
 public:
  // Starts argv[0] (a path) with posix_spawn: stdout a pipe to us, stderr appended to
  // stderr_log, stdin /dev/null, no other descriptor inherited. Throws std::runtime_error naming
  // the program and the OS reason when it cannot be started.
  ChildProcess(const std::vector<std::string>& argv, const std::string& stderr_log);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // The next stdout line (without '\n'); false at EOF or timeout.
  bool ReadLine(std::string* line, std::chrono::milliseconds timeout);
  // Everything left on stdout until EOF (or timeout).
  std::string ReadAll(std::chrono::milliseconds timeout);
  // Sends `signal_number` and waits; the exit code, or -1 when it died of a signal or did not
  // exit in time (then it is killed).
  int Stop(int signal_number, std::chrono::milliseconds timeout);
  int WaitExit(std::chrono::milliseconds timeout);
  pid_t pid() const { return pid_; }
  // How it ended, once waited for: "exited with code 1", "was killed by signal 11
  // (Segmentation fault)", "was still running and was stopped (SIGKILL)"; empty before.
  const std::string& exit_description() const { return exit_description_; }

 private:
  pid_t pid_ = -1;
  int stdout_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
  std::string buffer_;
  std::string exit_description_;
};

// The last `lines` lines of a text file (empty when it is empty or unreadable).
std::string LogTail(const std::string& path, std::size_t lines);

// The path of a program next to the running binary (an install prefix's bin/), else, for
// colocate-server, its path in the build tree; else the bare name (found on PATH).
std::string SiblingProgram(const std::string& name);

}  // namespace colocate::cli
