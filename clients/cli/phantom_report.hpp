#pragma once

#include <map>
#include <ostream>
#include <vector>

#include "calib/phantom/validation.hpp"

namespace colocate::cli {

// Prints the Figure 7 comparison of a PHANToM calibration: nominal, offsets and full errors
// side by side (fitted and held-out samples, condition numbers), then every sample's error.
// `fits` holds both modes; `chosen` is the one written as the result.
void PrintPhantomComparison(
    std::ostream& out, const std::vector<calib::GridSample>& samples,
    const calib::PhantomModel& model,
    const std::map<calib::CalibrationMode, calib::ValidatedCalibration>& fits,
    calib::CalibrationMode chosen, bool per_sample = true);

// Fits both modes (offsets and full) with the same options and validation; covariance only for
// `options.mode`.
std::map<calib::CalibrationMode, calib::ValidatedCalibration> CalibrateBothModes(
    const calib::PhantomModel& model, const std::vector<calib::GridSample>& samples,
    const calib::PhantomCalibrationOptions& options, const calib::ValidationScheme& scheme);

// Fixed-point formatting for tables: width and decimals.
std::string Fixed(double value, int width = 9, int precision = 2);

}  // namespace colocate::cli
