// `colocate db init|check|backup|export`: administration of the SQLite calibration database
// (storage/README.md describes the schema, durability and profile fallback).
#include <iostream>
#include <string>
#include <vector>

#include "clients/cli/commands.hpp"
#include "clients/io/json_file.hpp"
#include "idl/cli/args.hpp"
#include "storage/export.hpp"
#include "storage/maintenance.hpp"
#include "storage/reader.hpp"
#include "storage/schema.hpp"
#include "storage/store.hpp"

namespace colocate::cli {
namespace {

const char* const kDbUsage = "colocate db init|check|backup|export [options]";
const char* const kDbDescription =
    "Administration of the calibration database (SQLite, WAL):\n"
    "  init    creates the database, or migrates an older one to the current schema\n"
    "  check   integrity, foreign keys and schema version; exit 1 on a corrupt, foreign or\n"
    "          too-new file\n"
    "  backup  consistent online copy (SQLite backup API), safe while the server writes\n"
    "  export  active profiles and result history as JSON\n"
    "Run 'colocate db <subcommand> --help' for the options of each.";

const OptionSpec kDbOption{"db", "FILE", "the database file"};

// Parses the options of one subcommand; returns false when --help was printed.
bool Parse(const std::vector<std::string>& argv, const std::vector<OptionSpec>& specs,
           const std::string& usage, const std::string& description, Args& out) {
  out = Args(argv, specs);
  if (out.help()) {
    std::cout << FormatHelp(usage, description, specs);
    return false;
  }
  if (!out.positional().empty()) {
    throw UsageError("unexpected argument '" + out.positional().front() + "'");
  }
  return true;
}

int RunInit(const std::vector<std::string>& argv) {
  Args args({}, {});
  if (!Parse(argv, {kDbOption}, "colocate db init --db FILE",
             "Creates the database FILE with the current schema (version " +
                 std::to_string(storage::LatestSchemaVersion()) +
                 "),\nor migrates an older Colocate database in place. Refuses a file of another "
                 "program\nand one newer than this program.",
             args)) {
    return 0;
  }
  const std::string path = args.Required("db");
  storage::Store store(path);
  const int before = store.opened_schema_version();
  const int latest = storage::LatestSchemaVersion();
  std::cout << path << ": schema version " << latest;
  if (before == 0) {
    std::cout << " (created)\n";
  } else if (before < latest) {
    std::cout << " (migrated from version " << before << ")\n";
  } else {
    std::cout << " (up to date)\n";
  }
  return 0;
}

int RunCheck(const std::vector<std::string>& argv) {
  Args args({}, {});
  if (!Parse(argv, {kDbOption, {"json", "", "print the report as JSON on stdout"}},
             "colocate db check --db FILE [--json]",
             "Checks FILE read-only: SQLite integrity_check and foreign_key_check, the schema\n"
             "version, and row counts. Exit 0 when healthy (an older schema is reported, not an\n"
             "error), 1 with the reason when the file is corrupt, not SQLite, another program's\n"
             "database or newer than this program.",
             args)) {
    return 0;
  }
  const std::string path = args.Required("db");
  const storage::CheckReport report = storage::CheckDatabase(path);
  if (args.Has("json")) {
    io::Json json{{"file", path},
                  {"ok", report.ok()},
                  {"schema_version", report.schema_version},
                  {"latest_schema_version", report.latest_schema_version},
                  {"needs_migration", report.needs_migration},
                  {"journal_mode", report.journal_mode},
                  {"size_bytes", report.page_size * report.page_count},
                  {"problems", report.problems},
                  {"row_counts", report.row_counts}};
    std::cout << json.dump(2) << "\n";
  } else {
    std::cout << path << ": schema version " << report.schema_version << " of "
              << report.latest_schema_version
              << (report.needs_migration ? " (run 'colocate db init' to migrate)" : "") << ", "
              << report.journal_mode << " journal, " << report.page_size * report.page_count
              << " bytes\n";
    for (const auto& [table, count] : report.row_counts) {
      std::cout << "  " << table << std::string(table.size() < 22 ? 22 - table.size() : 1, ' ')
                << count << "\n";
    }
  }
  if (report.schema_version == 0) {
    std::cerr << "colocate db check: " << path
              << " is an empty SQLite file, not yet a Colocate database (run 'colocate db init')\n";
    return 1;
  }
  if (!report.ok()) {
    std::cerr << "colocate db check: " << path << " is damaged:\n";
    for (const auto& problem : report.problems) std::cerr << "  " << problem << "\n";
    return 1;
  }
  if (!args.Has("json")) std::cout << "ok\n";
  return 0;
}

int RunBackup(const std::vector<std::string>& argv) {
  Args args({}, {});
  if (!Parse(argv, {kDbOption, {"out", "COPY", "the copy to write (replaced atomically)"}},
             "colocate db backup --db FILE --out COPY",
             "Copies the live database FILE to COPY with SQLite's online backup API: a consistent\n"
             "snapshot taken without stopping the server (WAL readers do not block the writer).\n"
             "The copy is checked, synced and renamed into place: COPY is never half written.\n"
             "COPY must be a regular file or absent: a link, directory, FIFO or device is refused.",
             args)) {
    return 0;
  }
  const std::string path = args.Required("db");
  const std::string out = args.Required("out");
  storage::BackupDatabase(path, out);
  std::cout << path << " -> " << out << "\n";
  return 0;
}

int RunExport(const std::vector<std::string>& argv) {
  Args args({}, {});
  if (!Parse(argv,
             {kDbOption,
              {"user", "U", "only this user's profiles, results and sessions"},
              {"app", "A", "only this application's profiles, results and sessions"},
              {"out", "FILE.json", "the JSON file to write"}},
             "colocate db export --db FILE [--user U] [--app A] --out FILE.json",
             "Writes the active profiles (with the fallback each entry came from), the result\n"
             "history with its audit log, and the measurement sessions as JSON, from one\n"
             "consistent snapshot. Times are given as *_us (microseconds since the Unix epoch)\n"
             "and *_utc (ISO-8601).",
             args)) {
    return 0;
  }
  const std::string path = args.Required("db");
  const std::string out = args.Required("out");
  storage::ExportFilter filter{args.Optional("user"), args.Optional("app")};
  storage::Reader reader(path);
  const io::Json json = storage::ExportJson(reader, filter);
  io::WriteJsonFile(out, json);
  std::cout << out << ": " << json["profiles"].size() << " profiles, " << json["results"].size()
            << " results, " << json["sessions"].size() << " sessions\n";
  return 0;
}

}  // namespace

int RunDbCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    (args.empty() ? std::cerr : std::cout) << "usage: " << kDbUsage << "\n\n"
                                           << kDbDescription << "\n";
    return args.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "init") return RunInit(rest);
  if (args[0] == "check") return RunCheck(rest);
  if (args[0] == "backup") return RunBackup(rest);
  if (args[0] == "export") return RunExport(rest);
  throw UsageError("unknown subcommand '" + args[0] + "' (expected init, check, backup or export)");
}

}  // namespace colocate::cli
