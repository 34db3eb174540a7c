#pragma once

#include <map>
#include <string>
#include <vector>

#include "calib/phantom/grid_sample.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "calib/phantom/validation.hpp"
#include "clients/io/json_file.hpp"

namespace colocate::io {

// SAMPLES.csv: a header, then one row per probe placement. Columns are found by name, unknown
// columns are ignored:
//   grid                   1, 2, ... (grid 1 defines the reference frame)
//   qx_mm, qy_mm, qz_mm    the grid point in its grid's frame
//   psi1_rad ... psi6_rad  joint readings as the device reports them (psi3 per MODEL.json joint3)
// Returns the readings unconverted. Throws std::runtime_error naming the line and column for a
// missing column, a wrong column count, a non-number, NaN or a grid below 1.
std::vector<calib::GridSample> ReadGridSamples(const std::string& path);
void WriteGridSamples(const std::string& path, const std::vector<calib::GridSample>& samples);

// MODEL.json:
//   {"joint3": "relative" | "absolute",
//    "links": [{"j": 0, "d_mm": .., "a_mm": .., "alpha_deg": .., "beta_deg": .., "gamma_deg": ..,
//               "estimate": ["d", "a", "alpha", "gamma"]}, ... eight rows, j = 0..7]}
// `estimate` lists the entries the full mode may estimate. Unknown keys, a missing or repeated
// row, a non-finite number or an unknown entry name are errors naming the place.
calib::PhantomModel ParsePhantomModel(const Json& json, const std::string& where);
calib::PhantomModel ReadPhantomModel(const std::string& path);
Json PhantomModelToJson(const calib::PhantomModel& model);

// The calibrated table and grid poses read back from RESULT.json (or a MODEL.json, which has
// no grid poses: only grid 1 is then known).
struct PhantomParameters {
  calib::PhantomModel model;                    // the estimated table
  std::map<int, Eigen::Isometry3d> grid_poses;  // X_grid1_grid, grid 1 = identity
};
PhantomParameters ReadPhantomParameters(const std::string& path);

// Everything one `colocate phantom calibrate` produced, as RESULT.json. The table is in the
// MODEL.json form (so a result can seed a later calibration); the rest are reports.
Json PhantomResultToJson(const calib::PhantomModel& model,
                         const calib::ValidatedCalibration& result,
                         const calib::PhantomCalibrationOptions& options);

Json MetricsToJson(const calib::ErrorMetrics& metrics);

}  // namespace colocate::io
