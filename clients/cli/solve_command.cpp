// `colocate solve`: asks the Colocate server to solve a calibration from recorded sessions and
// prints its reply.
#include <iostream>
#include <nlohmann/json.hpp>

#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/lib/solve_client.hpp"
#include "clients/lib/status_names.hpp"
#include "idl/cli/args.hpp"
#include "storage/names.hpp"

namespace colocate::cli {
namespace {

const char* kUsage =
    "colocate solve --kind phantom|tracker|pivot|touch|view|world|screen|projector --session NAME\n"
    "       [--session NAME2 ...] [--user U] [--app A] [--model MODEL.json] [--mode offsets|full]\n"
    "       [--json] [--domain N] [--timeout-s T] [--profiles FILE]";

const char* kDescription =
    "Asks the server to solve a calibration from recorded sessions and prints its reply:\n"
    "the metrics (units in their names), warnings, the stored result's id and whether it was\n"
    "activated (its validation passed the thresholds of its kind) or kept as a candidate, and\n"
    "why. Scope: neither --user nor --app -> the device's default; --user -> the user's\n"
    "result in every application; --app -> the application's; both -> the most specific.\n"
    "Exit codes: 0 stored and active; 3 stored only as a candidate (the reason is printed);\n"
    "1 the server refused the solve (its message is printed), or with --require-active a\n"
    "candidate; 2 a usage error.";

nlohmann::json OutcomeToJson(const client::SolveOutcome& o) {
  nlohmann::json metrics = nlohmann::json::object();
  for (const auto& [name, value] : o.metrics) metrics[name] = value;
  nlohmann::json estimate = nullptr;
  if (!o.estimate_json.empty()) {
    estimate = nlohmann::json::parse(o.estimate_json, nullptr, /*allow_exceptions=*/false);
    if (estimate.is_discarded()) estimate = o.estimate_json;  // keep what the server sent
  }
  return {{"status", client::StatusName(o.status)},
          {"message", o.message},
          {"result_id", o.result_id},
          {"lifecycle", client::LifecycleName(o.lifecycle)},
          {"lifecycle_reason", o.lifecycle_reason},
          {"metrics", metrics},
          {"warnings", o.warnings},
          {"estimate", estimate},
          {"solve_duration_us", o.solve_duration_us}};
}

}  // namespace

int RunSolveCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"kind", "KIND", "phantom, tracker, pivot, touch, view, world, screen or projector"},
      {"session", "NAME", "a recorded session to solve from (repeat for several, up to 32)", true},
      {"user", "U", "the user the result is for"},
      {"app", "A", "the application the result is for"},
      {"model", "MODEL.json", "phantom: the kinematic model to start from (default: the server's)"},
      {"mode", "offsets|full", "phantom: which table entries to estimate (default full)"},
      {"options", "OPTIONS.json", "solver options overriding the server's defaults"},
      {"requested-by", "NAME", "who asks, for the history (default: this client's id)"},
      {"require-active", "", "exit 1 (not 3) when the result is kept as a candidate"},
      {"json", "", "print the reply as JSON"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args, kUsage, kDescription, specs)) return 0;
  RequireNoPositional(args);
  client::SolveSpec spec;
  try {
    spec.kind = storage::ParseResultKind(args.Required("kind"), "--kind");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  spec.sessions = args.All("session");
  if (spec.sessions.empty()) throw UsageError("--session is required");
  spec.workbench = WorkbenchFrom(args);
  spec.user = args.Get("user", "");
  spec.application = args.Get("app", "");
  const std::string mode = args.Get("mode", "full");
  if (mode != "offsets" && mode != "full") {
    throw UsageError("--mode must be offsets or full, got '" + mode + "'");
  }
  if ((args.Has("mode") || args.Has("model")) && spec.kind != storage::ResultKind::kPhantom) {
    throw UsageError("--mode and --model apply to --kind phantom only");
  }
  spec.mode = mode == "offsets" ? CALIBRATION_MODE_OFFSETS : CALIBRATION_MODE_FULL;
  if (args.Has("model")) spec.model_json = io::ReadWholeFile(args.Required("model"));
  if (args.Has("options")) spec.options_json = io::ReadWholeFile(args.Required("options"));
  spec.requested_by = args.Get("requested-by", "");

  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "solve"));
  client::SolveClient solver(connection);
  const client::SolveOutcome outcome = solver.Solve(spec, timeout);
  if (args.Has("json")) {
    std::cout << OutcomeToJson(outcome).dump(2) << "\n";
  } else if (outcome.ok()) {
    std::cout << storage::ToString(spec.kind) << ": " << outcome.ToString();
  }
  if (!outcome.ok()) {
    std::cerr << "colocate solve: the server refused the solve ("
              << client::StatusName(outcome.status) << "): " << outcome.message << "\n";
    return 1;
  }
  if (outcome.lifecycle != LIFECYCLE_ACTIVE) {
    std::cerr << "colocate solve: result " << outcome.result_id
              << " was kept as a candidate: " << outcome.lifecycle_reason << "\n";
    return args.Has("require-active") ? 1 : 3;
  }
  return 0;
}

}  // namespace colocate::cli
