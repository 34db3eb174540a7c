#pragma once

#include <string>
#include <vector>

namespace colocate::cli {

// Each top-level `colocate <command>` is one function taking the arguments after the command
// name. It returns the process exit code: 0 success, 1 a failure it reported on stderr, 2 a
// usage error (thrown as UsageError and reported by main).
using CommandFunction = int (*)(const std::vector<std::string>& args);

struct Command {
  const char* name;
  CommandFunction run;
  const char* summary;
};

// `colocate db init|check|backup|export` (db_command.cpp).
int RunDbCommand(const std::vector<std::string>& args);

// `colocate tracker calibrate|correct|simulate` (tracker_command.cpp).
int RunTrackerCommand(const std::vector<std::string>& args);

}  // namespace colocate::cli
