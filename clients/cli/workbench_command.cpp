// `colocate workbench simulate | evaluate`: one simulated workbench with every stage's raw
// readings from one truth, and the colocation error of `colocate apply`'s output against it.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "calib/geometry/error_metrics.hpp"
#include "calib/visual/colocation.hpp"
#include "clients/cli/commands.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/registration/registration_csv.hpp"
#include "clients/sim/workbench/workbench_files.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

const char* kWorkbenchUsage =
    "colocate workbench <simulate|evaluate> [options]   (--help after a subcommand)";

int Simulate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"seed", "N", "the workbench's seed (default 1)"},
      {"out", "DIR", "where to write the files (created if missing)"},
      {"readings", "N", "held-out readings per user (default 1000)"},
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, "colocate workbench simulate --seed N --out DIR [--readings N]",
          "Simulates one workbench (PHANToM, Fastrak, screen, a stylus, users alice and bob) and\n"
          "writes every stage's readings in raw form, one file per record kind, plus the truth:\n"
          "  PROJECTOR.csv                projector-grid: mx_mm,my_mm (appeared), ix_mm,iy_mm\n"
          "  GRIDS.csv, MODEL.json        phantom-grid samples, the starting model\n"
          "  SCREEN.csv                   screen markers (sx_mm,sy_mm) as joint readings\n"
          "  LINK.csv                     tracker-link: joint readings with tracker reports\n"
          "  PIVOT.csv                    pivot: the stylus receiver as the tracker reports it\n"
          "  TOUCH-<user>.csv             touch: the glove receiver's reports, joint readings\n"
          "  WORLD-<application>.csv      world: origin and axis points as joint readings\n"
          "  ALIGN-<user>-<eye>.csv       eye-alignment: head reading, marker, joint readings\n"
          "  READINGS-<user>.csv          held-out head and joint readings for colocate apply\n"
          "  READINGS-<user>-TRUTH.csv    their true eyes and tips (screen frame)\n"
          "  TRUTH.json                   the true parameters (clients/sim/workbench/README.md)",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  sim::WorkbenchSimOptions options;
  options.seed = static_cast<std::uint32_t>(args.Integer("seed", 1));
  options.readings_per_user = static_cast<int>(args.Integer("readings", 1000));
  if (options.readings_per_user < 1) throw UsageError("--readings: must be >= 1");
  const std::string dir = args.Required("out");
  const sim::SimulatedWorkbench workbench = sim::SimulateWorkbench(options);
  sim::WriteWorkbenchFiles(workbench, options, dir);
  std::cout << "simulated workbench (seed " << options.seed << ") written to " << dir << "\n";
  return 0;
}

int Evaluate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"truth", "FILE", "READINGS-<user>-TRUTH.csv of colocate workbench simulate"},
      {"applied", "FILE", "what colocate apply wrote for READINGS-<user>.csv (screen frame)"},
      {"json", "", "print the figures as JSON"},
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, "colocate workbench evaluate --truth TRUTH.csv --applied OUT.csv [--json]",
          "The colocation error of each row: the PHANToM tip drawn where the calibrated chain\n"
          "puts it (phantom_tip_*), for the eyes where it puts them (left_eye_*, right_eye_*),\n"
          "as the user's true eyes perceive it (paper section 5, equations 2-5, in 3D: the\n"
          "midpoint of the shortest segment between the two seen rays), against the true tip.\n"
          "Prints its RMS, median and max, and the eye and tip errors behind it (mm). The\n"
          "display is taken as perfect here (images appear where they are drawn); the demo's\n"
          "figure also carries the projector's distortion left after linearisation.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const io::CsvTable truth = io::CsvTable::ReadFile(args.Required("truth"));
  const io::CsvTable applied = io::CsvTable::ReadFile(args.Required("applied"));
  if (truth.row_count() != applied.row_count()) {
    throw std::runtime_error(applied.source() + ": " + std::to_string(applied.row_count()) +
                             " rows, but " + truth.source() + " has " +
                             std::to_string(truth.row_count()));
  }
  std::vector<double> colocation;
  calib::ErrorAccumulator eyes, tips;
  for (std::size_t r = 0; r < truth.row_count(); ++r) {
    const calib::StereoEyes actual{io::PointAt(truth, r, "left_eye_"),
                                   io::PointAt(truth, r, "right_eye_")};
    const calib::StereoEyes modelled{io::PointAt(applied, r, "left_eye_"),
                                     io::PointAt(applied, r, "right_eye_")};
    const Eigen::Vector3d tip = io::PointAt(truth, r, "tip_"),
                          drawn = io::PointAt(applied, r, "phantom_tip_");
    eyes.Add((modelled.p_screen_left - actual.p_screen_left).norm());
    eyes.Add((modelled.p_screen_right - actual.p_screen_right).norm());
    tips.Add((drawn - tip).norm());
    try {
      colocation.push_back(calib::ColocationError(actual, modelled, drawn, tip));
    } catch (const std::domain_error& e) {
      throw std::runtime_error(applied.Where(r) + ": " + e.what());
    }
  }
  const calib::ColocationSummary summary = calib::SummarizeColocation(colocation);
  if (args.Has("json")) {
    std::cout << nlohmann::json{{"colocation_rms_mm", summary.metrics.rms_mm},
                                {"colocation_median_mm", summary.median_mm},
                                {"colocation_max_mm", summary.metrics.max_mm},
                                {"eye_rms_mm", eyes.Rms()},
                                {"tip_rms_mm", tips.Rms()},
                                {"count", summary.metrics.count}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "colocation error: " << summary.ToString() << "\n"
              << "  eyes " << eyes.Metrics().ToString() << "\n"
              << "  PHANToM tip " << tips.Metrics().ToString() << "\n";
  }
  return 0;
}

}  // namespace

int RunWorkbenchCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << "usage: " << kWorkbenchUsage
              << "\n\n  simulate  every stage's raw readings of one simulated workbench, and "
                 "its truth\n"
                 "  evaluate  the colocation error of colocate apply's output against the truth\n";
    if (args.empty()) throw UsageError("a subcommand is required");
    return 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "simulate") return Simulate(rest);
  if (args[0] == "evaluate") return Evaluate(rest);
  throw UsageError("unknown subcommand '" + args[0] + "' (simulate, evaluate)");
}

}  // namespace colocate::cli
