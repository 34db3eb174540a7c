// colocate-server: the Colocate calibration service of one workbench.
#include <signal.h>

#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "idl/cli/args.hpp"
#include "server/core/calibration_server.hpp"
#include "server/publish/viewing_geometry.hpp"
#include "server/solve/noise_model_file.hpp"

namespace {

using colocate::cli::Args;
using colocate::cli::OptionSpec;

const std::vector<OptionSpec> kOptions = {
    {"db", "FILE", "the SQLite database (created when missing, migrated when older); required"},
    {"domain", "N", "DDS domain id, 0..231 (default 0)"},
    {"workbench", "ID", "the workbench this server serves (default bench-1)"},
    {"profiles", "FILE",
     "Fast DDS XML profiles file (e.g. deploy/fastdds-lan.xml); default: loopback only, or "
     "FASTRTPS_DEFAULT_PROFILES_FILE"},
    {"partition", "NAME", "DDS partition to serve in (default: the default partition)"},
    {"solver-threads", "N", "threads running solves (default 2)"},
    {"security", "DIR/NAME",
     "DDS-Security identity made by deploy/pki.sh, e.g. pki/server (default: none; required "
     "with a network-opening --profiles)"},
    {"insecure", "", "run a network-opening --profiles without --security (warned every start)"},
    {"viewing-geometry", "FILE.json",
     "this workbench's viewing geometry for the profiles' predicted colocation error: a JSON "
     "object of p_screen_head_mm [x,y,z], head_half_extent_mm [x,y,z], head_tilt_deg, "
     "p_screen_tip_mm [x,y,z], tip_half_extent_mm [x,y,z] (screen frame, mm; each optional) "
     "and samples (server/README.md; default: a seated user of the paper's workbench, heads "
     "620 mm in front of the screen, tips 130-230 mm)"},
    {"noise-model", "FILE.json",
     "this workbench's declared device noise, per-axis standard deviations: a JSON object of "
     "tracker_position_mm, tracker_orientation_deg, phantom_tip_mm, tip_placement_mm, "
     "grid_placement_mm, marker_mm, alignment_angle_deg, residual_distortion_mm (each optional; "
     "default the data sheets' 0.76 mm, 0.15 deg, ...): what every solve's residuals are tested "
     "against, recorded with each result; a solve's noise option overrides it key by key"},
    {"recorder-users", "FILE",
     "tie recorder identities to users: lines 'SUBJECT: USER [USER ...]' (subject as pki.sh "
     "prints it, e.g. CN=alice-pc,OU=recorder,O=Colocate); a listed identity may write and "
     "solve only its users' sessions (needs --security; read at start; default: none tied)"},
};

int Run(const std::vector<std::string>& argv) {
  if (argv.size() == 1 && argv[0] == "--version") {
    std::cout << "colocate-server " << COLOCATE_VERSION << "\n";
    return 0;
  }
  const Args args(argv, kOptions);
  if (colocate::cli::PrintHelpIfAsked(
          args,
          "colocate-server --db FILE [--domain N] [--workbench ID] [--profiles XML]\n"
          "                [--security DIR/NAME [--recorder-users FILE] | --insecure]\n"
          "                [--viewing-geometry FILE.json] [--noise-model FILE.json]\n"
          "       colocate-server --version",
          "Serves Colocate's calibration service on DDS: ingests measurements (acknowledged once\n"
          "durable in SQLite), runs solves, stores every result with its inputs, activates those\n"
          "passing their validation thresholds and publishes each user's profile and the\n"
          "workbench's device state (TRANSIENT_LOCAL). Loopback only unless a profile opens the\n"
          "network; a profile that opens it needs --security DIR/NAME, an identity made by\n"
          "deploy/pki.sh (or --insecure, warned at every start). Stops cleanly on SIGINT or\n"
          "SIGTERM; after a crash it restarts with nothing acknowledged lost.",
          kOptions)) {
    return 0;
  }
  colocate::cli::RequireNoPositional(args);
  colocate::server::ServerOptions options;
  options.db_path = args.Required("db");
  options.workbench = args.Get("workbench", options.workbench);
  const long domain = args.Integer("domain", 0);
  if (domain < 0 || domain > colocate::dds::MaxDomainId()) {
    throw colocate::cli::UsageError(
        "--domain must be 0.." + std::to_string(colocate::dds::MaxDomainId()) +
        " (the RTPS ports of higher domains exceed 65535), got " + std::to_string(domain));
  }
  options.participant.domain_id = static_cast<int>(domain);
  options.participant.name = "colocate-server";
  options.participant.profiles_file = args.Get("profiles", "");
  options.participant.partition = args.Get("partition", "");
  options.solver_threads = static_cast<int>(args.Integer("solver-threads", 2));
  options.participant.security_identity_dir = args.Get("security", "");
  options.participant.allow_insecure_network = args.Has("insecure");
  options.recorder_users_file = args.Get("recorder-users", "");
  if (args.Has("viewing-geometry")) {
    options.viewing_geometry =
        colocate::server::LoadViewingGeometry(args.Get("viewing-geometry", ""));
  }
  if (args.Has("noise-model")) {
    options.noise_model = colocate::server::LoadNoiseModel(args.Get("noise-model", ""));
  }
  if (args.Has("insecure") && args.Has("security")) {
    throw colocate::cli::UsageError("--insecure and --security contradict each other");
  }

  // Block the stop signals before any thread exists (Fast DDS's threads inherit the mask), so
  // only sigwait below sees them.
  // A server started in the background of a non-interactive shell inherits SIGINT ignored:
  // restore the default so sigwait sees it.
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  colocate::server::CalibrationServer server(options);
  std::cout << "colocate-server ready: workbench " << options.workbench << ", domain "
            << options.participant.domain_id << ", database " << options.db_path
            << (options.participant.security_identity_dir.empty()
                    ? std::string(", no DDS-Security")
                    : ", DDS-Security identity " + options.participant.security_identity_dir)
            << ", viewing geometry "
            << (args.Has("viewing-geometry") ? args.Get("viewing-geometry", "") : "default")
            << std::endl;
  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  std::cerr << "colocate-server: " << strsignal(signal_number) << ", stopping" << std::endl;
  server.Stop();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const colocate::cli::UsageError& e) {
    std::cerr << "colocate-server: " << e.what() << "\n(run 'colocate-server --help' for usage)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "colocate-server: " << e.what() << "\n";
    return 1;
  }
}
