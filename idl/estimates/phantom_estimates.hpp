#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "calib/phantom/acceptance.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "calib/phantom/validation.hpp"
#include "idl/estimates/estimate_json.hpp"

// The PHANToM's stored forms: MODEL.json (the kinematic table, also what the server stores as a
// PHANToM result's estimate) and RESULT.json (everything `colocate phantom calibrate` produced).
// Both carry "version" (estimate_json.hpp).
namespace colocate::estimates {

// MODEL.json:
//   {"joint3": "relative" | "absolute",
//    "links": [{"j": 0, "d_mm": .., "a_mm": .., "alpha_deg": .., "beta_deg": .., "gamma_deg": ..,
//               "estimate": ["d", "a", "alpha", "gamma"]}, ... eight rows, j = 0..7]}
// `estimate` lists the entries the full mode may estimate. Unknown keys, a missing or repeated
// row, a non-finite number or an unknown entry name are errors naming the place.
calib::PhantomModel ParsePhantomModel(const Json& json, const std::string& where);
Json PhantomModelToJson(const calib::PhantomModel& model);

// The calibrated table and grid poses read back from a result form (or a MODEL.json form, which
// has no grid poses: only grid 1 is then known).
struct PhantomParameters {
  calib::PhantomModel model;                    // the estimated table
  std::map<int, Eigen::Isometry3d> grid_poses;  // X_grid1_grid, grid 1 = identity
};
PhantomParameters PhantomParametersFromJson(const Json& json, const std::string& where);

// Everything one `colocate phantom calibrate` produced, as RESULT.json. The table is in the
// MODEL.json form (so a result can seed a later calibration); the rest are reports.
Json PhantomResultToJson(const calib::PhantomModel& model,
                         const calib::ValidatedCalibration& result,
                         const calib::PhantomCalibrationOptions& options);

// A PHANToM result's uncertainty as the server stores it:
//   {"std_dev": RESULT.json's std_dev rows,
//    "covariance": {"entries": ["d0", ...], "indices": [0, ...],
//                   "matrix_mm_rad": [[...], ...]}}   (mm^2, mm rad, rad^2: the table's units)
// the covariance of the estimated entries (PhantomCalibrationSummary::covariance, table indices
// ascending); "covariance" is absent when the fit has none. What chains the table's error into
// the stages that use its poses (the tracker's registration).
Json PhantomUncertaintyToJson(const Json& std_dev, const calib::PhantomCalibrationSummary& fit);

// The array under object[key] as table indices (calib::DhhIndex): integers in 0..26, ascending,
// none repeated (empty allowed). Throws std::runtime_error "<where>.<key>: ..." otherwise.
std::vector<int> RequireTableIndices(const Json& object, const std::string& key,
                                     const std::string& where);

struct PhantomParameterCovariance {
  std::vector<int> indices;  // table indices (calib::DhhIndex), ascending
  Eigen::MatrixXd matrix;    // mm^2, mm rad, rad^2; symmetric, rows and columns as indices
};
// The covariance stored in `uncertainty`; nullopt for a result without one (stored before it was,
// as the bare std_dev array, or from a fit without a covariance). Throws std::runtime_error
// naming `where` and the field for a malformed one (an index outside the table or repeated, a
// matrix of another size, non-finite or not symmetric).
std::optional<PhantomParameterCovariance> PhantomCovarianceFromUncertainty(
    const Json& uncertainty, const std::string& where);

Json MetricsToJson(const calib::ErrorMetrics& metrics);

// A stage's verdict (calib/solver/acceptance.hpp) as the offline commands write it beside their
// result: {"accepted", "chi2_per_dof", "chi2_critical_per_dof", "dof", "checks": [{"name",
// "value", "limit", "passed", "reason"}]}.
Json AcceptanceVerdictToJson(const calib::AcceptanceVerdict& verdict);

// The PHANToM's verdict (calib/phantom/acceptance.hpp) as stored with a result and written to
// RESULT.json: AcceptanceVerdictToJson's keys and "heldout", "outliers", "tip_std_dev_mm",
// "tip_std_dev_max_mm".
Json PhantomAcceptanceToJson(const calib::PhantomAcceptance& acceptance);

}  // namespace colocate::estimates
