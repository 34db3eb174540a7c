#pragma once

// A workbench's viewing geometry for the predicted colocation error (`colocate-server
// --viewing-geometry FILE.json`): where its users' heads and the PHANToM's tips are, in the
// screen frame, read from a JSON object whose keys are all optional (the default of each is
// calib::ColocationGeometry's, a seated user of the paper's workbench) and whose unknown keys are
// refused:
//
//   p_screen_head_mm     [x, y, z]  the centre of the heads (the point between the eyes), mm
//   head_half_extent_mm  [x, y, z]  heads drawn uniformly within +- this of the centre, mm
//   head_tilt_deg        number     heads turned up to this about x and y, degrees (< 90)
//   p_screen_tip_mm      [x, y, z]  the centre of the tips' workspace, mm
//   tip_half_extent_mm   [x, y, z]  tips drawn uniformly within +- this of the centre, mm
//   samples              integer    Monte Carlo draws, 10 .. 1,000,000
//
// The screen is z = 0, the viewer at z > 0; heads and tips must stay in front of the screen and
// heads at least 150 mm beyond the farthest tip (calib::ColocationGeometry::IsValid).
#include <string>

#include "calib/visual/colocation_prediction.hpp"

namespace colocate::server {

// Throws std::invalid_argument "<key>: <reason>" for text that is not a JSON object, an unknown
// key, a value of the wrong type, or a geometry ColocationGeometry::IsValid refuses.
calib::ColocationGeometry ParseViewingGeometry(const std::string& json_text);

// ParseViewingGeometry of the file's contents; the message starts with the path. Throws
// std::invalid_argument when the file cannot be read.
calib::ColocationGeometry LoadViewingGeometry(const std::string& path);

}  // namespace colocate::server
