// `colocate demo`: a simulated Visual Haptic Workbench calibrated end to end over DDS. A
// colocate-server runs on a fresh SQLite file; this process records every stage's measurements
// and asks for the solves, as a measurement client would; then separate application processes
// fetch each user's profile and an administrator query lists the history.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "clients/cli/child_process.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/cli/phantom_report.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/lib/admin_client.hpp"
#include "clients/lib/status_names.hpp"
#include "clients/sim/workbench/workbench_files.hpp"
#include "idl/cli/args.hpp"
#include "idl/dds/participant.hpp"
#include "storage/names.hpp"

namespace colocate::cli {
namespace {

const std::vector<std::string> kDemoUsers = {"alice", "bob"};
const std::vector<std::string> kDemoApplications = {"molecule-viewer", "surgery-trainer"};

using client::ResultKindName;

// What identifies the database a demo run left behind: its file (device and inode) and its
// state when the run ended (size, modification time). A copy, a replaced file or one a server
// kept using afterwards differs.
std::string DatabaseIdentity(const std::string& db_path) {
  struct stat st {};
  if (::stat(db_path.c_str(), &st) != 0) return "";
  return std::to_string(st.st_dev) + " " + std::to_string(st.st_ino) + " " +
         std::to_string(st.st_size) + " " + std::to_string(st.st_mtim.tv_sec) + "." +
         std::to_string(st.st_mtim.tv_nsec);
}

// Sends std::cout to standard error while it lives (restored on every way out).
class ProgressToStderr {
 public:
  ProgressToStderr() : saved_(std::cout.rdbuf(std::cerr.rdbuf())) {}
  ~ProgressToStderr() { std::cout.rdbuf(saved_); }
  ProgressToStderr(const ProgressToStderr&) = delete;
  ProgressToStderr& operator=(const ProgressToStderr&) = delete;

 private:
  std::streambuf* saved_;
};

void PrintHistory(client::Connection& connection, DemoSummary* summary) {
  client::AdminClient admin(connection, "colocate-demo-admin");
  client::HistoryQuery query;
  query.limit = 1000;
  const client::HistoryOutcome history = admin.History(query, kDemoTimeout);
  if (!history.ok()) throw std::runtime_error("history refused: " + history.message);
  std::cout << "\nCalibration history (the administrator's `colocate history`, over DDS):\n"
            << "   id  kind      scope             user/app              status     rms_mm  "
               "samples\n";
  static const char* scopes[] = {"device", "user", "application", "user+application"};
  static const char* lifecycles[] = {"candidate", "active", "retired"};
  for (auto it = history.results.rbegin(); it != history.results.rend(); ++it) {
    const ResultSummaryMsg& r = *it;
    std::string who = r.user().empty() ? "-" : r.user();
    if (!r.application().empty()) who += "/" + r.application();
    if (r.has_eye()) who += r.eye() == EYE_LEFT ? " (left)" : " (right)";
    char line[200];
    std::snprintf(line, sizeof line, "  %3lld  %-8s  %-16s  %-20s  %-9s  %7s  %7lld\n",
                  static_cast<long long>(r.result_id()), ResultKindName(r.kind()),
                  scopes[std::min<int>(r.scope(), 3)], who.c_str(),
                  lifecycles[std::min<int>(r.lifecycle(), 2)],
                  r.has_rms() ? Fixed(r.rms_mm(), 7, 2).c_str() : "-",
                  static_cast<long long>(r.sample_count()));
    std::cout << line;
    if (summary) {
      summary->results.push_back(
          {{"result_id", r.result_id()},
           {"kind", ResultKindName(r.kind())},
           {"scope", scopes[std::min<int>(r.scope(), 3)]},
           {"user", r.user()},
           {"application", r.application()},
           {"eye", r.has_eye() ? nlohmann::json(r.eye() == EYE_LEFT ? "left" : "right") : nullptr},
           {"lifecycle", lifecycles[std::min<int>(r.lifecycle(), 2)]},
           {"rms_mm", r.has_rms() ? nlohmann::json(r.rms_mm()) : nullptr},
           {"sample_count", r.sample_count()}});
    }
  }
}

// Each user's profile as a separate application process fetches it (`colocate profile get`).
void FetchProfilesInApplications(const std::vector<std::string>& connection_args,
                                 const std::string& log) {
  std::cout << "\nProfiles, each fetched by a separate application process (fallback: "
               "user+application, user,\napplication, device):\n";
  std::vector<std::string> applications = kDemoApplications;
  applications.push_back("never-seen-before");
  for (const auto& user : kDemoUsers) {
    for (const auto& application : applications) {
      std::vector<std::string> argv = {
          SiblingProgram("colocate"), "profile", "get", "--user", user, "--app", application};
      argv.insert(argv.end(), connection_args.begin(), connection_args.end());
      ChildProcess app(argv, log);
      const std::string out = app.ReadAll(std::chrono::seconds(60));
      const int code = app.WaitExit(std::chrono::seconds(30));
      std::cout << "  $ colocate profile get --user " << user << " --app " << application << "\n";
      std::size_t start = 0;
      while (start < out.size()) {
        const std::size_t end = out.find('\n', start);
        std::cout << "    " << out.substr(start, end - start) << "\n";
        if (end == std::string::npos) break;
        start = end + 1;
      }
      if (code != 0) {
        throw std::runtime_error("the application process for " + user + "/" + application +
                                 " exited with " + std::to_string(code) + " (see " + log + ")");
      }
    }
  }
}

}  // namespace

int RunDemoCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"dir", "DIR", "where the database, logs and files go (default ./colocate-demo, recreated)"},
      {"seed", "N", "seed of the simulated workbench (default 1)"},
      {"domain", "N", "DDS domain id for the demo's server and clients, 0..231 (default 0)"},
      {"partition", "NAME",
       "DDS partition of the demo (default colocate-demo-<pid>: two demos never meet)"},
      {"server", "PATH", "the colocate-server program (default: next to this program)"},
      {"security", "DIR",
       "run every process with DDS-Security, each with its role's identity of the PKI that "
       "deploy/pki.sh made in DIR (server, recorder, admin, app)"},
      {"force", "",
       "replace DIR/colocate.db even when an earlier demo did not make it (default: refuse)"},
      {"json", "",
       "print the measured figures as JSON on standard output (the progress goes to standard "
       "error)"},
      {"devices", "files|simulated-serial",
       "files (default): every stage from the simulated workbench's raw files; simulated-serial: "
       "the PHANToM's grids, the screen markers, tracker link, stylus pivot, every user's eyes "
       "and every application's world frame acquired by `colocate acquire` from a simulated "
       "Fastrak on a pseudo-terminal and the simulated arm's joint stream over loopback TCP, "
       "through the real device code (the projector grid, which has no device, and the glove "
       "touches still from their files)"},
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args,
          "colocate demo [--dir DIR] [--seed N] [--domain N] [--security PKI] [--force] [--json]",
          "Starts a colocate-server on a fresh SQLite file and drives one simulated "
          "Visual Haptic\nWorkbench (`colocate workbench simulate`, files in "
          "DIR/workbench) through the paper's\nprocedure over DDS (loopback only), "
          "every stage from raw readings chained through the\nones before it: "
          "projector grid, PHANToM grids, screen markers, tracker link, stylus pivot,\n"
          "two users' "
          "eye alignments, two applications' world frames. Prints each stage's "
          "error before and\nafter against the truth, then the colocation error "
          "(nominal vs calibrated, and what\neach stage still contributes); "
          "separate application processes fetch each user's\nprofile and an "
          "administrator query lists the history. No hardware, no network.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string devices = args.Get("devices", "files");
  if (devices != "files" && devices != "simulated-serial") {
    throw UsageError("--devices must be files or simulated-serial, got '" + devices + "'");
  }
  const std::uint32_t seed = ParseSeed(args, "seed", 1);
  const long domain_arg = args.Integer("domain", 0);
  if (domain_arg < 0 || domain_arg > dds::MaxDomainId()) {
    throw UsageError("--domain must be 0.." + std::to_string(dds::MaxDomainId()) + ", got " +
                     std::to_string(domain_arg));
  }
  const int domain = static_cast<int>(domain_arg);
  // --json: the progress text goes to standard error, the figures to standard output.
  DemoSummary summary;
  std::optional<ProgressToStderr> progress_to_stderr;
  if (args.Has("json")) progress_to_stderr.emplace();
  const std::string partition =
      args.Get("partition", "colocate-demo-" + std::to_string(::getpid()));
  const std::filesystem::path dir = std::filesystem::absolute(args.Get("dir", "colocate-demo"));
  std::filesystem::create_directories(dir);
  const std::string db_path = (dir / "colocate.db").string();
  // The demo starts from a fresh database and so replaces the one its last run left, as that
  // run left it (the stamp says which); any other (a workbench's real history, a copy, the
  // demo's own after a server kept using it) is left alone unless --force. A run that did not
  // finish leaves "unfinished": its database is the demo's to replace.
  const std::filesystem::path stamp = dir / ".colocate-demo";
  if (std::filesystem::exists(db_path) && !args.Has("force")) {
    std::string left;
    if (std::filesystem::exists(stamp)) left = io::ReadWholeFile(stamp.string());
    if (left != "unfinished\n" && left != DatabaseIdentity(db_path) + "\n") {
      throw std::runtime_error(db_path +
                               " exists and is not the database an earlier colocate demo left "
                               "there, and the demo would replace it: give --force to replace "
                               "it anyway, or another --dir");
    }
  }
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db_path + suffix);
  io::WriteFileAtomically(stamp.string(), "unfinished\n");
  const std::string server_log = (dir / "server.log").string();
  const std::string apps_log = (dir / "applications.log").string();
  std::filesystem::remove(server_log);
  std::filesystem::remove(apps_log);

  std::cout << "Colocate demo: a simulated Visual Haptic Workbench, calibrated end to end over "
               "DDS (seed "
            << seed << ")\n"
            << "database: " << db_path << "\n";
  const std::string workbench = "bench-1";
  // With --security PKI: the server as PKI/server, this process as PKI/recorder (records and
  // solves) and PKI/admin (the history), the application processes as PKI/app.
  const std::string pki = args.Get("security", "");
  const auto identity = [&](const std::string& role) {
    if (pki.empty()) return std::string();
    const std::string path = (std::filesystem::path(pki) / role).string();
    if (!std::filesystem::is_regular_file(std::filesystem::path(path) / "permissions.p7s")) {
      throw UsageError("--security " + pki + ": no identity '" + role +
                       "' in it (make the PKI with deploy/pki.sh " + pki + ")");
    }
    return std::filesystem::absolute(path).string();
  };
  const std::string server_identity = identity("server");
  const std::string recorder_identity = identity("recorder");
  const std::string admin_identity = identity("admin");
  const std::string app_identity = identity("app");
  std::vector<std::string> connection_args = {"--domain", std::to_string(domain), "--partition",
                                              partition,  "--timeout-s",          "60"};
  if (!pki.empty()) connection_args.insert(connection_args.end(), {"--security", app_identity});
  // One simulated workbench gives every stage's raw readings (its files in DIR/workbench, as
  // `colocate workbench simulate` writes them) and the truth they are checked against; the
  // server evaluates the profiles' predicted colocation error over its viewing geometry.
  sim::WorkbenchSimOptions workbench_options;
  workbench_options.seed = seed;
  workbench_options.users = kDemoUsers;
  workbench_options.applications = kDemoApplications;
  const sim::SimulatedWorkbench simulated = sim::SimulateWorkbench(workbench_options);
  const std::filesystem::path files_dir = dir / "workbench";
  sim::WriteWorkbenchFiles(simulated, workbench_options, files_dir.string());
  std::cout << "simulated workbench: raw files of every stage, TRUTH.json and VIEWING.json in "
            << files_dir << "\n";
  std::vector<std::string> server_argv = {args.Get("server", SiblingProgram("colocate-server")),
                                          "--db",
                                          db_path,
                                          "--domain",
                                          std::to_string(domain),
                                          "--partition",
                                          partition,
                                          "--workbench",
                                          workbench,
                                          "--viewing-geometry",
                                          (files_dir / "VIEWING.json").string()};
  if (!pki.empty()) server_argv.insert(server_argv.end(), {"--security", server_identity});
  ChildProcess server(server_argv, server_log);
  std::string ready;
  if (!server.ReadLine(&ready, std::chrono::seconds(60))) {
    // Say why: how it ended and what it logged (an empty log is worth saying too).
    server.WaitExit(std::chrono::milliseconds(500));
    const std::string tail = LogTail(server_log, 8);
    throw std::runtime_error("colocate-server did not start: it " + server.exit_description() +
                             " before saying it was ready; " +
                             (tail.empty() ? "its log " + server_log + " is empty"
                                           : "the end of its log " + server_log + ":\n" + tail));
  }
  std::cout << ready << "\n";
  std::cout << "server: pid " << server.pid() << ", DDS domain " << domain << " partition '"
            << partition << "', loopback only"
            << (pki.empty() ? std::string() : ", DDS-Security identities of " + pki) << "; log "
            << server_log << "\n";
  {
    client::ConnectionOptions connection_options;
    connection_options.domain_id = domain;
    connection_options.partition = partition;
    connection_options.use_environment_profiles = false;
    connection_options.name = "colocate-demo";
    connection_options.client_id_prefix = "demo";
    connection_options.security_identity_dir = recorder_identity;
    client::Connection connection(connection_options);
    client::RecorderOptions recorder_options;
    recorder_options.server_timeout = std::chrono::seconds(60);
    client::Recorder recorder(connection, recorder_options);
    client::SolveClient solver(connection);
    DemoContext context{connection,
                        recorder,
                        solver,
                        dir,
                        seed,
                        workbench,
                        &simulated,
                        files_dir,
                        args.Has("json") ? &summary : nullptr,
                        devices == "simulated-serial",
                        domain,
                        partition,
                        recorder_identity};
    RunProjectorStage(context);
    RunPhantomStage(context);
    RunScreenStage(context);
    RunTrackerStage(context);
    RunHotspotStage(context);
    RunViewStage(context);
    RunWorldStage(context);
    RunColocationStage(context);
    FetchProfilesInApplications(connection_args, apps_log);
    if (pki.empty()) {
      PrintHistory(connection, context.summary);
    } else {  // the history is the admin's: a connection of its own identity
      client::ConnectionOptions admin_options = connection_options;
      admin_options.name = "colocate-demo-admin";
      admin_options.security_identity_dir = admin_identity;
      client::Connection admin_connection(admin_options);
      PrintHistory(admin_connection, context.summary);
    }
  }
  const int code = server.Stop(SIGTERM, std::chrono::seconds(30));
  if (code != 0) {
    throw std::runtime_error("colocate-server did not stop cleanly (exit " + std::to_string(code) +
                             "; see " + server_log + ")");
  }
  io::WriteFileAtomically(stamp.string(), DatabaseIdentity(db_path) + "\n");
  std::cout << "\nServer stopped cleanly. Everything above is stored in " << db_path
            << "\n(inspect with `colocate db export --db " << db_path << " --out FILE.json`).\n";
  if (progress_to_stderr) {
    progress_to_stderr.reset();
    std::cout << nlohmann::json{{"seed", seed},
                                {"dir", dir.string()},
                                {"database", db_path},
                                {"stages", summary.stages},
                                {"colocation", summary.colocation},
                                {"results", summary.results}}
                     .dump(2)
              << "\n";
  }
  return 0;
}

}  // namespace colocate::cli
