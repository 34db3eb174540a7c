// `colocate chain`: the calibration chain of a user and application in the paper's order, each
// stage with the result an application would use, the upstream results it was computed with,
// and whether it is current or stale. `colocate rederive`: re-solves the stale ones.
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/lib/admin_client.hpp"
#include "clients/lib/solve_client.hpp"
#include "clients/lib/status_names.hpp"
#include "idl/cli/args.hpp"
#include "storage/names.hpp"

namespace colocate::cli {
namespace {

// One stage of the chain: a result kind, and for views the eye (none: the head frame).
struct Stage {
  ResultKindCode kind;
  std::optional<EyeCode> eye;
  const char* name;
};

// The paper's order: the projector's linearisation first (on the screen surface, it needs
// nothing), the PHANToM (everything is expressed through it), then the screen against it, the
// tracker against it, the hotspots and the eyes in the tracker's receivers, and the
// applications' world frames last.
const Stage kStages[] = {
    {RESULT_PROJECTOR, std::nullopt, "projector"}, {RESULT_PHANTOM, std::nullopt, "phantom"},
    {RESULT_SCREEN, std::nullopt, "screen"},       {RESULT_TRACKER, std::nullopt, "tracker"},
    {RESULT_PIVOT, std::nullopt, "pivot"},         {RESULT_TOUCH, std::nullopt, "touch"},
    {RESULT_VIEW, EYE_LEFT, "view/left"},          {RESULT_VIEW, EYE_RIGHT, "view/right"},
    {RESULT_VIEW, std::nullopt, "view/head"},      {RESULT_WORLD, std::nullopt, "world"},
};

// The level of the profile's fallback chain a result serves `user` and `application` from
// (lower is more specific), or nullopt when it does not serve them at all.
std::optional<int> FallbackLevel(const ResultSummaryMsg& r, const std::string& user,
                                 const std::string& application, const std::string& workbench) {
  switch (r.scope()) {
    case SCOPE_USER_APPLICATION:
      if (!user.empty() && !application.empty() && r.user() == user &&
          r.application() == application) {
        return 0;
      }
      return std::nullopt;
    case SCOPE_USER:
      if (!user.empty() && r.user() == user) return 1;
      return std::nullopt;
    case SCOPE_APPLICATION:
      if (!application.empty() && r.application() == application) return 2;
      return std::nullopt;
    case SCOPE_DEVICE:
      if (workbench.empty() || r.workbench() == workbench) return 3;
      return std::nullopt;
  }
  return std::nullopt;
}

bool SameStage(const ResultSummaryMsg& r, const Stage& stage) {
  if (r.kind() != stage.kind) return false;
  if (stage.kind != RESULT_VIEW) return true;
  if (!stage.eye) return !r.has_eye();
  return r.has_eye() && r.eye() == *stage.eye;
}

struct StageRow {
  const Stage* stage = nullptr;
  const ResultSummaryMsg* result = nullptr;
  // "current", "stale" or "none"; for stale, which inputs are no longer active.
  std::string state = "none";
  std::vector<std::string> superseded;
};

// Every active result, paged; nullopt after printing the server's refusal.
std::optional<std::vector<ResultSummaryMsg>> ActiveResults(client::AdminClient& admin,
                                                           std::chrono::milliseconds timeout,
                                                           const char* command) {
  std::vector<ResultSummaryMsg> active;
  client::HistoryQuery query;
  query.lifecycle = storage::ResultStatus::kActive;
  query.limit = 1000;
  for (;;) {
    const client::HistoryOutcome page = admin.History(query, timeout);
    if (!page.ok()) {
      std::cerr << "colocate " << command << ": the server refused ("
                << client::StatusName(page.status) << "): " << page.message << "\n";
      return std::nullopt;
    }
    active.insert(active.end(), page.results.begin(), page.results.end());
    if (page.next_before_id == 0) return active;
    query.before_id = page.next_before_id;
  }
}

// The position of a result kind in the paper's order (upstream stages first).
int StageOrder(ResultKindCode kind) {
  int order = 0;
  for (const Stage& stage : kStages) {
    if (stage.kind == kind) return order;
    ++order;
  }
  return order;
}

std::string InputsText(const ResultSummaryMsg& r) {
  std::string text;
  for (const auto& input : r.inputs()) {
    text += (text.empty() ? "" : ", ") + std::string(client::ResultKindName(input.kind())) + " " +
            std::to_string(input.result_id());
  }
  return text.empty() ? "-" : text;
}

}  // namespace

int RunChainCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"user", "U", "the user whose chain to show (default: device results only)"},
      {"app", "A", "the application (its world frame and application-specific results)"},
      {"json", "", "print the chain as JSON"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, "colocate chain [--user U] [--app A] [--json] [--domain N] [--timeout-s T] ...",
          "Prints the calibration chain in the paper's order (phantom, screen, tracker, pivot,\n"
          "touch, view per eye and head, world): for each stage the active result an application\n"
          "of that user would use, the upstream results it was computed with (its inputs), and\n"
          "whether it is current or stale (computed with an upstream result that is no longer\n"
          "active, e.g. after a new PHANToM calibration). A result from pre-composed measurements\n"
          "has no inputs and is never stale.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string user = args.Get("user", "");
  const std::string application = args.Get("app", "");
  const std::string workbench = WorkbenchFrom(args);
  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "chain"));
  client::AdminClient admin(connection, "", WorkbenchFrom(args));

  const std::optional<std::vector<ResultSummaryMsg>> fetched =
      ActiveResults(admin, timeout, "chain");
  if (!fetched) return 1;
  const std::vector<ResultSummaryMsg>& active = *fetched;
  std::set<std::int64_t> active_ids;
  for (const auto& r : active) active_ids.insert(r.result_id());

  std::vector<StageRow> rows;
  int stale_count = 0;
  for (const Stage& stage : kStages) {
    StageRow row;
    row.stage = &stage;
    int best_level = 4;
    for (const auto& r : active) {
      if (!SameStage(r, stage)) continue;
      const std::optional<int> level = FallbackLevel(r, user, application, workbench);
      // The most specific level wins; within a level the newest (history is newest first).
      if (level && *level < best_level) {
        best_level = *level;
        row.result = &r;
      }
    }
    if (row.result != nullptr) {
      for (const auto& input : row.result->inputs()) {
        if (active_ids.count(input.result_id()) == 0) {
          row.superseded.push_back(std::string(client::ResultKindName(input.kind())) + " " +
                                   std::to_string(input.result_id()));
        }
      }
      const bool stale = row.result->stale() || !row.superseded.empty();
      row.state = stale ? "stale" : "current";
      stale_count += stale;
    }
    rows.push_back(row);
  }

  if (args.Has("json")) {
    nlohmann::json stages = nlohmann::json::array();
    for (const StageRow& row : rows) {
      nlohmann::json j = {{"stage", row.stage->name}, {"state", row.state}};
      if (row.result != nullptr) {
        nlohmann::json inputs = nlohmann::json::object();
        for (const auto& input : row.result->inputs()) {
          inputs[client::ResultKindName(input.kind())] = input.result_id();
        }
        j["result_id"] = row.result->result_id();
        j["scope"] = client::ScopeName(row.result->scope());
        j["inputs"] = inputs;
        j["superseded_inputs"] = row.superseded;
      }
      stages.push_back(j);
    }
    std::cout << nlohmann::json{{"user", user},
                                {"application", application},
                                {"stages", stages},
                                {"stale_count", stale_count}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::cout << "calibration chain" << (user.empty() ? "" : " of user '" + user + "'")
            << (application.empty() ? "" : " for application '" + application + "'") << "\n";
  std::cout << std::left << std::setw(12) << "stage" << std::setw(8) << "result" << std::setw(18)
            << "scope" << std::setw(24) << "inputs"
            << "state\n";
  for (const StageRow& row : rows) {
    std::cout << std::left << std::setw(12) << row.stage->name;
    if (row.result == nullptr) {
      std::cout << std::setw(8) << "-" << std::setw(18) << "-" << std::setw(24) << "-"
                << "not calibrated\n";
      continue;
    }
    std::cout << std::setw(8) << row.result->result_id() << std::setw(18)
              << client::ScopeName(row.result->scope()) << std::setw(24) << InputsText(*row.result)
              << row.state;
    if (!row.superseded.empty()) {
      std::string list;
      for (const auto& s : row.superseded) list += (list.empty() ? "" : ", ") + s;
      std::cout << " (computed with " << list << ", no longer active)";
    }
    std::cout << "\n";
  }
  if (stale_count > 0) {
    std::cout << stale_count
              << " stale stage(s): colocate rederive re-solves them from their sessions with the "
                 "active upstream results\n";
  }
  return 0;
}

int RunRederiveCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"kind", "K", "only stale results of this solve kind (phantom, tracker, pivot, ...)"},
      {"user", "U", "only results of this user"},
      {"app", "A", "only results of this application"},
      {"json", "", "print what was re-solved as JSON"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args,
          "colocate rederive [--kind K] [--user U] [--app A] [--json] [--domain N] "
          "[--timeout-s T] ...",
          "Re-solves every stale active result (computed with an upstream result that is no\n"
          "longer active) from its stored sessions with its stored solver options and the\n"
          "active upstream results, upstream stages first. Each new result goes through the\n"
          "normal activation: active when it passes its kind's checks (it then replaces the\n"
          "stale one), else stored as a candidate with the reason. Nothing else is re-solved.\n"
          "Exit codes: 0 every re-solved result is active (or nothing was stale), 3 some were\n"
          "stored only as candidates, 1 a re-solve was refused.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  std::optional<storage::ResultKind> kind;
  try {
    if (args.Has("kind")) kind = storage::ParseResultKind(args.Required("kind"), "--kind");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  const std::string user = args.Get("user", "");
  const std::string application = args.Get("app", "");
  const std::string workbench = WorkbenchFrom(args);
  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "rederive"));
  client::AdminClient admin(connection, "", WorkbenchFrom(args));
  client::SolveClient solver(connection);
  const std::optional<std::vector<ResultSummaryMsg>> fetched =
      ActiveResults(admin, timeout, "rederive");
  if (!fetched) return 1;

  std::vector<const ResultSummaryMsg*> stale;
  for (const auto& r : *fetched) {
    if (!r.stale()) continue;
    if (kind && storage::ToString(*kind) != std::string(client::ResultKindName(r.kind()))) continue;
    if (!user.empty() && r.user() != user) continue;
    if (!application.empty() && r.application() != application) continue;
    if (r.scope() == SCOPE_DEVICE && r.workbench() != workbench) continue;
    stale.push_back(&r);
  }
  std::stable_sort(stale.begin(), stale.end(), [](const auto* a, const auto* b) {
    return StageOrder(a->kind()) < StageOrder(b->kind());
  });

  int exit_code = 0;
  nlohmann::json report = nlohmann::json::array();
  // One solve can store several results (a view solve: both eyes and the head frame); they go
  // stale together and one re-solve replaces them all.
  std::set<std::string> solved;
  for (const ResultSummaryMsg* r : stale) {
    std::string job_key = std::string(client::ResultKindName(r->kind())) + "|" + r->user() + "|" +
                          r->application() + "|" + r->workbench();
    for (const auto& s : r->source_sessions()) job_key += "|" + s;
    if (!solved.insert(job_key).second) continue;
    client::SolveSpec spec;
    spec.kind = storage::ParseResultKind(client::ResultKindName(r->kind()), "kind");
    spec.sessions = r->source_sessions();
    spec.workbench = r->scope() == SCOPE_DEVICE ? r->workbench() : workbench;
    spec.user = r->user();
    spec.application = r->application();
    spec.options_json = r->solver_options_json() == "{}" ? "" : r->solver_options_json();
    spec.requested_by = "rederive of result " + std::to_string(r->result_id());
    const client::SolveOutcome outcome = solver.Solve(spec, timeout);
    nlohmann::json entry = {{"stale_result_id", r->result_id()},
                            {"kind", client::ResultKindName(r->kind())},
                            {"status", client::StatusName(outcome.status)},
                            {"result_id", outcome.result_id},
                            {"lifecycle", client::LifecycleName(outcome.lifecycle)},
                            {"message", outcome.ok() ? outcome.lifecycle_reason : outcome.message}};
    report.push_back(entry);
    if (!outcome.ok()) {
      std::cerr << "colocate rederive: re-solving " << client::ResultKindName(r->kind())
                << " result " << r->result_id() << " was refused ("
                << client::StatusName(outcome.status) << "): " << outcome.message << "\n";
      exit_code = 1;
      continue;
    }
    if (outcome.lifecycle != LIFECYCLE_ACTIVE && exit_code == 0) exit_code = 3;
    if (!args.Has("json")) {
      std::cout << client::ResultKindName(r->kind()) << " result " << r->result_id()
                << " (stale) re-solved: " << outcome.ToString();
    }
  }
  if (args.Has("json")) {
    std::cout << nlohmann::json{{"rederived", report}}.dump(2) << "\n";
  } else if (stale.empty()) {
    std::cout << "nothing is stale\n";
  }
  if (exit_code == 3) {
    std::cerr << "colocate rederive: some re-solved results were stored only as candidates (see "
                 "their reasons above)\n";
  }
  return exit_code;
}

}  // namespace colocate::cli
