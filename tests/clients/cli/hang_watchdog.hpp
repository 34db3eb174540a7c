#pragma once

// A test that hangs shows where: ctest's --timeout kills a hung test binary and says only
// "Timeout", which told us nothing of the one acquire test that hung once in CI (600 s, never
// seen again in 40 runs here). HangWatchdog, armed for one test, waits `limit` and then prints
// every thread's stack of this process and of each process below it (the `colocate` client and
// server processes the test started), the tail of each of the test's scratch files, kills those
// processes and aborts, well before ctest's limit.
//
// Stacks come from gdb where it is installed (deploy/install-deps.sh installs it), else from
// what /proc shows (each thread's wait channel and kernel stack). The limit is
// COLOCATE_TEST_HANG_S seconds (default 300: the slowest test here takes ~80 s).
#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace colocate::testing {

// The limit from COLOCATE_TEST_HANG_S (a positive number of seconds), else 300 s.
inline std::chrono::seconds HangLimit() {
  if (const char* text = std::getenv("COLOCATE_TEST_HANG_S")) {
    const long seconds = std::strtol(text, nullptr, 10);
    if (seconds > 0) return std::chrono::seconds(seconds);
  }
  return std::chrono::seconds(300);
}

// The processes whose parent is `pid`, and theirs, depth first.
inline std::vector<int> DescendantsOf(int pid) {
  std::vector<int> out;
  DIR* proc = ::opendir("/proc");
  if (proc == nullptr) return out;
  std::vector<int> children;
  while (const dirent* entry = ::readdir(proc)) {
    const int child = std::atoi(entry->d_name);
    if (child <= 0) continue;
    std::ifstream stat("/proc/" + std::to_string(child) + "/stat");
    std::string line;
    std::getline(stat, line);
    // Fields after the parenthesised command name: state, then the parent's pid.
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 1));
    char state = 0;
    int parent = 0;
    rest >> state >> parent;
    if (parent == pid) children.push_back(child);
  }
  ::closedir(proc);
  for (int child : children) {
    out.push_back(child);
    for (int grandchild : DescendantsOf(child)) out.push_back(grandchild);
  }
  return out;
}

inline std::string ReadProcFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  for (char& c : s) {
    if (c == '\0') c = ' ';
  }
  return s;
}

// Prints the stacks of process `pid` to stderr: gdb's if it runs, else /proc's.
inline void PrintStacks(int pid) {
  std::fprintf(stderr, "==== process %d: %s\n", pid,
               ReadProcFile("/proc/" + std::to_string(pid) + "/cmdline").c_str());
  std::fflush(stderr);
  // gdb's own exit status decides (no pipe after it): a failed attach falls back to /proc.
  const std::string gdb =
      "gdb -p " + std::to_string(pid) + " -batch -nx -ex 'thread apply all bt' 1>&2";
  if (std::system("command -v gdb >/dev/null 2>&1") == 0 && std::system(gdb.c_str()) == 0) return;
  const std::string tasks = "/proc/" + std::to_string(pid) + "/task";
  DIR* dir = ::opendir(tasks.c_str());
  if (dir == nullptr) return;
  while (const dirent* entry = ::readdir(dir)) {
    if (entry->d_name[0] == '.') continue;
    const std::string task = tasks + "/" + entry->d_name;
    std::fprintf(stderr, "-- thread %s (%s) waiting in %s\n%s", entry->d_name,
                 ReadProcFile(task + "/comm").c_str(), ReadProcFile(task + "/wchan").c_str(),
                 ReadProcFile(task + "/stack").c_str());
  }
  ::closedir(dir);
}

// Prints the last `max_bytes` of each regular file in `dir` and in its subdirectories (one level
// down), named by path: a hung client's progress lines say which step it was on.
inline void PrintTails(const std::string& dir, std::size_t max_bytes = 1500) {
  std::error_code error;
  std::vector<std::string> files;  // sorted: the same order every time
  for (auto it = std::filesystem::recursive_directory_iterator(dir, error);
       !error && it != std::filesystem::recursive_directory_iterator(); it.increment(error)) {
    if (it.depth() >= 1 && it->is_directory(error)) it.disable_recursion_pending();
    const std::string name = it->path().filename().string();
    const std::string ext = it->path().extension().string();
    if (!it->is_regular_file(error) ||
        (ext != ".txt" && ext != ".log" && ext != ".json" && name != ".colocate-stderr")) {
      continue;
    }
    files.push_back(it->path().string());
  }
  std::sort(files.begin(), files.end());
  for (const std::string& file : files) {
    const std::string text = ReadProcFile(file);
    const std::size_t from = text.size() > max_bytes ? text.size() - max_bytes : 0;
    std::fprintf(stderr, "---- the last %zu of %zu bytes of %s\n%s\n", text.size() - from,
                 text.size(), file.c_str(), text.c_str() + from);
  }
}

// Armed on construction, disarmed on destruction; see the top of this file. On a hang it also
// prints the tails of the test's scratch files (`scratch_dir`, if given) and kills the processes
// it started (SIGKILL, deepest first) before aborting: a hung client left running would hold the
// machine's two cores through the rest of the suite.
class HangWatchdog {
 public:
  HangWatchdog(std::string test_name, std::chrono::seconds limit, std::string scratch_dir = "")
      : thread_([this, test_name = std::move(test_name), limit,
                 scratch_dir = std::move(scratch_dir)] {
          std::unique_lock<std::mutex> lock(mutex_);
          if (done_cv_.wait_for(lock, limit, [this] { return done_; })) return;
          std::fprintf(stderr, "\nHANG: %s has run %lld s (COLOCATE_TEST_HANG_S); stacks follow\n",
                       test_name.c_str(), static_cast<long long>(limit.count()));
          const int self = static_cast<int>(::getpid());
          const std::vector<int> below = DescendantsOf(self);
          PrintStacks(self);
          for (int pid : below) PrintStacks(pid);
          if (!scratch_dir.empty()) PrintTails(scratch_dir);
          // Only processes still below this one after the (slow) stack dumps: a pid reaped in
          // the meantime may have been reused by a process that is none of ours.
          const std::vector<int> still_below = DescendantsOf(self);
          for (auto pid = below.rbegin(); pid != below.rend(); ++pid) {
            if (std::find(still_below.begin(), still_below.end(), *pid) != still_below.end()) {
              ::kill(*pid, SIGKILL);
            }
          }
          std::fflush(stderr);
          std::abort();
        }) {}
  ~HangWatchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }
  HangWatchdog(const HangWatchdog&) = delete;
  HangWatchdog& operator=(const HangWatchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;  // last: it starts once the members it reads exist
};

}  // namespace colocate::testing
