// `colocate hotspot pivot | touch | simulate`: interaction hotspots (paper section 4.4): the
// stylus tip T by pivoting, the pinch spot C by touching precisely measured points.
#include <iostream>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/acceptance.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "clients/cli/acceptance_output.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/result_output.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/json_file.hpp"
#include "clients/io/registration/registration_csv.hpp"
#include "clients/io/registration/registration_json.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/touch_simulator.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

const char* kHotspotUsage =
    "colocate hotspot <pivot|touch|simulate> [options]   (--help after a subcommand)";

int Pivot(const std::vector<std::string>& argv) {
  std::vector<OptionSpec> specs = {
      {"poses", "POSES.csv",
       "receiver poses: R00..R22 or qw,qx,qy,qz, and px_mm,py_mm,pz_mm (tracker frame)"},
      {"loss", "KIND:SCALE_MM", "robust loss: none (default), huber:1.0 or cauchy:1.0"},
      {"min-spread-deg", "DEG", "refuse rotations spreading less than this (default 10)"},
      {"outlier-threshold-mm", "MM",
       "report poses with |R_i t + p_i - p| above this (default 3 x loss scale, or 3 x rms)"},
      {"out", "HOTSPOT.json", "result: tip_offset_mm, pivot_mm, sd, residuals"},
      JsonResultOption(),
  };
  for (auto& spec : NoiseOptions(/*eye=*/false)) specs.push_back(spec);
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, "colocate hotspot pivot --poses POSES.csv [--loss huber:1.0] --out HOTSPOT.json",
          "Finds the stylus tip offset t (receiver frame) and the pivot p (tracker\n"
          "frame) from poses taken while the tip rests in a divot: linear least\n"
          "squares of R_i t + p_i = p, then a Ceres refinement (optionally robust).\n"
          "Residual metric: rms = sqrt(mean_i |R_i t + p_i - p|^2), in mm.\n"
          "Accepted as the server would (calib/registration/acceptance.hpp): residuals\n"
          "consistent with the declared noise, tip sd <= 1 mm, tip within 400 mm of the\n"
          "receiver; HOTSPOT.json says \"lifecycle\": \"active\" or \"candidate\".\n"
          "Exit 0 active, 3 written as a candidate (reasons on stderr), 1 bad input, 2 usage.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string poses_path = args.Required("poses");
  const std::string out_path = args.Required("out");
  calib::PivotCalibrationOptions options;
  try {
    options.loss = calib::ParseRobustLoss(args.Get("loss", "none"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--loss: ") + e.what());
  }
  options.min_angular_spread_rad = calib::DegToRad(args.Number("min-spread-deg", 10.0));
  options.outlier_threshold_mm = args.Number("outlier-threshold-mm", 0.0);
  const calib::NoiseModel noise = NoiseFromArgs(args);
  options.model_error_mm = noise.residual_distortion_mm;  // as the server's solve
  const io::CsvTable table = io::CsvTable::ReadFile(poses_path);
  const calib::PivotCalibration result = calib::CalibratePivot(io::ReadPoses(table), options);
  io::Json json = estimates::PivotCalibrationToJson(result);
  io::Json lines = io::Json::array();
  for (const int i : result.outliers)
    lines.push_back(table.LineNumber(static_cast<std::size_t>(i)));
  json["outlier_lines"] = lines;
  json["poses_file"] = poses_path;
  const calib::AcceptanceVerdict verdict = calib::AcceptPivot(result, options.loss.robust(), noise);
  MarkLifecycle(json, verdict);
  io::WriteJsonFile(out_path, json);
  std::string report = result.Report();
  for (const int i : result.outliers) {
    report += "  outlier: " + table.Where(static_cast<std::size_t>(i)) + ", residual " +
              std::to_string(result.residuals_mm[static_cast<std::size_t>(i)]) + " mm\n";
  }
  PrintResult(args, json, report, out_path);
  return ExitCodeFor(verdict);
}

int Touch(const std::vector<std::string>& argv) {
  std::vector<OptionSpec> specs = {
      {"touches", "TOUCHES.csv",
       "receiver pose (R00..R22 or qw..qz, px_mm..pz_mm) and touched point tx_mm,ty_mm,tz_mm"},
      {"min-touches", "N", "touches needed at least (default 2)"},
      {"out", "HOTSPOT.json", "result: hotspot_offset_mm, sd, residuals"},
      JsonResultOption(),
  };
  for (auto& spec : NoiseOptions(/*eye=*/false)) specs.push_back(spec);
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args, "colocate hotspot touch --touches TOUCHES.csv --out HOTSPOT.json",
                       "Finds a hotspot offset c (e.g. the pinch spot) in its receiver frame from\n"
                       "touches of precisely measured points q_i: least squares of R_i c + p_i =\n"
                       "q_i. Residual metric: rms = sqrt(mean_i |R_i c + p_i - q_i|^2), in mm.\n"
                       "Accepted as the server would; exit 0 active, 3 written as a candidate\n"
                       "(reasons on stderr, \"lifecycle\" in HOTSPOT.json), 1 bad input, 2 usage.",
                       specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string touches_path = args.Required("touches");
  const std::string out_path = args.Required("out");
  calib::TouchHotspotOptions options;
  options.min_touches = static_cast<int>(args.Integer("min-touches", 2));
  const calib::NoiseModel noise = NoiseFromArgs(args);
  options.model_error_mm = noise.residual_distortion_mm;  // as the server's solve
  const calib::TouchHotspot result =
      calib::CalibrateHotspotByTouch(io::ReadTouchesFile(touches_path), options);
  io::Json json = estimates::TouchHotspotToJson(result);
  json["touches_file"] = touches_path;
  // The touched points are given as coordinates: as precise as a marker.
  const calib::AcceptanceVerdict verdict = calib::AcceptTouch(result, noise, noise.marker_mm);
  MarkLifecycle(json, verdict);
  io::WriteJsonFile(out_path, json);
  PrintResult(args, json, result.Report(), out_path);
  return ExitCodeFor(verdict);
}

int Simulate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"seed", "N", "random seed (default 1)"},
      {"kind", "pivot|touch", "what to simulate (default pivot)"},
      {"count", "N", "poses (default 24) or touches (default 8)"},
      {"form", "quaternion|matrix", "rotation columns of POSES.csv (default quaternion)"},
      {"position-noise-mm", "MM", "tracker position noise per axis (default 0.8)"},
      {"orientation-noise-deg", "DEG", "tracker orientation noise per axis (default 0.15)"},
      {"max-tilt-deg", "DEG", "pivot: largest tilt from vertical (default 40)"},
      {"outlier-fraction", "F", "pivot: fraction of slipped poses (default 0)"},
      {"residual-distortion-mm", "MM",
       "tracker distortion left after correction, per axis, a smooth field (default 0)"},
      {"out", "POSES.csv", "the simulated measurements (TOUCHES.csv for --kind touch)"},
      {"truth", "T.json", "optional: the true offsets"},
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args, "colocate hotspot simulate --seed N --out POSES.csv [--truth T.json]",
                       "Simulates a pivoting stylus (or hotspot touches) with Fastrak noise.",
                       specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::uint32_t seed = ParseSeed(args, "seed", 1);
  const std::string kind = args.Get("kind", "pivot");
  const std::string out_path = args.Required("out");
  io::Json truth;
  if (kind == "pivot") {
    sim::PivotSimulationOptions options;
    options.seed = static_cast<unsigned>(seed);
    options.num_poses = static_cast<int>(args.Integer("count", 24));
    options.position_noise_mm = args.Number("position-noise-mm", options.position_noise_mm);
    options.orientation_noise_rad = calib::DegToRad(args.Number("orientation-noise-deg", 0.15));
    options.max_tilt_rad = calib::DegToRad(args.Number("max-tilt-deg", 40.0));
    options.outlier_fraction = args.Number("outlier-fraction", 0.0);
    options.residual_distortion_mm = args.Number("residual-distortion-mm", 0.0);
    if (options.num_poses < 1) throw UsageError("--count: must be >= 1");
    const std::string form = args.Get("form", "quaternion");
    if (form != "quaternion" && form != "matrix") {
      throw UsageError("--form: expected quaternion or matrix, got '" + form + "'");
    }
    const sim::PivotSimulation sim = sim::SimulatePivoting(options);
    io::WritePosesFile(
        out_path, sim.X_tracker_receiver,
        form == "matrix" ? io::RotationForm::kMatrix : io::RotationForm::kQuaternion);
    truth["tip_offset_mm"] = estimates::Vector3ToJson(sim.p_receiver_tip);
    truth["pivot_mm"] = estimates::Vector3ToJson(sim.p_tracker_pivot);
    truth["outliers"] = sim.outliers;
    std::cout << "simulated " << options.num_poses << " pivot poses (seed " << seed << ")\n";
  } else if (kind == "touch") {
    sim::TouchSimulationOptions options;
    options.seed = static_cast<unsigned>(seed);
    options.num_touches = static_cast<int>(args.Integer("count", 8));
    options.position_noise_mm = args.Number("position-noise-mm", options.position_noise_mm);
    options.orientation_noise_rad = calib::DegToRad(args.Number("orientation-noise-deg", 0.15));
    options.residual_distortion_mm = args.Number("residual-distortion-mm", 0.0);
    if (options.num_touches < 1) throw UsageError("--count: must be >= 1");
    const sim::TouchSimulation sim = sim::SimulateTouches(options);
    io::WriteTouchesFile(out_path, sim.touches);
    truth["hotspot_offset_mm"] = estimates::Vector3ToJson(sim.p_receiver_hotspot);
    std::cout << "simulated " << options.num_touches << " hotspot touches (seed " << seed << ")\n";
  } else {
    throw UsageError("--kind: expected pivot or touch, got '" + kind + "'");
  }
  truth["kind"] = "hotspot_truth";
  truth["seed"] = seed;
  if (const auto truth_path = args.Optional("truth")) {
    io::WriteJsonFile(*truth_path, truth);
    std::cout << "wrote " << *truth_path << "\n";
  }
  std::cout << "wrote " << out_path << "\n";
  return 0;
}

}  // namespace

int RunHotspotCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << "usage: " << kHotspotUsage
              << "\n\n  pivot     stylus tip offset and pivot from pivoting poses\n"
                 "  touch     hotspot offset from touches of known points\n"
                 "  simulate  simulated POSES.csv / TOUCHES.csv with known truth\n";
    if (args.empty()) throw UsageError("a subcommand is required");
    return 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "pivot") return Pivot(rest);
  if (args[0] == "touch") return Touch(rest);
  if (args[0] == "simulate") return Simulate(rest);
  throw UsageError("unknown subcommand '" + args[0] + "' (pivot, touch, simulate)");
}

}  // namespace colocate::cli
