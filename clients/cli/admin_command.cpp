// `colocate history`, `colocate activate` and `colocate rollback`: administration of the stored
// calibration results over the server's admin services.
#include <ctime>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/lib/admin_client.hpp"
#include "clients/lib/status_names.hpp"
#include "idl/cli/args.hpp"
#include "storage/names.hpp"

namespace colocate::cli {
namespace {

std::string FormatUtc(std::int64_t us) {
  const std::time_t seconds = static_cast<std::time_t>(us / 1'000'000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  std::ostringstream out;
  out << std::put_time(&tm, "%Y-%m-%dT%H:%M:%SZ");
  return out.str();
}

// The upstream results a result was computed with: {"phantom": 12, ...}.
nlohmann::json InputsToJson(const ResultSummaryMsg& r) {
  nlohmann::json inputs = nlohmann::json::object();
  for (const auto& input : r.inputs())
    inputs[client::ResultKindName(input.kind())] = input.result_id();
  return inputs;
}

nlohmann::json SummaryToJson(const ResultSummaryMsg& r) {
  nlohmann::json metrics = nlohmann::json::parse(r.metrics_json(), nullptr, false);
  if (metrics.is_discarded()) metrics = r.metrics_json();
  return {{"result_id", r.result_id()},
          {"kind", client::ResultKindName(r.kind())},
          {"scope", client::ScopeName(r.scope())},
          {"workbench", r.workbench()},
          {"device", r.device()},
          {"user", r.user()},
          {"application", r.application()},
          {"eye", r.has_eye() ? nlohmann::json(client::EyeName(r.eye())) : nullptr},
          {"lifecycle", client::LifecycleName(r.lifecycle())},
          {"lifecycle_reason", r.lifecycle_reason()},
          {"lifecycle_actor", r.lifecycle_actor()},
          {"rms_mm", r.has_rms() ? nlohmann::json(r.rms_mm()) : nullptr},
          {"sample_count", r.sample_count()},
          {"source_sessions", r.source_sessions()},
          {"requested_by", r.requested_by()},
          {"created_us", r.created_us()},
          {"created_utc", FormatUtc(r.created_us())},
          {"replaced_id", r.replaced_id()},
          {"inputs", InputsToJson(r)},
          {"stale", r.stale()},
          {"metrics", metrics}};
}

void PrintHistory(const std::vector<ResultSummaryMsg>& results) {
  std::cout << std::left << std::setw(6) << "id" << std::setw(9) << "kind" << std::setw(17)
            << "scope" << std::setw(14) << "user" << std::setw(14) << "app" << std::setw(6) << "eye"
            << std::setw(10) << "status" << std::setw(10) << "rms_mm" << std::setw(8) << "samples"
            << std::setw(21) << "created (UTC)"
            << "sessions / reason / by\n";
  for (const auto& r : results) {
    std::ostringstream rms;
    if (r.has_rms()) rms << std::fixed << std::setprecision(3) << r.rms_mm();
    std::string sessions;
    for (const auto& s : r.source_sessions()) sessions += (sessions.empty() ? "" : ",") + s;
    for (const auto& input : r.inputs()) {
      sessions += std::string(" <- ") + client::ResultKindName(input.kind()) + " " +
                  std::to_string(input.result_id());
    }
    if (r.stale()) sessions += " STALE";
    std::cout << std::left << std::setw(6) << r.result_id() << std::setw(9)
              << client::ResultKindName(r.kind()) << std::setw(17) << client::ScopeName(r.scope())
              << std::setw(14) << (r.user().empty() ? "-" : r.user()) << std::setw(14)
              << (r.application().empty() ? "-" : r.application()) << std::setw(6)
              << (r.has_eye() ? client::EyeName(r.eye()) : "-") << std::setw(10)
              << client::LifecycleName(r.lifecycle()) << std::setw(10)
              << (rms.str().empty() ? "-" : rms.str()) << std::setw(8) << r.sample_count()
              << std::setw(21) << FormatUtc(r.created_us()) << sessions
              << (r.lifecycle_reason().empty() ? "" : " (" + r.lifecycle_reason() + ")")
              << (r.lifecycle_actor().empty() ? "" : " by " + r.lifecycle_actor()) << "\n";
  }
}

int Refused(const char* command, const client::AdminOutcome& o) {
  std::cerr << "colocate " << command << ": the server refused (" << client::StatusName(o.status)
            << "): " << o.message << "\n";
  return 1;
}

}  // namespace

int RunHistoryCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"user", "U", "only results of this user"},
      {"app", "A", "only results of this application"},
      {"kind", "K", "only results of this kind (phantom, tracker, pivot, touch, view, ...)"},
      {"status", "S", "only candidate, active or retired results"},
      {"device", "NAME", "only results of this device"},
      {"limit", "N", "at most N results, newest first, 1..1000 (default 100)"},
      {"before", "ID", "results older than this id (paging)"},
      {"json", "", "print the results as JSON"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args,
                       "colocate history [--user U] [--app A] [--kind K] [--json] [--domain N] "
                       "[--timeout-s T] [--profiles FILE]",
                       "Lists the stored calibration results, newest first, with their lifecycle\n"
                       "(candidate, active, retired) and why, their RMS error (mm), sample count\n"
                       "and source sessions.",
                       specs)) {
    return 0;
  }
  RequireNoPositional(args);
  client::HistoryQuery query;
  query.user = args.Get("user", "");
  query.application = args.Get("app", "");
  query.device = args.Get("device", "");
  try {
    if (args.Has("kind")) query.kind = storage::ParseResultKind(args.Required("kind"), "--kind");
    if (args.Has("status")) {
      query.lifecycle = storage::ParseResultStatus(args.Required("status"), "--status");
    }
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  const long limit = args.Integer("limit", 100);
  if (limit < 1 || limit > 1000) throw UsageError("--limit must be 1..1000");
  query.limit = static_cast<int>(limit);
  query.before_id = args.Integer("before", 0);
  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "history"));
  client::AdminClient admin(connection, "", WorkbenchFrom(args));
  const client::HistoryOutcome outcome = admin.History(query, timeout);
  if (!outcome.ok()) {
    std::cerr << "colocate history: the server refused (" << client::StatusName(outcome.status)
              << "): " << outcome.message << "\n";
    return 1;
  }
  if (args.Has("json")) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& r : outcome.results) list.push_back(SummaryToJson(r));
    std::cout << nlohmann::json{{"results", list}, {"next_before_id", outcome.next_before_id}}.dump(
                     2)
              << "\n";
  } else {
    PrintHistory(outcome.results);
    if (outcome.next_before_id != 0) {
      std::cout << "(more: --before " << outcome.next_before_id << ")\n";
    }
  }
  return 0;
}

namespace {

// An activation's or rollback's outcome for scripts: which result is active now and which one
// it replaced (null: none).
nlohmann::json OutcomeToJson(const char* action, const client::AdminOutcome& o) {
  return {{"action", action},
          {"active_result_id", o.active_result_id},
          {"previous_result_id",
           o.previous_result_id != 0 ? nlohmann::json(o.previous_result_id) : nullptr}};
}

}  // namespace

int RunActivateCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"reason", "TEXT", "why, for the audit log"},
      {"actor", "NAME", "who, for the audit log (default: this client's id)"},
      {"json", "", "print the outcome as JSON: active_result_id, previous_result_id"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args,
                       "colocate activate RESULT_ID [--reason TEXT] [--json] [--domain N] ...",
                       "Makes a stored result the active one of its slot (the previously active\n"
                       "one is retired); the server republishes the profiles it changes.",
                       specs)) {
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError("exactly one RESULT_ID is required");
  const std::int64_t id = ParseResultId(args.positional().front(), "RESULT_ID");
  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "activate"));
  client::AdminClient admin(connection, args.Get("actor", ""), WorkbenchFrom(args));
  const client::AdminOutcome o = admin.Activate(id, args.Get("reason", ""), timeout);
  if (!o.ok()) return Refused("activate", o);
  if (args.Has("json")) {
    std::cout << OutcomeToJson("activate", o).dump(2) << "\n";
    return 0;
  }
  std::cout << "result " << o.active_result_id << " is active"
            << (o.previous_result_id != 0
                    ? " (replacing result " + std::to_string(o.previous_result_id) + ")"
                    : std::string())
            << "\n";
  return 0;
}

int RunRollbackCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"kind", "K", "the slot's kind: phantom, tracker, pivot, touch, view, world, screen"},
      {"user", "U", "the slot's user (user or user+application scope)"},
      {"app", "A", "the slot's application (application or user+application scope)"},
      {"eye", "left|right", "view results: which eye (omit for the head frame)"},
      {"device", "NAME", "device scope: the device (default phantom, tracker or screen by kind)"},
      {"reason", "TEXT", "why, for the audit log"},
      {"actor", "NAME", "who, for the audit log (default: this client's id)"},
      {"json", "", "print the outcome as JSON: active_result_id, previous_result_id"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args,
                       "colocate rollback --kind K [--user U] [--app A] [--eye left|right] "
                       "[--json] [--domain N] ...",
                       "Re-activates the result that the slot's active result replaced. The slot\n"
                       "is given by kind and scope: neither --user nor --app -> the device\n"
                       "default of --workbench/--device; --user, --app or both -> that scope.",
                       specs)) {
    return 0;
  }
  RequireNoPositional(args);
  client::RollbackSpec spec;
  try {
    spec.kind = storage::ParseResultKind(args.Required("kind"), "--kind");
    if (args.Has("eye")) spec.eye = storage::ParseEye(args.Required("eye"), "--eye");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (spec.eye && spec.kind != storage::ResultKind::kView) {
    throw UsageError("--eye applies to --kind view only");
  }
  spec.user = args.Get("user", "");
  spec.application = args.Get("app", "");
  if (!spec.user.empty()) {
    spec.scope =
        spec.application.empty() ? storage::Scope::kUser : storage::Scope::kUserApplication;
  } else if (!spec.application.empty()) {
    spec.scope = storage::Scope::kApplication;
  } else {
    spec.scope = storage::Scope::kDevice;
    spec.workbench = WorkbenchFrom(args);
    const storage::ResultKind k = spec.kind;
    spec.device = args.Get("device", k == storage::ResultKind::kPhantom ? "phantom"
                                     : k == storage::ResultKind::kTracker ||
                                             k == storage::ResultKind::kPivot ||
                                             k == storage::ResultKind::kTouch
                                         ? "tracker"
                                     : k == storage::ResultKind::kProjector ? "projector"
                                                                            : "screen");
  }
  spec.reason = args.Get("reason", "");
  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "rollback"));
  client::AdminClient admin(connection, args.Get("actor", ""), WorkbenchFrom(args));
  const client::AdminOutcome o = admin.Rollback(spec, timeout);
  if (!o.ok()) return Refused("rollback", o);
  if (args.Has("json")) {
    std::cout << OutcomeToJson("rollback", o).dump(2) << "\n";
    return 0;
  }
  std::cout << "result " << o.active_result_id << " is active again"
            << (o.previous_result_id != 0
                    ? " (result " + std::to_string(o.previous_result_id) + " retired)"
                    : std::string())
            << "\n";
  return 0;
}

}  // namespace colocate::cli
