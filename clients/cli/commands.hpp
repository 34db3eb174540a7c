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

// `colocate tracker calibrate|correct|simulate` (tracker_command.cpp).
int RunTrackerCommand(const std::vector<std::string>& args);

// `colocate demo` (demo_command.cpp): the end-to-end demo on a fresh SQLite file.
int RunDemoCommand(const std::vector<std::string>& args);

// `colocate phantom calibrate|predict|simulate` (phantom_command.cpp).
int RunPhantomCommand(const std::vector<std::string>& args);

// `colocate hotspot pivot|touch|simulate` (hotspot_command.cpp).
int RunHotspotCommand(const std::vector<std::string>& args);

// `colocate view eye|head|simulate|distortion-map` (view_command.cpp).
int RunViewCommand(const std::vector<std::string>& args);

// `colocate world frame` (world_command.cpp).
int RunWorldCommand(const std::vector<std::string>& args);

// `colocate screen register|linearize|simulate` (screen_command.cpp).
int RunScreenCommand(const std::vector<std::string>& args);
int RunProjectorCommand(const std::vector<std::string>& args);
// `colocate state` (state_command.cpp): the published device state.
int RunStateCommand(const std::vector<std::string>& args);

// `colocate db init|check|backup|export` (db_command.cpp).
int RunDbCommand(const std::vector<std::string>& args);

// `colocate record` (record_command.cpp): a measurement session to the server over DDS.
int RunRecordCommand(const std::vector<std::string>& args);

// `colocate acquire` (acquire_command.cpp): a stage's samples from the devices, then a solve.
int RunAcquireCommand(const std::vector<std::string>& args);

// `colocate solve` (solve_command.cpp): a solve request and its reply.
int RunSolveCommand(const std::vector<std::string>& args);

// `colocate profile get` (profile_command.cpp): a user's published profile.
int RunProfileCommand(const std::vector<std::string>& args);

// `colocate history`, `colocate activate`, `colocate rollback` (admin_command.cpp).
int RunHistoryCommand(const std::vector<std::string>& args);
// `colocate workbench simulate | evaluate` (workbench_command.cpp).
int RunWorkbenchCommand(const std::vector<std::string>& args);
// `colocate apply` (apply_command.cpp): raw readings through the published chain.
int RunApplyCommand(const std::vector<std::string>& args);
// `colocate chain` (chain_command.cpp): the stages in the paper's order, current or stale.
int RunChainCommand(const std::vector<std::string>& args);
// `colocate rederive` (chain_command.cpp): re-solves the stale results.
int RunRederiveCommand(const std::vector<std::string>& args);
// `colocate report` and `colocate result get` (report_command.cpp).
int RunReportCommand(const std::vector<std::string>& args);
int RunResultCommand(const std::vector<std::string>& args);
int RunActivateCommand(const std::vector<std::string>& args);
int RunRollbackCommand(const std::vector<std::string>& args);

}  // namespace colocate::cli
