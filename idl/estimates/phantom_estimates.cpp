#include "idl/estimates/phantom_estimates.hpp"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"

namespace colocate::estimates {
namespace {

using calib::DhhEntry;
using calib::DhhIndex;

// Row keys of MODEL.json per entry: lengths in mm, angles in degrees at this edge.
const char* const kRowKeys[calib::kDhhEntriesPerRow] = {"d_mm", "a_mm", "alpha_deg", "beta_deg",
                                                        "gamma_deg"};

double ToFileUnits(int index, double value) {
  return calib::DhhEntryIsAngle(index) ? calib::RadToDeg(value) : value;
}

Json TableRowsToJson(const calib::DhhParameters& table, const calib::ParameterMask& estimate) {
  Json links = Json::array();
  for (int j = 0; j < calib::kDhhRowCount; ++j) {
    Json row = {{"j", j}};
    Json entries = Json::array();
    for (int e = 0; e < calib::kDhhEntriesPerRow; ++e) {
      const int index = j * calib::kDhhEntriesPerRow + e;
      row[kRowKeys[e]] = ToFileUnits(index, table[index]);
      if (estimate[index]) entries.push_back(calib::DhhEntryKey(static_cast<DhhEntry>(e)));
    }
    row["estimate"] = entries;
    links.push_back(row);
  }
  return links;
}

// `value` as an int, refused naming `field` unless it is a whole number in lo..hi: casting any
// other double to int is undefined (a fuzzed "j": 609388674827 found it).
int WholeNumberIn(double value, int lo, int hi, const std::string& field) {
  if (!(value >= lo && value <= hi) || value != std::floor(value)) {
    throw std::runtime_error(field + ": must be an integer " + std::to_string(lo) + ".." +
                             std::to_string(hi));
  }
  return static_cast<int>(value);
}

}  // namespace

calib::PhantomModel ParsePhantomModel(const Json& json, const std::string& where) {
  RejectUnknownKeys(json, {"version", "joint3", "links", "description"}, where);
  RequireFormVersion(json, where);
  calib::PhantomModel model;
  const std::string joint3 = RequireString(json, "joint3", where);
  if (joint3 == "relative") {
    model.joint3 = calib::Joint3Convention::kRelative;
  } else if (joint3 == "absolute") {
    model.joint3 = calib::Joint3Convention::kAbsolute;
  } else {
    throw std::runtime_error(where + ".joint3: '" + joint3 +
                             "' is not a convention (relative, absolute)");
  }
  if (!json.contains("links") || !json.at("links").is_array()) {
    throw std::runtime_error(where + ": 'links' must be an array of eight rows (j = 0..7)");
  }
  const Json& links = json.at("links");
  if (links.size() != calib::kDhhRowCount) {
    throw std::runtime_error(where + ".links: " + std::to_string(links.size()) +
                             " rows, expected eight (j = 0..7)");
  }
  std::array<bool, calib::kDhhRowCount> seen{};
  for (std::size_t k = 0; k < links.size(); ++k) {
    const std::string row_where = where + ".links[" + std::to_string(k) + "]";
    const Json& row = links[k];
    RejectUnknownKeys(row, {"j", "d_mm", "a_mm", "alpha_deg", "beta_deg", "gamma_deg", "estimate"},
                      row_where);
    const int j = WholeNumberIn(RequireNumber(row, "j", row_where), 0, calib::kDhhRowCount - 1,
                                row_where + ".j");
    if (seen[j]) throw std::runtime_error(row_where + ".j: row " + std::to_string(j) + " repeated");
    seen[j] = true;
    for (int e = 0; e < calib::kDhhEntriesPerRow; ++e) {
      const int index = j * calib::kDhhEntriesPerRow + e;
      const double value = RequireNumber(row, kRowKeys[e], row_where);
      model.table[index] = calib::DhhEntryIsAngle(index) ? calib::DegToRad(value) : value;
    }
    if (row.contains("estimate")) {
      if (!row.at("estimate").is_array()) {
        throw std::runtime_error(row_where + ".estimate: expected an array of entry names");
      }
      for (const Json& name : row.at("estimate")) {
        if (!name.is_string()) {
          throw std::runtime_error(row_where + ".estimate: entries must be strings");
        }
        try {
          model.full_estimate[DhhIndex(j, calib::DhhEntryFromKey(name.get<std::string>()))] = true;
        } catch (const std::invalid_argument& e) {
          throw std::runtime_error(row_where + ".estimate: " + e.what());
        }
      }
    }
  }
  return model;
}

Json PhantomModelToJson(const calib::PhantomModel& model) {
  return {{"version", kFormVersion},
          {"joint3", model.joint3 == calib::Joint3Convention::kAbsolute ? "absolute" : "relative"},
          {"links", TableRowsToJson(model.table, model.full_estimate)}};
}

PhantomParameters PhantomParametersFromJson(const Json& json, const std::string& path) {
  PhantomParameters out;
  out.grid_poses[1] = Eigen::Isometry3d::Identity();
  if (!json.is_object() || !json.contains("kind")) {
    out.model = ParsePhantomModel(json, path);  // a plain MODEL.json
    return out;
  }
  RequireFormVersion(json, path);
  if (json.at("kind") != "phantom") {
    throw std::runtime_error(path + ": kind '" + json.at("kind").dump() +
                             "' is not a PHANToM calibration result");
  }
  if (!json.contains("model")) throw std::runtime_error(path + ": missing key 'model'");
  out.model = ParsePhantomModel(json.at("model"), path + ".model");
  if (json.contains("grids")) {
    for (const Json& grid : json.at("grids")) {
      const std::string where = path + ".grids";
      const int id = WholeNumberIn(RequireNumber(grid, "grid", where), 0,
                                   std::numeric_limits<int>::max(), where + ".grid");
      if (!grid.contains("X_grid1_grid")) {
        throw std::runtime_error(where + ": missing key 'X_grid1_grid'");
      }
      out.grid_poses[id] = PoseFromJson(grid.at("X_grid1_grid"), where + ".X_grid1_grid");
    }
  }
  return out;
}

Json AcceptanceVerdictToJson(const calib::AcceptanceVerdict& verdict) {
  Json checks = Json::array();
  for (const auto& check : verdict.checks) {
    checks.push_back({{"name", check.name},
                      {"value", check.value},
                      {"limit", check.limit},
                      {"passed", check.passed},
                      {"reason", check.reason}});
  }
  return {{"accepted", verdict.accepted()},
          {"chi2_per_dof", verdict.residual_test.chi2_per_dof},
          {"chi2_critical_per_dof", verdict.residual_test.critical_per_dof},
          {"dof", verdict.residual_test.dof},
          {"checks", checks}};
}

Json PhantomAcceptanceToJson(const calib::PhantomAcceptance& acceptance) {
  Json out = AcceptanceVerdictToJson(acceptance);
  out["heldout"] = acceptance.heldout;
  out["outliers"] = acceptance.outliers;
  out["tip_std_dev_mm"] = acceptance.tip_std_dev_mm;
  out["tip_std_dev_max_mm"] = acceptance.tip_std_dev_max_mm;
  return out;
}

Json PhantomUncertaintyToJson(const Json& std_dev, const calib::PhantomCalibrationSummary& fit) {
  Json uncertainty = {{"std_dev", std_dev}};
  if (fit.covariance_available && !fit.covariance_indices.empty()) {
    Json names = Json::array();
    for (const int index : fit.covariance_indices) names.push_back(calib::DhhParameterName(index));
    uncertainty["covariance"] = {{"entries", names},
                                 {"indices", fit.covariance_indices},
                                 {"matrix_mm_rad", MatrixToJson(fit.covariance)}};
  }
  return uncertainty;
}

std::vector<int> RequireTableIndices(const Json& object, const std::string& key,
                                     const std::string& where) {
  const std::string at = where + "." + key;
  if (!object.is_object() || !object.contains(key) || !object.at(key).is_array()) {
    throw std::runtime_error(at + ": expected an array of table indices");
  }
  std::vector<int> indices;
  for (const Json& index : object.at(key)) {
    const bool in_table = index.is_number_integer() && index.get<std::int64_t>() >= 0 &&
                          index.get<std::int64_t>() < calib::kDhhParameterCount;
    if (!in_table || (!indices.empty() && index.get<int>() <= indices.back())) {
      throw std::runtime_error(at + ": " + index.dump() + " is not a table index (0.." +
                               std::to_string(calib::kDhhParameterCount - 1) +
                               ") after the one before it (ascending, none repeated)");
    }
    indices.push_back(index.get<int>());
  }
  return indices;
}

std::optional<PhantomParameterCovariance> PhantomCovarianceFromUncertainty(
    const Json& uncertainty, const std::string& where) {
  if (!uncertainty.is_object() || !uncertainty.contains("covariance")) return std::nullopt;
  const Json& c = uncertainty.at("covariance");
  const std::string at = where + ".covariance";
  if (!c.is_object()) throw std::runtime_error(at + ": expected an object");
  PhantomParameterCovariance out;
  out.indices = RequireTableIndices(c, "indices", at);
  const int k = static_cast<int>(out.indices.size());
  out.matrix = RequireMatrix(c, "matrix_mm_rad", k, k, at);
  if (k == 0) throw std::runtime_error(at + ".indices: empty (no estimated entry)");
  if (!out.matrix.isApprox(out.matrix.transpose(), 1e-9)) {
    throw std::runtime_error(at + ".matrix_mm_rad: not symmetric");
  }
  // Positive semi-definite, to rounding: a negative variance would turn into NaN standard
  // deviations in every stage the covariance is carried to.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(out.matrix);
  const double floor = -1e-9 * std::max(1.0, eigen.eigenvalues().cwiseAbs().maxCoeff());
  if (eigen.eigenvalues().minCoeff() < floor) {
    throw std::runtime_error(at + ".matrix_mm_rad: not positive semi-definite (eigenvalue " +
                             std::to_string(eigen.eigenvalues().minCoeff()) + ")");
  }
  return out;
}

Json MetricsToJson(const calib::ErrorMetrics& m) {
  return {{"count", m.count}, {"rms_mm", m.rms_mm}, {"mean_mm", m.mean_mm}, {"max_mm", m.max_mm}};
}

Json PhantomResultToJson(const calib::PhantomModel& model,
                         const calib::ValidatedCalibration& result,
                         const calib::PhantomCalibrationOptions& options) {
  const calib::PhantomCalibrationSummary& fit = result.fit;
  calib::PhantomModel estimated = model;
  estimated.table = fit.table;
  Json std_dev = Json::array();
  for (int j = 0; j < calib::kDhhRowCount; ++j) {
    Json row = {{"j", j}};
    for (int e = 0; e < calib::kDhhEntriesPerRow; ++e) {
      const int index = j * calib::kDhhEntriesPerRow + e;
      if (fit.estimated[index]) row[kRowKeys[e]] = ToFileUnits(index, fit.std_dev[index]);
    }
    std_dev.push_back(row);
  }
  Json grids = Json::array();
  for (const auto& [id, X] : fit.grid_poses) {
    grids.push_back({{"grid", id}, {"X_grid1_grid", PoseToJson(X)}});
  }
  Json residuals = Json::array();
  for (const auto& r : fit.residuals) {
    residuals.push_back({{"index", result.training[static_cast<std::size_t>(r.index)]},
                         {"grid", r.grid},
                         {"residual_mm", Vector3ToJson(r.residual_mm)},
                         {"distance_mm", r.distance_mm},
                         {"outlier", r.outlier}});
  }
  Json outliers = Json::array();
  for (const int i : fit.outliers) outliers.push_back(result.training[static_cast<std::size_t>(i)]);
  Json validation = {{"scheme", calib::ToString(result.validation.scheme)}};
  if (result.validation.scheme.kind != calib::ValidationScheme::Kind::kNone) {
    validation["held_out_count"] = result.validation.held_out.size();
    validation["nominal"] = MetricsToJson(result.validation.nominal);
    validation["calibrated"] = MetricsToJson(result.validation.calibrated);
    // Figure 7: each held-out sample's deviation under the nominal and the calibrated table.
    validation["per_sample"] = {{"index", result.validation.held_out},
                                {"nominal_mm", result.validation.nominal_distances_mm},
                                {"calibrated_mm", result.validation.distances_mm}};
    Json folds = Json::array();
    for (const auto& m : result.validation.per_fold) folds.push_back(MetricsToJson(m));
    if (!folds.empty()) validation["folds"] = folds;
  }
  return {
      {"version", kFormVersion},
      {"kind", "phantom"},
      {"mode", calib::ToString(fit.mode)},
      {"model", PhantomModelToJson(estimated)},
      {"estimated", calib::MaskedParameterNames(fit.estimated)},
      {"std_dev", std_dev},
      {"covariance_available", fit.covariance_available},
      {"residual_sigma_mm", fit.residual_sigma_mm},
      {"grids", grids},
      {"metrics_definition",
       "d_i = |X_grid1_grid * q_i - tip_i| (mm); rms = sqrt(mean d^2), mean = mean d, max = max d"},
      {"metrics",
       {{"training_count", result.training.size()},
        {"nominal", MetricsToJson(fit.nominal)},
        {"calibrated", MetricsToJson(fit.calibrated)}}},
      {"validation", validation},
      {"observability",
       {{"scaling", calib::ObservabilityReport::kScaling},
        {"condition_number", fit.observability.condition_number},
        {"singular_values", fit.observability.singular_values},
        {"columns", fit.observability.column_names},
        {"weakest", fit.observability.weakest.ToString()}}},
      {"fixed_unidentifiable", fit.fixed_unidentifiable},
      {"warnings", fit.warnings},
      {"outliers", outliers},
      {"residuals", residuals},
      {"solver",
       {{"iterations", fit.iterations},
        {"converged", fit.converged},
        {"termination", fit.termination},
        {"solve_time_s", fit.solve_time_s}}},
      {"options",
       {{"loss", options.loss.ToString()},
        {"outlier_factor", options.outlier_factor},
        {"on_unidentifiable",
         options.on_unidentifiable == calib::UnidentifiablePolicy::kFix ? "fix" : "refuse"},
        {"condition_warning", options.condition_warning}}},
  };
}

}  // namespace colocate::estimates
