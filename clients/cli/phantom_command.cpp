// `colocate phantom calibrate | predict | simulate`: the PHANToM kinematic calibration.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "calib/phantom/validation.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/phantom_report.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/phantom/phantom_files.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

const char* kPhantomUsage =
    "colocate phantom <calibrate|predict|simulate> [options]   (--help after a subcommand)";

std::vector<calib::GridSample> ToTableConvention(std::vector<calib::GridSample> samples,
                                                 calib::Joint3Convention joint3) {
  for (auto& s : samples) s.psi_rad = calib::ToTableJointAngles(s.psi_rad, joint3);
  return samples;
}

int Calibrate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"model", "MODEL.json", "nominal kinematic model (Table 2 form, degrees and mm)"},
      {"samples", "SAMPLES.csv", "grid samples: grid, qx_mm, qy_mm, qz_mm, psi1_rad..psi6_rad"},
      {"mode", "offsets|full", "entries to estimate (default full)"},
      {"validate", "every-third|kfold:K", "hold samples out for validation (default none)"},
      {"loss", "huber:S|cauchy:S", "robust loss with scale S in mm (default none)"},
      {"on-unidentifiable", "fix|refuse", "fix (default) or refuse unidentifiable entries"},
      {"condition-warning", "N", "warn above this condition number (default 100)"},
      {"condition-limit", "N", "a candidate above this condition number (default 200)"},
      {"grid-placement-mm", "MM", "per-axis noise of the probe on a grid point (default 0.41)"},
      {"max-tip-std-dev-mm", "MM",
       "a candidate when the predicted tip sigma over the sampled poses exceeds this (default 1)"},
      {"out", "RESULT.json", "where to write the result (atomically)"},
      {"json", "", "print a JSON summary on stdout instead of the table"},
  };
  const Args args(argv, specs);
  if (args.help()) {
    std::cout << FormatHelp(
        "colocate phantom calibrate --model MODEL.json --samples SAMPLES.csv --mode offsets|full "
        "[--validate every-third|kfold:K] [--loss huber:1.0] --out RESULT.json",
        "Estimates the PHANToM's kinematic table by nonlinear least squares from probe tips\n"
        "held on grid points (paper section 4.2, equation (1)). Grid 1 defines the reference\n"
        "frame; every further grid's pose is estimated too. Prints nominal, offsets and full\n"
        "errors side by side (Figure 7). The result is accepted as the server would accept it\n"
        "(calib/phantom/acceptance.hpp): held-out residuals consistent with the placement\n"
        "noise, held-out RMS within 2 mm, the predicted tip uncertainty, the condition number\n"
        "and plausible lengths and twists; RESULT.json says \"lifecycle\": \"active\" or\n"
        "\"candidate\" with the reasons. Exit 0 accepted, 3 written only as a candidate (the\n"
        "reasons on stderr; always without --validate: nothing was held out), 1 bad input\n"
        "(nothing written), 2 usage error.",
        specs);
    return 0;
  }
  const std::string out_path = args.Required("out");
  // Options first: a bad value is a usage error (exit 2) whatever the files hold.
  calib::PhantomCalibrationOptions options;
  calib::ValidationScheme scheme;
  auto usage = [](const char* option, auto parse) {
    try {
      return parse();
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--") + option + ": " + e.what());
    }
  };
  options.mode =
      usage("mode", [&] { return calib::CalibrationModeFromString(args.Get("mode", "full")); });
  options.loss = usage("loss", [&] { return calib::ParseRobustLoss(args.Get("loss", "none")); });
  scheme = usage("validate",
                 [&] { return calib::ValidationSchemeFromString(args.Get("validate", "none")); });
  calib::PhantomAcceptanceOptions acceptance_options;
  acceptance_options.condition_limit =
      args.Number("condition-limit", acceptance_options.condition_limit);
  acceptance_options.grid_placement_mm =
      args.Number("grid-placement-mm", acceptance_options.grid_placement_mm);
  acceptance_options.max_tip_std_dev_mm =
      args.Number("max-tip-std-dev-mm", acceptance_options.max_tip_std_dev_mm);
  std::string why;
  if (!acceptance_options.IsValid(&why)) {
    // The option as the user typed it: grid_placement_mm -> --grid-placement-mm.
    std::string option = why.substr(0, why.find(':'));
    std::replace(option.begin(), option.end(), '_', '-');
    throw UsageError("--" + option + why.substr(why.find(':')));
  }

  const calib::PhantomModel model = io::ReadPhantomModel(args.Required("model"));
  const auto samples =
      ToTableConvention(io::ReadGridSamples(args.Required("samples")), model.joint3);
  options.condition_warning = args.Number("condition-warning", options.condition_warning);
  const std::string policy = args.Get("on-unidentifiable", "fix");
  if (policy != "fix" && policy != "refuse") {
    throw UsageError("--on-unidentifiable: '" + policy + "' is not fix or refuse");
  }
  options.on_unidentifiable =
      policy == "fix" ? calib::UnidentifiablePolicy::kFix : calib::UnidentifiablePolicy::kRefuse;

  const auto fits = CalibrateBothModes(model, samples, options, scheme);
  const calib::ValidatedCalibration& chosen = fits.at(options.mode);
  const calib::PhantomAcceptance acceptance =
      calib::AcceptPhantomCalibration(model, samples, chosen, acceptance_options);
  io::Json result = estimates::PhantomResultToJson(model, chosen, options);
  result["lifecycle"] = acceptance.accepted() ? "active" : "candidate";
  result["acceptance"] = estimates::PhantomAcceptanceToJson(acceptance);
  io::WriteJsonFile(out_path, result);

  if (args.Has("json")) {
    io::Json summary = {{"out", out_path},
                        {"mode", calib::ToString(options.mode)},
                        {"samples", samples.size()},
                        {"metrics", result.at("metrics")},
                        {"validation", result.at("validation")},
                        {"condition_number", chosen.fit.observability.condition_number},
                        {"warnings", chosen.fit.warnings},
                        {"outliers", result.at("outliers")},
                        {"fixed_unidentifiable", chosen.fit.fixed_unidentifiable},
                        {"lifecycle", result.at("lifecycle")},
                        {"acceptance", result.at("acceptance")}};
    for (const auto& [mode, fit] : fits) {
      summary["comparison"][calib::ToString(mode)] = {
          {"fitted", estimates::MetricsToJson(fit.fit.calibrated)},
          {"held_out", estimates::MetricsToJson(fit.validation.calibrated)},
          {"condition_number", fit.fit.observability.condition_number}};
    }
    summary["comparison"]["nominal"] = {
        {"fitted", estimates::MetricsToJson(chosen.fit.nominal)},
        {"held_out", estimates::MetricsToJson(chosen.validation.nominal)}};
    std::cout << summary.dump(2) << "\n";
  } else {
    PrintPhantomComparison(std::cout, samples, model, fits, options.mode);
    std::printf("\n%s residuals %s; tip sigma over the sampled poses %.2f mm\n",
                acceptance.heldout ? "held-out" : "fitted",
                acceptance.residual_test.ToString().c_str(), acceptance.tip_std_dev_mm);
    std::cout << "wrote " << out_path << " (" << (acceptance.accepted() ? "active" : "candidate")
              << ")\n";
  }
  for (const auto& w : chosen.fit.warnings) std::cerr << "warning: " << w << "\n";
  if (!acceptance.accepted()) {
    std::cerr << "candidate: " << acceptance.Reasons() << "\n";
    return 3;
  }
  return 0;
}

int Predict(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"params", "RESULT.json", "a calibration result (or a MODEL.json: grid 1 only)"},
      {"samples", "SAMPLES.csv", "rows with grid and psi1_rad..psi6_rad (q columns ignored)"},
      {"out", "PRED.csv", "tip of each row in its grid's frame: x_mm, y_mm, z_mm"},
      {"json", "", "print the predictions as JSON too (grid and tip_mm of each row)"},
  };
  const Args args(argv, specs);
  if (args.help()) {
    std::cout << FormatHelp(
        "colocate phantom predict --params RESULT.json --samples SAMPLES.csv "
        "--out PRED.csv",
        "Predicts the probe tip of each row from its joint readings, in the "
        "frame of that row's grid.",
        specs);
    return 0;
  }
  const std::string out_path = args.Required("out");
  const estimates::PhantomParameters params = io::ReadPhantomParameters(args.Required("params"));
  const std::string samples_path = args.Required("samples");
  const io::CsvTable table = io::CsvTable::ReadFile(samples_path);
  table.RequireColumns(
      {"grid", "psi1_rad", "psi2_rad", "psi3_rad", "psi4_rad", "psi5_rad", "psi6_rad"});
  io::CsvWriter writer({"x_mm", "y_mm", "z_mm"});
  io::Json predictions = io::Json::array();
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    calib::JointAngles readings;
    for (int j = 0; j < calib::kJointCount; ++j) {
      readings[j] = table.Number(row, "psi" + std::to_string(j + 1) + "_rad");
    }
    const long grid = table.Integer(row, "grid");
    const auto pose = params.grid_poses.find(static_cast<int>(grid));
    if (pose == params.grid_poses.end()) {
      throw std::runtime_error(table.Where(row) + ", column 'grid': grid " + std::to_string(grid) +
                               " has no pose in " + args.Required("params"));
    }
    const Eigen::Vector3d p_grid1 = calib::TipPosition(
        params.model.table, calib::ToTableJointAngles(readings, params.model.joint3));
    const Eigen::Vector3d p_grid = pose->second.inverse() * p_grid1;
    writer.AddRow({p_grid.x(), p_grid.y(), p_grid.z()});
    predictions.push_back({{"line", table.LineNumber(row)},
                           {"grid", grid},
                           {"tip_mm", {p_grid.x(), p_grid.y(), p_grid.z()}}});
  }
  writer.WriteFile(out_path);
  if (args.Has("json")) {
    std::cout << io::Json{{"out", out_path}, {"predictions", predictions}}.dump(2) << "\n";
  } else {
    std::cout << "wrote " << table.row_count() << " predictions to " << out_path << "\n";
  }
  return 0;
}

io::Json TruthToJson(const sim::SimulatedPhantomData& data, const sim::PhantomSimulatorOptions& o) {
  calib::PhantomModel truth = data.model;
  truth.table = data.truth;
  io::Json grids = io::Json::array();
  for (const auto& [id, X] : data.true_grid_poses) {
    grids.push_back({{"grid", id}, {"X_grid1_grid", estimates::PoseToJson(X)}});
  }
  return {{"kind", "phantom"}, {"description", "simulated truth"},
          {"seed", o.seed},    {"model", estimates::PhantomModelToJson(truth)},
          {"grids", grids},    {"unreachable_points", data.unreachable_points}};
}

int Simulate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"seed", "N", "random seed (default 1)"},
      {"out-model", "MODEL.json", "the nominal model a user would start from"},
      {"out-samples", "SAMPLES.csv", "the simulated grid samples"},
      {"truth", "TRUTH.json", "the true table and grid poses (a RESULT.json-like file)"},
      {"joint3", "relative|absolute",
       "how the simulated device reports joint 3 (default "
       "relative)"},
      {"bench-only", "", "leave out the second, perpendicular grid"},
      {"noise-mean-mm", "MM", "mean probe placement error (default 0.5)"},
      {"noise-sd-mm", "MM", "spread of the placement error (default 0.5)"},
  };
  const Args args(argv, specs);
  if (args.help()) {
    std::cout << FormatHelp(
        "colocate phantom simulate --seed N --out-model MODEL.json --out-samples SAMPLES.csv "
        "[--truth TRUTH.json]",
        "Simulates a PHANToM 3.0L with seeded kinematic errors over a bench tilted by 40 deg:\n"
        "an 8 x 5 grid at 127 mm (unreachable points left out) and a nearly perpendicular\n"
        "grid of 20 points, random probe orientations, placement error 0.5 +- 0.5 mm.",
        specs);
    return 0;
  }
  sim::PhantomSimulatorOptions options;
  const std::uint32_t seed = ParseSeed(args, "seed", 1);
  options.seed = seed;
  options.second_grid = !args.Has("bench-only");
  options.noise_mean_mm = args.Number("noise-mean-mm", options.noise_mean_mm);
  options.noise_sd_mm = args.Number("noise-sd-mm", options.noise_sd_mm);
  const std::string joint3 = args.Get("joint3", "relative");
  if (joint3 != "relative" && joint3 != "absolute") {
    throw UsageError("--joint3: '" + joint3 + "' is not relative or absolute");
  }
  options.joint3 = joint3 == "absolute" ? calib::Joint3Convention::kAbsolute
                                        : calib::Joint3Convention::kRelative;
  const std::string model_path = args.Required("out-model");
  const std::string samples_path = args.Required("out-samples");
  const sim::PhantomSimulator simulator(options);
  const auto& data = simulator.data();
  io::WriteJsonFile(model_path, estimates::PhantomModelToJson(data.model));
  io::WriteGridSamples(samples_path, data.samples);
  if (const auto truth = args.Optional("truth"))
    io::WriteJsonFile(*truth, TruthToJson(data, options));
  std::cout << "simulated " << data.samples.size() << " samples (" << data.unreachable_points
            << " grid points unreachable) -> " << samples_path << ", model -> " << model_path
            << "\n";
  return 0;
}

}  // namespace

int RunPhantomCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    (args.empty() ? std::cerr : std::cout)
        << "usage: " << kPhantomUsage << "\n\n"
        << "  calibrate  estimate the kinematic table from grid samples\n"
        << "  predict    tip positions from joint readings with a calibrated table\n"
        << "  simulate   write a simulated data set with known truth\n";
    return args.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "calibrate") return Calibrate(rest);
  if (args[0] == "predict") return Predict(rest);
  if (args[0] == "simulate") return Simulate(rest);
  throw UsageError("unknown subcommand '" + args[0] + "' (calibrate, predict, simulate)");
}

}  // namespace colocate::cli
