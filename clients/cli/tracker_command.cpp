// `colocate tracker calibrate|correct|simulate`: magnetic tracker registration and distortion
// correction (paper section 4.3). File formats: clients/io/tracker/tracker_files.hpp.
#include <iostream>
#include <string>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/tracker/acceptance.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/cli/acceptance_output.hpp"
#include "clients/cli/commands.hpp"
#include "clients/io/tracker/tracker_files.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"
#include "clients/sim/tracker/tracker_sim_files.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

const char* const kTrackerUsage = "colocate tracker calibrate|correct|simulate [options]";
const char* const kTrackerDescription =
    "Magnetic tracker calibration with a rigid link between the PHANToM stylus and a receiver:\n"
    "  calibrate  registration (X_phantom_transmitter, X_stylus_receiver) from the near-source\n"
    "             samples, then the distortion correction table -> TRACKER.json\n"
    "  correct    applies TRACKER.json to tracker readings -> CORRECTED.csv\n"
    "  simulate   writes a simulated LINK.csv (and its truth)\n"
    "Run 'colocate tracker <subcommand> --help' for the options of each.";

std::vector<calib::Box3> ParseRegions(const std::vector<std::string>& texts) {
  std::vector<calib::Box3> regions;
  for (const std::string& text : texts) {
    const std::vector<double> v = ParseNumberList(text, 6, "--region");
    calib::Box3 box{Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5])};
    if ((box.min_mm.array() > box.max_mm.array()).any()) {
      throw UsageError("--region " + text +
                       ": expected xmin,ymin,zmin,xmax,ymax,zmax with min <= max");
    }
    regions.push_back(box);
  }
  return regions;
}

int RunCalibrate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"samples", "LINK.csv", "rigid-link samples (stylus_* and tracker_* columns)"},
      {"near-mm", "R", "near-source radius around the transmitter, mm (default 300)"},
      {"min-near", "N", "fewest near-source samples accepted (default 20)"},
      {"spacing-mm", "S", "correction grid spacing, mm (default 50)"},
      {"region", "xmin,ymin,zmin,xmax,ymax,zmax",
       "region box(es) of the table, transmitter frame, mm (several after one --region, or "
       "repeated; default: the bounding box of the samples)",
       true},
      {"smoothing", "W",
       "thin-plate smoothing weight relative to one sample (default: chosen by cross-validation "
       "among 0.01, 0.03, 0.1, 0.3, 1 and 3)"},
      {"min-support", "W",
       "samples a node needs in its adjacent cells to be anchored by data (default 2); the "
       "predicted error grows with the distance from such nodes"},
      {"margin-mm", "M",
       "margin around the region boxes with the full correction, in_table 1 (default 50)"},
      {"fade-mm", "F",
       "width beyond the margin over which the correction fades to none (default 100, > 0)"},
      {"holdout-every", "K",
       "every K-th sample is held out of a second table fit and corrected by it: the figure "
       "the acceptance checks (default 3; 0 = no held-out check: written as a candidate, the "
       "in-sample fit saying nothing of the readings between the samples)"},
      {"max-position-rms-mm", "MM",
       "accepted when the held-out corrected position RMS is at most this (default 2.0)"},
      {"max-orientation-rms-deg", "DEG",
       "and the held-out corrected orientation RMS at most this (default 1.0)"},
      {"near-distortion-mm", "MM",
       "the distortion left at the near-source samples (per-axis RMS) declared for the "
       "registration's covariance (default: the table's correction there; 0 = none)"},
      {"near-distortion-deg", "DEG",
       "the same for the orientation (per-axis RMS; default 0, or none with the table's figure)"},
      {"near-distortion-length-mm", "L",
       "the distance over which that distortion decorrelates (default 150)"},
      {"far-field-at-1m-mm", "MM",
       "the workbench's declared far field: the RMS position error at 1 m from the transmitter "
       "(with --far-field-exponent; default none: the range model fitted to the samples, which "
       "near the source hold no far-field signal), used for readings beyond the table"},
      {"far-field-exponent", "N",
       "how that error grows with the range r, as (r / 1 m)^N, 0..8 (a dipole tracker: 4)"},
      {"tracker-position-mm", "MM",
       "declared tracker position noise per axis: weighs the registration's residuals and is "
       "what their chi-square test is against (default 0.76)"},
      {"tracker-orientation-deg", "DEG",
       "declared tracker orientation noise per axis, the same (default 0.15)"},
      {"out", "TRACKER.json", "the calibration file to write"},
      {"json", "", "print the summary as JSON on stdout"},
  };
  const Args args(argv, specs);
  if (args.help()) {
    std::cout << FormatHelp(
        "colocate tracker calibrate --samples LINK.csv [--near-mm R] [--spacing-mm S] [--region "
        "xmin,ymin,zmin,xmax,ymax,zmax ...] --out TRACKER.json",
        "Registers the tracker with the PHANToM (X_phantom_transmitter) and finds the rigid link\n"
        "(X_stylus_receiver) from the samples within --near-mm of the transmitter, by Ceres\n"
        "nonlinear least squares from a closed-form hand-eye guess; then fits the distortion\n"
        "correction table over the region boxes. Nothing is written on error.\n"
        "Accepted as the server would (calib/tracker/acceptance.hpp): the corrected position\n"
        "RMS of the held-out samples (every --holdout-every-th, corrected by a table fitted\n"
        "without them) at most --max-position-rms-mm and their orientation RMS at most\n"
        "--max-orientation-rms-deg, and the registration's residuals consistent with the\n"
        "declared --tracker-position-mm and --tracker-orientation-deg (chi-square);\n"
        "TRACKER.json says \"lifecycle\": \"active\" or\n"
        "\"candidate\" with the checks in \"acceptance\".\n"
        "Exit 0 active, 3 written as a candidate (reasons on stderr), 1 bad input or a refused\n"
        "solve, 2 usage.",
        specs);
    return 0;
  }
  const std::string samples_path = args.Required("samples");
  const std::string out_path = args.Required("out");
  calib::TrackerCalibrationOptions options;
  options.registration.near_radius_mm = args.Number("near-mm", options.registration.near_radius_mm);
  options.registration.min_near_samples =
      static_cast<int>(args.Integer("min-near", options.registration.min_near_samples));
  options.table.spacing_mm = args.Number("spacing-mm", options.table.spacing_mm);
  options.choose_smoothing = !args.Has("smoothing");
  options.table.smoothing = args.Number("smoothing", options.table.smoothing);
  options.table.min_node_support = args.Number("min-support", options.table.min_node_support);
  options.table.margin_mm = args.Number("margin-mm", options.table.margin_mm);
  options.table.fade_mm = args.Number("fade-mm", options.table.fade_mm);
  // Region boxes: "--region A --region B" and "--region A B" (the issue's form) both work.
  std::vector<std::string> boxes = args.All("region");
  if (!args.positional().empty() && boxes.empty()) {
    throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  }
  boxes.insert(boxes.end(), args.positional().begin(), args.positional().end());
  options.table.regions = ParseRegions(boxes);
  if (!(options.registration.near_radius_mm > 0)) throw UsageError("--near-mm must be positive");
  if (!(options.table.spacing_mm > 0)) throw UsageError("--spacing-mm must be positive");
  const long holdout_every = args.Integer("holdout-every", options.holdout_every);
  if (holdout_every < 0 || holdout_every == 1 || holdout_every > 1'000'000) {
    throw UsageError("--holdout-every: expected 0 (no held-out check) or 2..1000000, got " +
                     std::to_string(holdout_every));
  }
  options.holdout_every = static_cast<int>(holdout_every);
  calib::NearSourceDistortion& near = options.registration.near_distortion;
  if (args.Has("near-distortion-mm") || args.Has("near-distortion-deg")) {
    options.near_distortion_from_table = false;
    near.position_mm = args.Number("near-distortion-mm", 0.0);
    near.rotation_rad = calib::DegToRad(args.Number("near-distortion-deg", 0.0));
    if (!(near.position_mm >= 0) || !(near.rotation_rad >= 0)) {
      throw UsageError("--near-distortion-mm and --near-distortion-deg must be numbers >= 0");
    }
  }
  near.correlation_length_mm = args.Number("near-distortion-length-mm", near.correlation_length_mm);
  if (!(near.correlation_length_mm > 0)) {
    throw UsageError("--near-distortion-length-mm must be a positive number of mm");
  }
  if (args.Has("far-field-at-1m-mm") != args.Has("far-field-exponent")) {
    throw UsageError("--far-field-at-1m-mm and --far-field-exponent go together");
  }
  if (args.Has("far-field-at-1m-mm")) {
    options.table.declared_range_error = {args.Number("far-field-at-1m-mm", 0.0),
                                          args.Number("far-field-exponent", 0.0)};
    if (!(options.table.declared_range_error.at_1m_mm > 0)) {
      throw UsageError("--far-field-at-1m-mm must be a positive number of mm");
    }
    const double n = options.table.declared_range_error.exponent;
    if (!(n >= 0 && n <= 8)) throw UsageError("--far-field-exponent must be a number in [0, 8]");
  }
  calib::TrackerAcceptanceLimits limits;
  limits.max_position_rms_mm = args.Number("max-position-rms-mm", limits.max_position_rms_mm);
  if (!(limits.max_position_rms_mm > 0)) {
    throw UsageError("--max-position-rms-mm must be a positive number of mm");
  }
  limits.max_orientation_rms_rad = calib::DegToRad(
      args.Number("max-orientation-rms-deg", calib::RadToDeg(limits.max_orientation_rms_rad)));
  if (!(limits.max_orientation_rms_rad > 0)) {
    throw UsageError("--max-orientation-rms-deg must be a positive number of degrees");
  }

  const calib::NoiseModel noise = NoiseFromArgs(args);
  if (!(noise.tracker_position_mm > 0) || !(noise.tracker_orientation_rad > 0)) {
    throw UsageError(
        "--tracker-position-mm and --tracker-orientation-deg must be > 0: they weigh the "
        "registration's residuals");
  }
  options.registration.position_sigma_mm = noise.tracker_position_mm;
  options.registration.orientation_sigma_rad = noise.tracker_orientation_rad;

  const std::vector<calib::LinkSample> samples = io::ReadLinkSamplesFile(samples_path);
  const calib::TrackerCalibration calibration = calib::CalibrateTracker(samples, options);
  io::Json json = estimates::TrackerCalibrationToJson(calibration, options);
  const calib::AcceptanceVerdict verdict =
      calib::AcceptTrackerCalibration(calibration, options.holdout_every, noise, limits);
  MarkLifecycle(json, verdict);
  io::WriteJsonFile(out_path, json);
  if (args.Has("json")) {
    io::Json summary = json;
    summary["table"].erase("nodes");
    std::cout << summary.dump(2) << "\n";
  } else {
    std::cout << calibration.ToString() << "wrote " << out_path << "\n";
  }
  return ExitCodeFor(verdict);
}

int RunCorrect(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"calibration", "TRACKER.json", "the calibration from 'colocate tracker calibrate'"},
      {"poses", "RAW.csv", "tracker readings (tracker_x_mm..tracker_qz columns)"},
      {"frame", "transmitter|phantom",
       "frame of the output poses (default transmitter: X_transmitter_receiver; phantom: "
       "X_phantom_receiver through the registration)"},
      {"out", "CORRECTED.csv", "x_mm,y_mm,z_mm,qw,qx,qy,qz,in_table,predicted_error_mm"},
      {"json", "", "print a summary as JSON (poses, in_table, frame, largest predicted error)"},
  };
  const Args args(argv, specs);
  if (args.help()) {
    std::cout << FormatHelp(
        "colocate tracker correct --calibration TRACKER.json --poses RAW.csv [--frame "
        "transmitter|phantom] --out CORRECTED.csv",
        "Corrects tracker readings with the distortion table by linear tetrahedral\n"
        "interpolation. The correction is continuous: full within the table's margin of its\n"
        "region boxes (in_table 1), fading to none beyond it (in_table 0); outside the grid a\n"
        "reading passes through unchanged (only re-expressed with --frame phantom).\n"
        "predicted_error_mm is the table's predicted position error of the corrected reading.",
        specs);
    return 0;
  }
  RequireNoPositional(args);
  const std::string frame = args.Get("frame", "transmitter");
  if (frame != "transmitter" && frame != "phantom") {
    throw UsageError("--frame: expected 'transmitter' or 'phantom', got '" + frame + "'");
  }
  const std::string calibration_path = args.Required("calibration");
  const std::string poses_path = args.Required("poses");
  const std::string out_path = args.Required("out");
  const estimates::LoadedTrackerCalibration cal = io::ReadTrackerCalibrationFile(calibration_path);
  const std::vector<Eigen::Isometry3d> raw =
      io::ReadTrackerPoses(io::CsvTable::ReadFile(poses_path));
  const calib::CorrectionTableView view = cal.table.View();
  std::vector<io::CorrectedRow> rows;
  rows.reserve(raw.size());
  std::size_t in_table = 0;
  for (const Eigen::Isometry3d& X_transmitter_receiver_measured : raw) {
    if (frame == "phantom") {
      const calib::PhantomFramePose c = calib::CorrectToPhantomFrame(
          view, cal.X_phantom_transmitter, X_transmitter_receiver_measured);
      rows.push_back({c.X_phantom_receiver, c.in_table, c.predicted_error_mm});
    } else {
      const calib::CorrectedPose c =
          view.Correct(X_transmitter_receiver_measured.translation(),
                       Eigen::Quaterniond(X_transmitter_receiver_measured.linear()));
      rows.push_back({calib::MakePose(c.p_transmitter_receiver, c.q_transmitter_receiver),
                      c.in_table, c.predicted_error_mm});
    }
    in_table += rows.back().in_table ? 1 : 0;
  }
  io::WriteCorrectedPosesFile(out_path, rows);
  if (args.Has("json")) {
    double largest = 0.0;
    for (const auto& row : rows) {
      if (std::isfinite(row.predicted_error_mm))
        largest = std::max(largest, row.predicted_error_mm);
    }
    std::cout << io::Json{{"out", out_path},
                          {"frame", frame},
                          {"poses", raw.size()},
                          {"in_table", in_table},
                          {"beyond_table", raw.size() - in_table},
                          {"max_predicted_error_mm", largest}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::cout << "corrected " << in_table << " of " << raw.size() << " poses ("
            << raw.size() - in_table << " beyond its regions and margin), frame " << frame
            << "; wrote " << out_path << "\n";
  return 0;
}

int RunSimulate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"seed", "N", "seed of the simulated workbench and samples (positive integer)"},
      {"sample-seed", "M",
       "seed of the samples and noise only (default: derived from --seed); a new M gives "
       "held-out data of the same workbench"},
      {"out-samples", "LINK.csv", "the rigid-link samples to write"},
      {"truth", "TRUTH.json", "also write the known truth"},
      {"near-count", "N", "near-source samples (default 300)"},
      {"interaction-count", "N", "samples in the interaction region (default 2500)"},
      {"head-count", "N", "samples at head level (default 2500)"},
  };
  const Args args(argv, specs);
  if (args.help()) {
    std::cout << FormatHelp(
        "colocate tracker simulate --seed N --out-samples LINK.csv [--truth TRUTH.json]",
        "Simulates a Fastrak-like tracker (noise 0.8 mm / 0.15 deg RMS, distortion growing with\n"
        "the fourth power of the distance plus a metal object) rigidly linked to a calibrated\n"
        "PHANToM (residual error 0.3 mm). The CSV has a `region` column (near, interaction,\n"
        "head) that calibrate ignores.",
        specs);
    return 0;
  }
  RequireNoPositional(args);
  sim::TrackerSimOptions options;
  const long seed = args.Integer("seed", -1);
  if (!args.Has("seed")) throw UsageError("--seed is required");
  if (seed <= 0 || seed > 4294967295L)
    throw UsageError("--seed: expected a positive 32-bit integer");
  options.seed = static_cast<std::uint32_t>(seed);
  const long sample_seed = args.Integer("sample-seed", 0);
  if (sample_seed < 0 || sample_seed > 4294967295L) {
    throw UsageError("--sample-seed: expected a positive 32-bit integer");
  }
  options.sample_seed = static_cast<std::uint32_t>(sample_seed);
  auto count = [&](const char* name, int fallback) {
    const long n = args.Integer(name, fallback);
    if (n < 0 || n > 10'000'000) throw UsageError(std::string("--") + name + ": expected 0..1e7");
    return static_cast<int>(n);
  };
  options.near_samples = count("near-count", options.near_samples);
  options.interaction_samples = count("interaction-count", options.interaction_samples);
  options.head_samples = count("head-count", options.head_samples);
  const std::string out_path = args.Required("out-samples");
  const sim::TrackerSimulation simulation = sim::SimulateTracker(options);
  sim::WriteLinkSamplesFile(out_path, simulation.samples);
  std::cout << "wrote " << simulation.samples.size() << " samples to " << out_path << "\n";
  if (const auto truth_path = args.Optional("truth")) {
    io::WriteJsonFile(*truth_path, sim::TrackerTruthToJson(simulation.truth, options));
    std::cout << "wrote the truth to " << *truth_path << "\n";
  }
  return 0;
}

}  // namespace

int RunTrackerCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    (args.empty() ? std::cerr : std::cout) << "usage: " << kTrackerUsage << "\n\n"
                                           << kTrackerDescription << "\n";
    return args.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "calibrate") return RunCalibrate(rest);
  if (args[0] == "correct") return RunCorrect(rest);
  if (args[0] == "simulate") return RunSimulate(rest);
  throw UsageError("unknown subcommand '" + args[0] +
                   "' (expected calibrate, correct or simulate)");
}

}  // namespace colocate::cli
