// `colocate demo`: a simulated Visual Haptic Workbench calibrated end to end, every measurement
// and result stored in a fresh SQLite file, then the history an administrator would query.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "clients/cli/args.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/cli/phantom_report.hpp"
#include "storage/names.hpp"
#include "storage/reader.hpp"
#include "storage/store.hpp"

namespace colocate::cli {
namespace {

const std::vector<std::string> kDemoUsers = {"alice", "bob"};
const std::vector<std::string> kDemoApplications = {"molecule-viewer", "surgery-trainer"};

void PrintHistory(const std::string& db_path) {
  storage::Reader reader(db_path);
  storage::HistoryFilter filter;
  filter.limit = 1000;
  const storage::HistoryPage page = reader.History(filter);
  std::cout << "\nCalibration history (what `colocate history` will show an administrator):\n"
            << "   id  kind      scope             user/app              status     rms_mm  "
               "samples\n";
  for (auto it = page.results.rbegin(); it != page.results.rend(); ++it) {
    const storage::ResultRecord& r = *it;
    std::string who = r.slot.user.empty() ? "-" : r.slot.user;
    if (!r.slot.application.empty()) who += "/" + r.slot.application;
    if (r.slot.eye) who += r.slot.eye == storage::Eye::kLeft ? " (left)" : " (right)";
    char line[200];
    std::snprintf(line, sizeof line, "  %3lld  %-8s  %-16s  %-20s  %-9s  %7s  %7lld\n",
                  static_cast<long long>(r.id), storage::ToString(r.slot.kind),
                  storage::ToString(r.slot.scope), who.c_str(), storage::ToString(r.status),
                  r.rms_mm ? Fixed(*r.rms_mm, 7, 2).c_str() : "-",
                  static_cast<long long>(r.sample_count));
    std::cout << line;
  }
}

// What a workbench application fetches: each user's active parameters for each application,
// with the level of the fallback chain every entry came from.
void PrintProfiles(const std::string& db_path, const std::string& workbench) {
  storage::Reader reader(db_path);
  std::cout << "\nProfiles (what each application gets for each user; fallback: user+application, "
               "user, application, device):\n";
  std::vector<std::string> applications = kDemoApplications;
  applications.push_back("never-seen-before");
  for (const auto& user : kDemoUsers) {
    for (const auto& application : applications) {
      const storage::Profile profile = reader.ActiveProfile({user, application, workbench});
      std::cout << "  " << user << " in " << application << ":";
      for (const auto& entry : profile.entries) {
        std::cout << " " << storage::ToString(entry.result.slot.kind);
        if (entry.result.slot.eye) std::cout << "/" << storage::ToString(*entry.result.slot.eye);
        std::cout << " #" << entry.result.id << " (" << storage::ToString(entry.source) << ")";
      }
      std::cout << "\n";
    }
  }
}

}  // namespace

int RunDemoCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"dir", "DIR", "where the database and files go (default ./colocate-demo, recreated)"},
      {"seed", "N", "seed of the simulated workbench (default 1)"},
  };
  const Args args(argv, specs);
  if (args.help()) {
    std::cout << FormatHelp("colocate demo [--dir DIR] [--seed N]",
                            "Simulates a Visual Haptic Workbench with known errors, runs the "
                            "calibration procedure of\nthe paper on it, stores every measurement "
                            "and result in a fresh SQLite file and prints\neach stage's error "
                            "before and after against the simulated truth. No hardware, no\n"
                            "network.",
                            specs);
    return 0;
  }
  const std::uint32_t seed = ParseSeed(args, "seed", 1);
  const std::filesystem::path dir = std::filesystem::absolute(args.Get("dir", "colocate-demo"));
  std::filesystem::create_directories(dir);
  const std::string db_path = (dir / "colocate.db").string();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db_path + suffix);

  std::cout << "Colocate demo: a simulated Visual Haptic Workbench, calibrated end to end (seed "
            << seed << ")\n"
            << "database: " << db_path << "\n";
  {
    storage::Store store(db_path);
    DemoContext context{store, dir, seed, "bench-1"};
    RegisterDemoWorkbench(context);
    RunPhantomStage(context);
    RunTrackerStage(context);
    RunHotspotStage(context);
    RunViewStage(context, kDemoUsers);
    RunWorldStage(context, kDemoApplications);
  }
  PrintProfiles(db_path, "bench-1");
  PrintHistory(db_path);
  std::cout << "\nEverything above is stored in " << db_path
            << " (inspect with `colocate db export --db " << db_path << " --out FILE.json`).\n";
  return 0;
}

}  // namespace colocate::cli
