#pragma once

// How the offline calibrate commands act on a stage's verdict (issue 12): the file they write
// says "lifecycle": "active" or "candidate" with the checks, and the exit code says it too
// (0 active, 3 written only as a candidate with the reasons on stderr), exactly as the server
// would activate or keep the same result.

#include <iostream>
#include <string>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/solver/acceptance.hpp"
#include "calib/solver/noise_model.hpp"
#include "idl/cli/args.hpp"
#include "idl/estimates/phantom_estimates.hpp"

namespace colocate::cli {

// The declared noise a command's acceptance tests against; defaults as calib::NoiseModel.
inline std::vector<OptionSpec> NoiseOptions(bool eye) {
  std::vector<OptionSpec> specs = {
      {"tracker-position-mm", "MM", "declared tracker position noise per axis (default 0.76)"},
      {"tracker-orientation-deg", "DEG",
       "declared tracker orientation noise per axis (default 0.15)"},
  };
  if (eye) {
    specs.push_back({"phantom-tip-mm", "MM", "declared PHANToM tip noise per axis (default 0.6)"});
    specs.push_back({"marker-mm", "MM", "declared screen marker noise per axis (default 0.3)"});
    specs.push_back(
        {"alignment-angle-deg", "DEG", "declared aim of the eye per axis (default 0.029)"});
  } else {
    specs.push_back(
        {"tip-placement-mm", "MM", "declared tip wobble in the divot per axis (default 0.2)"});
    specs.push_back(
        {"marker-mm", "MM", "declared error of a touched point per axis (default 0.3)"});
    specs.push_back({"residual-distortion-mm", "MM",
                     "declared tracker distortion left after correction, per axis, correlated "
                     "over about 80 mm: added to the offset's covariance (default 0; at most the "
                     "tracker stage's held-out RMS)"});
  }
  return specs;
}

inline calib::NoiseModel NoiseFromArgs(const Args& args) {
  calib::NoiseModel noise;
  noise.tracker_position_mm = args.Number("tracker-position-mm", noise.tracker_position_mm);
  noise.tracker_orientation_rad = calib::DegToRad(
      args.Number("tracker-orientation-deg", calib::RadToDeg(noise.tracker_orientation_rad)));
  noise.tip_placement_mm = args.Number("tip-placement-mm", noise.tip_placement_mm);
  noise.phantom_tip_mm = args.Number("phantom-tip-mm", noise.phantom_tip_mm);
  noise.marker_mm = args.Number("marker-mm", noise.marker_mm);
  noise.residual_distortion_mm =
      args.Number("residual-distortion-mm", noise.residual_distortion_mm);
  noise.alignment_angle_rad = calib::DegToRad(
      args.Number("alignment-angle-deg", calib::RadToDeg(noise.alignment_angle_rad)));
  std::string why;
  if (!noise.IsValid(&why)) throw UsageError("noise: " + why);
  return noise;
}

// NoiseFromArgs for the registrations by touch (screen, world): the touches' error is
// phantom_tip_mm and marker_mm together, so one of them must be positive.
inline calib::NoiseModel TouchNoiseFromArgs(const Args& args) {
  const calib::NoiseModel noise = NoiseFromArgs(args);
  if (!(noise.phantom_tip_mm > 0.0 || noise.marker_mm > 0.0)) {
    throw UsageError("--phantom-tip-mm, --marker-mm: one must be > 0 (the touches' error)");
  }
  return noise;
}

// Adds "lifecycle" and "acceptance" to the result form.
inline void MarkLifecycle(estimates::Json& result, const calib::AcceptanceVerdict& verdict) {
  result["lifecycle"] = verdict.accepted() ? "active" : "candidate";
  result["acceptance"] = estimates::AcceptanceVerdictToJson(verdict);
}

// 0 when accepted; else prints "candidate: <reasons>" on stderr and returns 3.
inline int ExitCodeFor(const calib::AcceptanceVerdict& verdict) {
  if (verdict.accepted()) return 0;
  std::cerr << "candidate: " << verdict.Reasons() << "\n";
  return 3;
}

}  // namespace colocate::cli
