// `colocate report` (the HTML calibration report) and `colocate result get` (one stored result
// in its file form), from the database file or over DDS from a running server.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/cli/stored_results.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/report/report.hpp"
#include "idl/cli/args.hpp"
#include "storage/names.hpp"

namespace colocate::cli {
namespace {

const char* kReportUsage =
    "colocate report --out REPORT.html [--db FILE] [--user U] [--app A] [--result ID]\n"
    "       [--limit N] [--json] [--domain N] [--timeout-s T] [--profiles FILE]";

const char* kResultUsage =
    "colocate result get ID [--out FILE] [--json] [--db FILE] [--domain N] [--timeout-s T]\n"
    "       [--profiles FILE]";

// --db reads the file; the DDS options then have nothing to say.
void RefuseServiceOptionsWithDb(const Args& args) {
  if (!args.Has("db")) return;
  for (const char* name : {"domain", "profiles", "partition", "workbench", "timeout-s"}) {
    if (args.Has(name)) {
      throw UsageError(std::string("--") + name +
                       " applies to a running server; with --db the file is read directly");
    }
  }
}

std::optional<std::string> CheckedName(const Args& args, const char* option) {
  std::optional<std::string> value = args.Optional(option);
  if (value) {
    try {
      storage::ValidateName(*value, std::string("--") + option);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  return value;
}

std::int64_t NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int RunReportCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"out", "FILE", "the HTML file to write (required)"},
      {"db", "FILE", "read this database file instead of asking a running server"},
      {"user", "U", "this user's results (device results always apply)"},
      {"app", "A", "this application's results"},
      {"result", "ID", "this result's stage alone, with its slot's history"},
      {"limit", "N", "at most the N newest results, 1..100000 (default 1000)"},
      {"json", "", "print what was drawn (sections, figure ids, omissions) as JSON"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, kReportUsage,
          "Writes one self-contained HTML file (inline SVG, no scripts, no network; readable\n"
          "offline and printable) that shows the calibration as plots with their numbers:\n"
          "the chain and each stage's error, the projector's distortion, the PHANToM's\n"
          "Figure 7 (held-out deviations: nominal, offsets, full), its observability and\n"
          "table, the tracker table's distortion, residual and coverage slices, hotspots,\n"
          "eyes, Figures 5 and 6 of section 5 for each user's measured uncertainty, and\n"
          "every stage's history with its active periods and who changed it.\n"
          "Reads the database with --db, else asks the running server over DDS.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  RefuseServiceOptionsWithDb(args);
  const std::string out_path = args.Required("out");
  report::ReportInput input;
  input.user = CheckedName(args, "user");
  input.application = CheckedName(args, "app");
  if (args.Has("result")) input.result_id = ParseResultId(args.Required("result"), "--result");
  const long limit = args.Integer("limit", 1000);
  if (limit < 1 || limit > 100000) throw UsageError("--limit must be 1..100000");
  StoredResults stored;
  if (args.Has("db")) {
    const std::string db = args.Required("db");
    stored = ReadStoredResultsFromDb(db, static_cast<int>(limit));
    input.source = "database " + db;
  } else {
    client::Connection connection(ConnectionOptionsFrom(args, "report"));
    client::AdminClient admin(connection, "", WorkbenchFrom(args));
    stored = FetchStoredResults(admin, TimeoutFrom(args), static_cast<int>(limit));
    input.source = "the server on DDS domain " + std::to_string(connection.domain_id());
    input.workbench = WorkbenchFrom(args);
  }
  input.results = std::move(stored.results);
  input.audit = std::move(stored.audit);
  input.generated_us = NowUs();
  for (const auto& [option, value] :
       {std::pair{"--user", input.user}, std::pair{"--app", input.application}}) {
    if (!value) continue;
    std::set<std::string> known;
    bool found = false;
    for (const auto& r : input.results) {
      const std::string& name = option == std::string("--user") ? r.slot.user : r.slot.application;
      if (!name.empty()) known.insert(name);
      found = found || name == *value;
    }
    if (!found) {
      std::string names;
      for (const auto& n : known) names += (names.empty() ? "" : ", ") + n;
      std::cerr << "colocate report: " << option << ": no result names '" << *value << "'"
                << (names.empty() ? std::string() : " (results name: " + names + ")") << "\n";
      return 1;
    }
  }
  report::ReportSummary summary;
  std::string html;
  try {
    html = report::RenderHtml(input, &summary);
  } catch (const std::invalid_argument& e) {
    std::cerr << "colocate report: " << e.what() << "\n";
    return 1;
  }
  io::WriteFileAtomically(out_path, html);
  if (args.Has("json")) {
    std::cout << nlohmann::json{{"out", out_path},
                                {"source", input.source},
                                {"results", input.results.size()},
                                {"bytes", html.size()},
                                {"sections", summary.sections},
                                {"figures", summary.figures},
                                {"omitted", summary.omitted}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "wrote " << out_path << " (" << html.size() / 1024
              << " KiB): " << summary.sections.size() << " sections, " << summary.figures.size()
              << " figures, from " << input.source << " (" << input.results.size() << " results)\n";
    for (const auto& o : summary.omitted) std::cout << "  not shown: " << o << "\n";
  }
  return 0;
}

int RunResultCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"out", "FILE",
       "write the result's estimate in its file form (MODEL.json, TRACKER.json, ...)"},
      {"json", "", "print the whole stored result (as `db export` writes it) as JSON"},
      {"db", "FILE", "read this database file instead of asking a running server"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, kResultUsage,
          "Shows one stored result: its slot, lifecycle and why, where it came from, its\n"
          "figures and every change made to it. --out writes its estimate in the file form\n"
          "the offline commands read (a PHANToM result is a MODEL.json, a tracker result a\n"
          "TRACKER.json, ...). Exit code 1 when there is no such result.",
          specs)) {
    return 0;
  }
  const std::vector<std::string>& positional = args.positional();
  if (positional.empty() || positional.front() != "get") {
    throw UsageError(positional.empty()
                         ? "expected a subcommand: get"
                         : "unknown subcommand '" + positional.front() + "' (expected: get)");
  }
  if (positional.size() != 2) {
    throw UsageError(positional.size() < 2
                         ? "result get: expected a result id"
                         : "result get: unexpected argument '" + positional[2] + "'");
  }
  RefuseServiceOptionsWithDb(args);
  const std::int64_t id = ParseResultId(positional[1], "the result id");
  std::optional<wire::FullResult> found;
  if (args.Has("db")) {
    found = ReadResultFromDb(args.Required("db"), id);
  } else {
    client::Connection connection(ConnectionOptionsFrom(args, "result"));
    client::AdminClient admin(connection, "", WorkbenchFrom(args));
    client::ResultGetOutcome got = admin.GetResult(id, TimeoutFrom(args));
    if (got.ok()) {
      found = std::move(got.result);
    } else if (got.status != STATUS_NOT_FOUND) {
      std::cerr << "colocate result: the server refused: " << got.message << "\n";
      return 1;
    }
  }
  if (!found) {
    std::cerr << "colocate result: no result " << id << "\n";
    return 1;
  }
  const storage::ResultRecord& r = found->record;
  if (args.Has("out")) {
    const std::string out = args.Required("out");
    io::WriteFileAtomically(out, r.estimate.dump(2) + "\n");
    std::cerr << "wrote " << out << ": the estimate of " << storage::ToString(r.slot.kind)
              << " result " << r.id << " (" << storage::ToString(r.status) << ")\n";
  }
  if (args.Has("json")) {
    std::cout << StoredResultToJson(*found).dump(2) << "\n";
  } else if (!args.Has("out")) {
    std::cout << StoredResultText(*found);
  }
  return 0;
}

}  // namespace colocate::cli
