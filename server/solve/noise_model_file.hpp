#pragma once

// A workbench's declared device noise (calib::NoiseModel) as a JSON object, the form of a solve's
// `noise` option and of `colocate-server --noise-model FILE.json`: each key optional, the
// per-axis standard deviations tracker_position_mm, tracker_orientation_deg, phantom_tip_mm,
// tip_placement_mm, grid_placement_mm, marker_mm, alignment_angle_deg, residual_distortion_mm
// (degrees at this edge, radians inside). A key not given keeps the base's figure, so a
// workbench's file sets what its devices do and a solve's option overrides it key by key.

#include <string>

#include "calib/solver/noise_model.hpp"
#include "idl/estimates/estimate_json.hpp"

namespace colocate::server {

// `base` with the figures `j` gives. Throws std::invalid_argument "<key_prefix><key>: <reason>"
// for an unknown key or a value that is not a finite number >= 0, and "<where>: <reason>" for
// j not an object or a result that is not a valid model (calib::NoiseModel::IsValid).
calib::NoiseModel NoiseModelFromJson(const estimates::Json& j, const calib::NoiseModel& base,
                                     const std::string& where, const std::string& key_prefix);

// The JSON form (degrees at the edge), as stored in a result's solver_options.
estimates::Json NoiseModelToJson(const calib::NoiseModel& noise);

// Reads FILE.json (at most 64 KiB) into a model over calib::NoiseModel's defaults. Throws
// std::invalid_argument "<path>: ..." naming the key or the reason.
calib::NoiseModel LoadNoiseModel(const std::string& path);

}  // namespace colocate::server
