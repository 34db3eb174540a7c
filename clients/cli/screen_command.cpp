// `colocate screen register | linearize | simulate`: the screen frame against the PHANToM base
// and the projector linearisation (paper section 4.1).
#include <cmath>
#include <iostream>

#include "calib/registration/acceptance.hpp"
#include "calib/registration/projector_linearization.hpp"
#include "calib/registration/screen_registration.hpp"
#include "clients/cli/acceptance_output.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/result_output.hpp"
#include "clients/io/json_file.hpp"
#include "clients/io/registration/registration_csv.hpp"
#include "clients/io/registration/registration_json.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

double PositiveNumber(const Args& args, const std::string& name) {
  const double value = args.Number(name, 0.0);
  if (!args.Has(name)) throw UsageError("--" + name + " is required");
  if (!(value > 0.0)) throw UsageError("--" + name + ": must be a positive number of mm");
  return value;
}

int Register(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"corners", "CORNERS.csv",
       "touched points px_mm,py_mm,pz_mm (PHANToM base) with a corner column (lower_left, "
       "lower_right, upper_right, upper_left) or sx_mm,sy_mm"},
      {"width-mm", "W", "screen width (measured precisely)"},
      {"height-mm", "H", "screen height"},
      {"max-discrepancy-mm", "MM",
       "refuse when touched distances differ from screen distances by more (default 10)"},
      {"phantom-tip-mm", "MM",
       "declared error of the calibrated PHANToM tip on a target, per axis (default 0.6)"},
      {"marker-mm", "MM",
       "declared error of a corner's or marker's position on the screen, per axis (default 0.3)"},
      {"max-corner-stddev-mm", "MM",
       "accepted when the predicted error at the screen's corners (3D RMS, from the "
       "covariance) is at most this (default 1.5)"},
      {"out", "SCREEN.json", "result: X_screen_phantom, residuals"},
      JsonResultOption(),
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args,
          "colocate screen register --corners CORNERS.csv --width-mm W --height-mm H "
          "--out SCREEN.json",
          "Registers the screen frame S (origin at the centre, x right, y up, z\n"
          "toward the viewer) against the PHANToM base from touched corners or\n"
          "markers, by absolute orientation. Metric: rms = sqrt(mean_i\n"
          "|X_screen_phantom p_i - s_i|^2), in mm. Accepted as the server would\n"
          "(calib/registration/acceptance.hpp): the residuals' chi-square against the\n"
          "declared noise (--phantom-tip-mm, --marker-mm) at most its 0.999 quantile and\n"
          "not far below 1, the predicted error at the corners at most\n"
          "--max-corner-stddev-mm, a display's size (100..3000 mm) and the PHANToM base\n"
          "within 2 m of the screen centre;\n"
          "SCREEN.json says \"lifecycle\": \"active\" or \"candidate\". Exit 0 active,\n"
          "3 written as a candidate (reasons on stderr), 1 bad input, 2 usage.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string path = args.Required("corners");
  const double width = PositiveNumber(args, "width-mm");
  const double height = PositiveNumber(args, "height-mm");
  const std::string out_path = args.Required("out");
  calib::ScreenRegistrationOptions options;
  options.max_distance_discrepancy_mm = args.Number("max-discrepancy-mm", 10.0);
  calib::RegistrationAcceptanceLimits limits;
  limits.max_screen_corner_stddev_mm =
      args.Number("max-corner-stddev-mm", limits.max_screen_corner_stddev_mm);
  if (!(limits.max_screen_corner_stddev_mm > 0.0)) {
    throw UsageError("--max-corner-stddev-mm: must be a positive number of mm");
  }
  const calib::NoiseModel noise = TouchNoiseFromArgs(args);
  const calib::ScreenRegistration result =
      calib::RegisterScreen(io::ReadCornersFile(path, width, height), width, height, options);
  io::Json json = estimates::ScreenRegistrationToJson(result);
  json["corners_file"] = path;
  const calib::AcceptanceVerdict verdict = calib::AcceptScreenRegistration(result, noise, limits);
  MarkLifecycle(json, verdict);
  io::WriteJsonFile(out_path, json);
  PrintResult(args, json, result.Report(), out_path);
  return ExitCodeFor(verdict);
}

int Linearize(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"grid", "GRID.csv", "grid intersections: measured mx_mm,my_mm and ideal ix_mm,iy_mm"},
      {"degree", "D", "polynomial degree after the projective map, 0..5 (default 3)"},
      {"marker-mm", "MM",
       "declared error of reading a grid intersection against the sheet, per axis (default "
       "0.3)"},
      {"out", "LINEARIZATION.json", "result: the correction and its residuals"},
      JsonResultOption(),
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, "colocate screen linearize --grid GRID.csv --out LINEARIZATION.json",
          "Fits the 2D correction from measured to ideal screen points: a projective\n"
          "map (keystone) followed by a low-degree polynomial (raster bends).\n"
          "Reports rms |corrected - ideal| over the grid and by leave-one-out.\n"
          "Accepted as the server would (calib/registration/acceptance.hpp): the\n"
          "residuals' chi-square per degree of freedom against --marker-mm neither\n"
          "above its critical value (a degree too low, a misread point) nor far below\n"
          "1; LINEARIZATION.json says \"lifecycle\": \"active\" or \"candidate\".\n"
          "Exit 0 active, 3 written as a candidate (reasons on stderr), 1 bad input\n"
          "(also a grid that leaves the test no degrees of freedom), 2 usage.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string path = args.Required("grid");
  const std::string out_path = args.Required("out");
  calib::ProjectorLinearizationOptions options;
  const long degree = args.Integer("degree", 3);
  if (degree < 0 || degree > 5) throw UsageError("--degree: expected 0..5");
  options.polynomial_degree = static_cast<int>(degree);
  const double marker_mm = args.Number("marker-mm", calib::NoiseModel{}.marker_mm);
  if (!(marker_mm > 0.0) || !std::isfinite(marker_mm)) {
    throw UsageError("--marker-mm: must be a positive number of mm");
  }
  const std::vector<calib::GridCorrespondence> grid = io::ReadGridFile(path);
  const calib::ProjectorLinearization result = calib::FitProjectorCorrection(grid, options);
  // Before anything is written: a grid the test cannot judge is refused, as the server does.
  const calib::AcceptanceVerdict verdict =
      calib::AcceptProjectorLinearization(grid, result, marker_mm);
  io::Json json = estimates::ProjectorLinearizationToJson(result);
  json["grid_file"] = path;
  MarkLifecycle(json, verdict);
  io::WriteJsonFile(out_path, json);
  PrintResult(args, json, result.Report(), out_path);
  return ExitCodeFor(verdict);
}

int Simulate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"seed", "N", "random seed (default 1)"},
      {"width-mm", "W", "screen width (default 1200)"},
      {"height-mm", "H", "screen height (default 900)"},
      {"markers", "N", "extra touched markers besides the four corners (default 0)"},
      {"touch-noise-mm", "MM", "PHANToM touch noise per axis (default 0.5)"},
      {"out", "CORNERS.csv", "the simulated touches"},
      {"grid-out", "GRID.csv", "optional: a simulated linearisation grid"},
      {"truth", "T.json", "optional: the true X_screen_phantom"},
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args,
                       "colocate screen simulate --seed N --out CORNERS.csv [--grid-out GRID.csv] "
                       "[--truth T.json]",
                       "Simulates touched screen corners (and a projector grid) with known truth.",
                       specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::uint32_t seed = ParseSeed(args, "seed", 1);
  const std::string out_path = args.Required("out");
  sim::ScreenSimulationOptions options;
  options.seed = static_cast<unsigned>(seed);
  options.width_mm = args.Number("width-mm", options.width_mm);
  options.height_mm = args.Number("height-mm", options.height_mm);
  if (!(options.width_mm > 0.0) || !(options.height_mm > 0.0)) {
    throw UsageError("--width-mm and --height-mm must be positive");
  }
  options.extra_markers = static_cast<int>(args.Integer("markers", 0));
  options.touch_noise_mm = args.Number("touch-noise-mm", options.touch_noise_mm);
  const sim::ScreenSimulation sim = sim::SimulateScreenTouches(options);
  io::WriteCornersFile(out_path, sim.labels, sim.touches);
  std::cout << "simulated " << sim.touches.size() << " screen touches (seed " << seed << ")\n";
  io::Json truth;
  truth["kind"] = "screen_truth";
  truth["seed"] = seed;
  truth["width_mm"] = options.width_mm;
  truth["height_mm"] = options.height_mm;
  truth["X_screen_phantom"] = estimates::MatrixToJson(sim.X_screen_phantom.matrix());
  if (const auto grid_path = args.Optional("grid-out")) {
    sim::ProjectorGridOptions grid_options;
    grid_options.seed = static_cast<unsigned>(seed);
    grid_options.width_mm = options.width_mm;
    grid_options.height_mm = options.height_mm;
    const sim::ProjectorGridSimulation grid = sim::SimulateProjectorGrid(grid_options);
    io::WriteGridFile(*grid_path, grid.grid);
    truth["projector_keystone"] = estimates::MatrixToJson(grid.distortion.keystone);
    truth["projector_radial_k_per_mm2"] = grid.distortion.radial_k_per_mm2;
    std::cout << "wrote " << *grid_path << "\n";
  }
  if (const auto truth_path = args.Optional("truth")) {
    io::WriteJsonFile(*truth_path, truth);
    std::cout << "wrote " << *truth_path << "\n";
  }
  std::cout << "wrote " << out_path << "\n";
  return 0;
}

}  // namespace

int RunScreenCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << "usage: colocate screen <register|linearize|simulate> [options]   (--help after "
                 "a subcommand)\n\n"
                 "  register   screen frame against the PHANToM base from touched corners\n"
                 "  linearize  projector correction from a grid on a transparent sheet\n"
                 "  simulate   simulated CORNERS.csv / GRID.csv with known truth\n";
    if (args.empty()) throw UsageError("a subcommand is required");
    return 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "register") return Register(rest);
  if (args[0] == "linearize") return Linearize(rest);
  if (args[0] == "simulate") return Simulate(rest);
  throw UsageError("unknown subcommand '" + args[0] + "' (register, linearize, simulate)");
}

}  // namespace colocate::cli
