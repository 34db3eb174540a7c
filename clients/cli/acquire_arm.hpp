#pragma once

// `colocate acquire` for the kinds driven by the PHANToM's joint stream alone (no tracker):
// phantom-grid, screen and world. The same procedure as the tracker-driven kinds (stillness
// judged on the device's own stream, a sample on stillness with --auto or on the stylus button /
// Enter otherwise, refused while moving, each sample durable before the next, resumable, --json
// events, solved at the end with solve's exit codes), with the arm's stillness as the trigger.
#include <string>
#include <vector>

#include "idl/cli/args.hpp"
#include "storage/names.hpp"

namespace colocate::cli {

// True for the kinds RunArmAcquire takes.
bool IsArmKind(storage::MeasurementKind kind);
// The options only these kinds take (appended to acquire's own).
std::vector<OptionSpec> ArmAcquireOptions();
// `specs` with ArmAcquireOptions() appended.
inline std::vector<OptionSpec> WithArmAcquireOptions(std::vector<OptionSpec> specs) {
  for (auto& o : ArmAcquireOptions()) specs.push_back(std::move(o));
  return specs;
}
// The part of acquire's --help that describes these kinds (the phantom-grid defaults from
// GridStageOptions, i.e. the activation gate's limits).
std::string ArmAcquireDescription();
// Runs the acquisition; returns the exit code (0 active, 3 candidate, 1 error). Throws
// UsageError (exit 2) for bad options, before anything connects.
int RunArmAcquire(const Args& args, storage::MeasurementKind kind);

}  // namespace colocate::cli
