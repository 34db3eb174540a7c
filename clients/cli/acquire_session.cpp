#include "clients/cli/acquire_session.hpp"

#include <algorithm>
#include <iostream>

#include "clients/cli/service_options.hpp"
#include "clients/lib/status_names.hpp"
#include "storage/names.hpp"

namespace colocate::cli {

client::RecordSession AcquireSession(const Args& args, storage::MeasurementKind kind,
                                     const std::string& default_device) {
  client::RecordSession session;
  session.session = args.Required("session");
  session.kind = kind;
  session.workbench = WorkbenchFrom(args);
  session.device = args.Get("device", default_device);
  session.user = args.Get("user", "");
  session.application = args.Get("app", "");
  session.client = "colocate-acquire";
  return session;
}

client::RecorderOptions AcquireRecorderOptions(std::chrono::milliseconds timeout) {
  client::RecorderOptions options;
  options.batch_size = 1;
  options.server_timeout = timeout;
  options.ack_timeout = std::min(timeout, std::chrono::milliseconds(5000));
  return options;
}

std::chrono::milliseconds DeviceSilenceFrom(const Args& args) {
  const double device_timeout_s = args.Number("device-timeout-s", 3.0);
  if (!(device_timeout_s > 0)) throw UsageError("--device-timeout-s must be positive");
  return std::chrono::milliseconds(static_cast<long>(device_timeout_s * 1000));
}

void EmitSolved(Events& events, const std::string& solve_kind, const client::SolveOutcome& outcome,
                std::int64_t samples) {
  nlohmann::json metrics = nlohmann::json::object();
  for (const auto& [name, value] : outcome.metrics) metrics[name] = value;
  events.Emit("solved",
              {{"status", client::StatusName(outcome.status)},
               {"message", outcome.message},
               {"result_id", outcome.result_id},
               {"lifecycle", client::LifecycleName(outcome.lifecycle)},
               {"lifecycle_reason", outcome.lifecycle_reason},
               {"metrics", metrics},
               {"samples", samples}},
              solve_kind + ": " + outcome.ToString());
}

void EmitStopped(Events& events, const std::string& stop_error, bool enough,
                 const std::string& short_reason, const client::RecordSession& session,
                 std::int64_t samples) {
  if (stop_error.empty() && enough) return;
  const std::string why = !stop_error.empty() ? stop_error : short_reason;
  events.Emit("device-error",
              {{"message", why}, {"durable_samples", samples}, {"session", session.session}},
              "stopped: " + why);
  std::cerr << "colocate acquire: " << why << "; " << samples
            << " sample(s) are durable in session '" << session.session
            << "': run the same command again to resume\n";
}

void EmitUnsolvedEnd(Events& events, const std::string& solve_kind,
                     const client::RecordSession& session, std::int64_t samples) {
  events.Emit("end", {{"samples", samples}, {"session", session.session}},
              std::to_string(samples) + " sample(s) durable in session '" + session.session +
                  "'; solve with `colocate solve --kind " + solve_kind + " --session " +
                  session.session + "`");
}

int AcquireExitCode(const client::SolveOutcome& outcome) {
  if (!outcome.ok()) {
    std::cerr << "colocate acquire: the server refused the solve ("
              << client::StatusName(outcome.status) << "): " << outcome.message << "\n";
    return 1;
  }
  if (outcome.lifecycle != LIFECYCLE_ACTIVE) {
    std::cerr << "colocate acquire: result " << outcome.result_id
              << " was kept as a candidate: " << outcome.lifecycle_reason << "\n";
    return 3;
  }
  return 0;
}

}  // namespace colocate::cli
