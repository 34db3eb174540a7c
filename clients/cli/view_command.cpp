// `colocate view eye | head | simulate | distortion-map`: view calibration (paper section 4.4)
// and the visual distortion analysis of section 5.
#include <iostream>
#include <optional>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/acceptance.hpp"
#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/head_frame.hpp"
#include "calib/visual/visual_distortion.hpp"
#include "clients/cli/acceptance_output.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/result_output.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/json_file.hpp"
#include "clients/io/registration/registration_csv.hpp"
#include "clients/io/registration/registration_json.hpp"
#include "clients/sim/registration/view_simulator.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

const char* kViewUsage =
    "colocate view <eye|head|simulate|distortion-map> [options]   (--help after a subcommand)";

std::string EyeName(const Args& args) {
  const std::string eye = args.Get("eye", "unspecified");
  if (eye != "left" && eye != "right" && eye != "unspecified") {
    throw UsageError("--eye: expected left or right, got '" + eye + "'");
  }
  return eye;
}

Eigen::Vector3d Vector3Option(const Args& args, const std::string& name,
                              const Eigen::Vector3d& fallback) {
  const auto text = args.Optional(name);
  if (!text) return fallback;
  const std::vector<double> v = ParseNumberList(*text, 3, "--" + name);
  return {v[0], v[1], v[2]};
}

int Eye(const std::vector<std::string>& argv) {
  std::vector<OptionSpec> specs = {
      {"alignments", "ALIGN.csv",
       "head receiver pose (R00..R22 or qw..qz, px_mm..pz_mm), marker mx_mm..mz_mm, tool tip "
       "qx_mm..qz_mm"},
      {"eye", "left|right", "which eye was open (recorded in EYE.json)"},
      {"min-spread-deg", "DEG", "refuse line sets spreading less than this (default 5)"},
      {"linear-only", "", "skip the nonlinear (tip-to-sight-line) refinement"},
      {"out", "EYE.json", "result: eye_offset_mm, sd, covariance, residuals"},
      JsonResultOption(),
  };
  for (auto& spec : NoiseOptions(/*eye=*/true)) specs.push_back(spec);
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, "colocate view eye --alignments ALIGN.csv --out EYE.json",
          "Finds one eye's offset in the head receiver frame from alignments of the\n"
          "PHANToM tool tip with screen markers: the eye is on the line through\n"
          "marker and tip (two linear constraints per alignment). Linear least\n"
          "squares, then refinement of the tip-to-sight-line distances. Metric:\n"
          "rms_eye_to_line_mm = sqrt(mean_i dist(eye_i, line_i)^2).\n"
          "Accepted as the server would (tip-to-sight-line chi-square against the\n"
          "declared noise, eye sd <= 3 mm, eye within 150 mm of the receiver); exit 0\n"
          "active, 3 written as a candidate (reasons on stderr, \"lifecycle\" in\n"
          "EYE.json), 1 bad input, 2 usage.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string path = args.Required("alignments");
  const std::string out_path = args.Required("out");
  const std::string eye = EyeName(args);
  calib::EyeCalibrationOptions options;
  options.min_line_spread_rad = calib::DegToRad(args.Number("min-spread-deg", 5.0));
  options.refine = !args.Has("linear-only");
  const calib::NoiseModel noise = NoiseFromArgs(args);
  const std::vector<calib::EyeAlignment> alignments = io::ReadAlignmentsFile(path);
  const calib::EyeCalibration result = calib::CalibrateEye(alignments, options);
  io::Json json = estimates::EyeCalibrationToJson(result, eye);
  json["alignments_file"] = path;
  const calib::AcceptanceVerdict verdict = calib::AcceptEye(result, alignments, noise);
  MarkLifecycle(json, verdict);
  io::WriteJsonFile(out_path, json);
  PrintResult(args, json, result.Report(), out_path);
  return ExitCodeFor(verdict);
}

int Head(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"left", "EYE_L.json", "left eye offset (from colocate view eye)"},
      {"right", "EYE_R.json", "right eye offset"},
      {"pupillometer-mm", "E", "separately measured eye separation, to compare with"},
      {"tolerance-mm", "MM", "largest acceptable |e - pupillometer| (default 2)"},
      {"up", "x,y,z", "the wearer's up direction in the receiver frame (default 0,1,0)"},
      {"right-axis", "x,y,z", "the wearer's right in the receiver frame (default 1,0,0)"},
      {"out", "HEAD.json", "result: head frame H, eye separation and its sd"},
      JsonResultOption(),
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args,
                       "colocate view head --left EYE_L.json --right EYE_R.json "
                       "[--pupillometer-mm E] --out HEAD.json",
                       "Computes the head frame H (origin between the eyes, x toward the right\n"
                       "eye, y up) and the eye separation e = |e_R - e_L| from the two eye\n"
                       "offsets, and compares e with a pupillometer reading when given (a\n"
                       "difference above the tolerance is reported as a warning).",
                       specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string left_path = args.Required("left");
  const std::string right_path = args.Required("right");
  const std::string out_path = args.Required("out");
  const estimates::EyeOffsetFile left = io::ReadEyeOffsetFile(left_path);
  const estimates::EyeOffsetFile right = io::ReadEyeOffsetFile(right_path);
  if (left.eye == "right") throw UsageError("--left " + left_path + " holds a right eye");
  if (right.eye == "left") throw UsageError("--right " + right_path + " holds a left eye");
  std::optional<double> pupillometer;
  if (args.Has("pupillometer-mm")) pupillometer = args.Number("pupillometer-mm", 0.0);
  calib::HeadFrameOptions options;
  options.pupillometer_tolerance_mm = args.Number("tolerance-mm", 2.0);
  options.up_head_receiver = Vector3Option(args, "up", options.up_head_receiver);
  options.right_head_receiver = Vector3Option(args, "right-axis", options.right_head_receiver);
  const calib::HeadFrame head =
      calib::ComputeHeadFrame(left.p_receiver_eye, left.covariance_mm2, right.p_receiver_eye,
                              right.covariance_mm2, pupillometer, options);
  io::Json json = estimates::HeadFrameToJson(head, left, right);
  json["left_file"] = left_path;
  json["right_file"] = right_path;
  io::WriteJsonFile(out_path, json);
  PrintResult(args, json, head.Report(), out_path);
  if (!head.pupillometer_consistent) {
    std::cerr << "colocate view head: warning: the calibrated eye separation differs from the "
                 "pupillometer by "
              << head.pupillometer_difference_mm << " mm (tolerance "
              << options.pupillometer_tolerance_mm << " mm)\n";
  }
  return 0;
}

int Simulate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"seed", "N", "random seed (default 1)"},
      {"eye", "left|right", "the eye left open (default left)"},
      {"alignments", "N", "number of alignments (default 12)"},
      {"form", "quaternion|matrix", "rotation columns of ALIGN.csv (default quaternion)"},
      {"tip-noise-mm", "MM", "PHANToM tool tip noise per axis (default 0.5)"},
      {"position-noise-mm", "MM", "head tracker position noise per axis (default 0.8)"},
      {"orientation-noise-deg", "DEG", "head tracker orientation noise per axis (default 0.15)"},
      {"out", "ALIGN.csv", "the simulated alignments"},
      {"truth", "T.json", "optional: the true eye offsets and separation"},
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args,
                       "colocate view simulate --seed N --eye left|right --out ALIGN.csv "
                       "[--truth T.json]",
                       "Simulates view calibration alignments with Fastrak and PHANToM noise.",
                       specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::uint32_t seed = ParseSeed(args, "seed", 1);
  const std::string eye = args.Get("eye", "left");
  if (eye != "left" && eye != "right") {
    throw UsageError("--eye: expected left or right, got '" + eye + "'");
  }
  const std::string form = args.Get("form", "quaternion");
  if (form != "quaternion" && form != "matrix") {
    throw UsageError("--form: expected quaternion or matrix, got '" + form + "'");
  }
  const std::string out_path = args.Required("out");
  sim::ViewSimulationOptions options;
  options.seed = static_cast<unsigned>(seed);
  options.eye = eye == "left" ? sim::EyeSide::kLeft : sim::EyeSide::kRight;
  options.num_alignments = static_cast<int>(args.Integer("alignments", 12));
  if (options.num_alignments < 1) throw UsageError("--alignments: must be >= 1");
  options.tip_noise_mm = args.Number("tip-noise-mm", options.tip_noise_mm);
  options.head_position_noise_mm = args.Number("position-noise-mm", options.head_position_noise_mm);
  options.head_orientation_noise_rad = calib::DegToRad(args.Number("orientation-noise-deg", 0.15));
  const sim::ViewSimulation sim = sim::SimulateViewCalibration(options);
  io::WriteAlignmentsFile(
      out_path, sim.alignments,
      form == "matrix" ? io::RotationForm::kMatrix : io::RotationForm::kQuaternion);
  std::cout << "simulated " << options.num_alignments << " " << eye << "-eye alignments (seed "
            << seed << ")\n";
  if (const auto truth_path = args.Optional("truth")) {
    io::Json truth;
    truth["kind"] = "view_truth";
    truth["seed"] = seed;
    truth["eye"] = eye;
    truth["eye_offset_mm"] = estimates::Vector3ToJson(sim.p_receiver_eye);
    truth["left_eye_offset_mm"] = estimates::Vector3ToJson(sim.p_receiver_left_eye);
    truth["right_eye_offset_mm"] = estimates::Vector3ToJson(sim.p_receiver_right_eye);
    truth["eye_separation_mm"] = (sim.p_receiver_right_eye - sim.p_receiver_left_eye).norm();
    io::WriteJsonFile(*truth_path, truth);
    std::cout << "wrote " << *truth_path << "\n";
  }
  std::cout << "wrote " << out_path << "\n";
  return 0;
}

int DistortionMapCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"kind", "position|orientation", "Figure 5 (head position error) or 6 (orientation)"},
      {"eps-mm", "x,z", "position error of the modelled eyes (default 20,10)"},
      {"angle-deg", "DEG", "orientation error (default 10, as in Figure 6)"},
      {"eye-height-mm", "MM", "eyes' distance from the screen (default 600)"},
      {"separation-mm", "MM", "eye separation (default 64)"},
      {"grid", "x0,x1,z0,z1", "grid extent in mm (default -250,250,-250,250)"},
      {"columns", "N", "grid columns (default 11)"},
      {"rows", "N", "grid rows (default 11)"},
      {"out", "MAP.csv", "per grid point: true E, perceived F, |F - E| and the approximation"},
  };
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args,
                       "colocate view distortion-map --kind position|orientation --out MAP.csv",
                       "Writes the data of the paper's Figures 5 and 6: the true grid E and its\n"
                       "perceived counterpart F (equations (2)-(5)), with |F - E| and the\n"
                       "analytic value, (8) for position and (16) for orientation errors.",
                       specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string kind = args.Required("kind");
  if (kind != "position" && kind != "orientation") {
    throw UsageError("--kind: expected position or orientation, got '" + kind + "'");
  }
  const std::string out_path = args.Required("out");
  const double height = args.Number("eye-height-mm", 600.0);
  const double separation = args.Number("separation-mm", 64.0);
  if (!(height > 0.0) || !(separation > 0.0)) {
    throw UsageError("--eye-height-mm and --separation-mm must be positive");
  }
  calib::DistortionGrid grid;
  if (const auto text = args.Optional("grid")) {
    const std::vector<double> g = ParseNumberList(*text, 4, "--grid");
    grid.x_min_mm = g[0];
    grid.x_max_mm = g[1];
    grid.z_min_mm = g[2];
    grid.z_max_mm = g[3];
  }
  grid.columns = static_cast<int>(args.Integer("columns", 11));
  grid.rows = static_cast<int>(args.Integer("rows", 11));
  if (grid.columns < 1 || grid.rows < 1) throw UsageError("--columns and --rows must be >= 1");
  const calib::EyePair eyes = calib::ParallelEyes(0.0, height, separation);
  calib::DistortionMap map;
  Eigen::Vector2d eps(20.0, 10.0);
  double orientation_eps = 0.0;
  if (kind == "position") {
    if (const auto text = args.Optional("eps-mm")) {
      const std::vector<double> e = ParseNumberList(*text, 2, "--eps-mm");
      eps = Eigen::Vector2d(e[0], e[1]);
    }
    map = calib::PositionErrorMap(grid, eyes, eps);
  } else {
    const double angle = calib::DegToRad(args.Number("angle-deg", 10.0));
    orientation_eps = calib::OrientationEpsilon(separation, angle);
    map = calib::OrientationErrorMap(grid, eyes, angle);
  }
  io::CsvWriter writer({"row", "column", "ex_mm", "ez_mm", "fx_mm", "fz_mm", "error_mm",
                        "approx_error_mm", "valid"});
  for (std::size_t i = 0; i < map.desired.size(); ++i) {
    const Eigen::Vector2d& E = map.desired[i];
    const double approx = kind == "position"
                              ? calib::PositionError(E, height, eps)
                              : calib::OrientationErrorApprox(eyes, E, orientation_eps);
    writer.AddRow({static_cast<double>(i / static_cast<std::size_t>(map.columns)),
                   static_cast<double>(i % static_cast<std::size_t>(map.columns)), E.x(), E.y(),
                   map.perceived[i].x(), map.perceived[i].y(), map.error_mm[i], approx,
                   map.valid[i] ? 1.0 : 0.0});
  }
  writer.WriteFile(out_path);
  std::cout << "wrote " << out_path << " (" << map.desired.size() << " grid points)\n";
  return 0;
}

}  // namespace

int RunViewCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << "usage: " << kViewUsage
              << "\n\n  eye             one eye's offset from tool-tip/marker alignments\n"
                 "  head            head frame and eye separation from both eye offsets\n"
                 "  simulate        simulated ALIGN.csv with known truth\n"
                 "  distortion-map  data of Figures 5 and 6 (section 5)\n";
    if (args.empty()) throw UsageError("a subcommand is required");
    return 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "eye") return Eye(rest);
  if (args[0] == "head") return Head(rest);
  if (args[0] == "simulate") return Simulate(rest);
  if (args[0] == "distortion-map") return DistortionMapCommand(rest);
  throw UsageError("unknown subcommand '" + args[0] + "' (eye, head, simulate, distortion-map)");
}

}  // namespace colocate::cli
