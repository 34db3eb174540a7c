// `colocate`: the command line of the Colocate calibration service.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "clients/cli/commands.hpp"
#include "idl/cli/args.hpp"

namespace {

using colocate::cli::Command;

// One row per top-level command; keep sorted by name.
const std::vector<Command> kCommands = {
    {"acquire", colocate::cli::RunAcquireCommand,
     "take a stage's samples from the devices when held still, record them, solve (over DDS)"},
    {"activate", colocate::cli::RunActivateCommand,
     "make a stored result the active one of its slot (over DDS)"},
    {"apply", colocate::cli::RunApplyCommand,
     "raw readings through the published calibration chain into the screen frame (over DDS)"},
    {"chain", colocate::cli::RunChainCommand,
     "each calibration stage's active result, its inputs, current or stale (over DDS)"},
    {"db", colocate::cli::RunDbCommand, "the calibration database (init, check, backup, export)"},
    {"demo", colocate::cli::RunDemoCommand,
     "simulate a workbench, calibrate every stage, store it in SQLite, print before/after"},
    {"history", colocate::cli::RunHistoryCommand,
     "list stored calibration results with lifecycle and errors (over DDS)"},
    {"hotspot", colocate::cli::RunHotspotCommand,
     "interaction hotspots: stylus tip by pivoting, pinch spot by touch (pivot, touch, simulate)"},
    {"phantom", colocate::cli::RunPhantomCommand,
     "PHANToM kinematic calibration (calibrate, predict, simulate)"},
    {"profile", colocate::cli::RunProfileCommand,
     "a user's published profile for an application (get)"},
    {"projector", colocate::cli::RunProjectorCommand,
     "the projector's linearisation exported as a warp grid (warp; over DDS or from a file)"},
    {"record", colocate::cli::RunRecordCommand,
     "send a measurement session to the server; waits until every sample is durable"},
    {"rederive", colocate::cli::RunRederiveCommand,
     "re-solve every stale result from its sessions with the active upstream (over DDS)"},
    {"report", colocate::cli::RunReportCommand,
     "an HTML calibration report with plots, from the database or over DDS"},
    {"result", colocate::cli::RunResultCommand,
     "one stored result whole, or its estimate in file form (get; from the database or over DDS)"},
    {"rollback", colocate::cli::RunRollbackCommand,
     "re-activate the result a slot's active result replaced (over DDS)"},
    {"screen", colocate::cli::RunScreenCommand,
     "screen frame against the PHANToM, projector linearisation (register, linearize, simulate)"},
    {"solve", colocate::cli::RunSolveCommand,
     "ask the server to solve a calibration from recorded sessions"},
    {"state", colocate::cli::RunStateCommand,
     "the device state the workbench's server publishes, as applications receive it (over DDS)"},
    {"tracker", colocate::cli::RunTrackerCommand,
     "magnetic tracker registration and distortion correction (calibrate, correct, simulate)"},
    {"view", colocate::cli::RunViewCommand,
     "eye offsets, head frame and eye separation; distortion maps (eye, head, simulate, ...)"},
    {"workbench", colocate::cli::RunWorkbenchCommand,
     "one simulated workbench's raw readings for every stage, and colocation against its truth"},
    {"world", colocate::cli::RunWorldCommand, "an application's local frame (frame)"},
};

// The commands whose first argument names a subcommand (`colocate tracker correct ...`).
bool HasSubcommands(const std::string& name) {
  for (const char* with : {"db", "hotspot", "phantom", "profile", "projector", "result", "screen",
                           "tracker", "view", "workbench", "world"}) {
    if (name == with) return true;
  }
  return false;
}

void PrintUsage(std::ostream& out) {
  out << "usage: colocate <command> [options]   (colocate <command> --help for details;\n"
         "       colocate --version)\n\n"
         "Calibration and registration for visual-haptic workbenches. Units: millimetres and\n"
         "radians inside; degrees only where a name says _deg.\n\ncommands:\n";
  for (const auto& c : kCommands) {
    const std::string name = c.name;
    out << "  " << name << std::string(name.size() < 12 ? 12 - name.size() : 1, ' ') << c.summary
        << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--version") {
    std::cout << "colocate " << COLOCATE_VERSION << "\n";
    return 0;
  }
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    PrintUsage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& command : kCommands) {
    if (name != command.name) continue;
    try {
      return command.run(args);
    } catch (const colocate::cli::UsageError& e) {
      // Point to the help of what was run: the subcommand's, for commands that have them.
      const bool subcommand = HasSubcommands(name) && !args.empty() && args[0].rfind("-", 0) != 0 &&
                              std::string(e.what()).rfind("unknown subcommand", 0) != 0;
      std::cerr << "colocate " << name << ": " << e.what() << "\n"
                << "(run 'colocate " << name << (subcommand ? " " + args[0] : std::string())
                << " --help' for usage)\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "colocate " << name << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "colocate: unknown command '" << name << "'\n\n";
  PrintUsage(std::cerr);
  return 2;
}
