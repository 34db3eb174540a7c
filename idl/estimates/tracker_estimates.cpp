#include "idl/estimates/tracker_estimates.hpp"

#include <stdexcept>

#include "calib/geometry/rotation.hpp"

namespace colocate::estimates {
namespace {

using calib::RadToDeg;

Json StatsToJson(const calib::PoseErrorStats& s) {
  return {{"count", s.count},
          {"position_rms_mm", s.position_rms_mm},
          {"position_max_mm", s.position_max_mm},
          {"orientation_rms_deg", RadToDeg(s.orientation_rms_rad)},
          {"orientation_max_deg", RadToDeg(s.orientation_max_rad)}};
}

Json PoseWithStdDevToJson(const Eigen::Isometry3d& X, const Eigen::Matrix<double, 6, 1>& sd) {
  Json j = PoseToJson(X);
  j["std_dev"] = {{"rotation_deg", Vector3ToJson(sd.head<3>() * RadToDeg(1.0))},
                  {"translation_mm", Vector3ToJson(sd.tail<3>())}};
  return j;
}

const Json& RequireKey(const Json& object, const std::string& key, const std::string& where) {
  if (!object.is_object() || !object.contains(key)) {
    throw std::runtime_error(where + ": missing key '" + key + "'");
  }
  return object.at(key);
}

Json SmoothingTrialsToJson(const std::vector<calib::SmoothingTrial>& trials) {
  Json out = Json::array();
  for (const auto& t : trials) {
    out.push_back({{"smoothing", t.smoothing},
                   {"heldout_position_rms_mm", t.heldout_rms_mm},
                   {"count", t.count}});
  }
  return out;
}

}  // namespace

Json BoxToJson(const calib::Box3& b) {
  return {{"min_mm", Vector3ToJson(b.min_mm)}, {"max_mm", Vector3ToJson(b.max_mm)}};
}

Json TrackerCalibrationToJson(const calib::TrackerCalibration& cal,
                              const calib::TrackerCalibrationOptions& options) {
  const calib::Registration& reg = cal.registration;
  const calib::CorrectionTable& table = *cal.table;
  Json registration = {
      {"X_phantom_transmitter",
       PoseWithStdDevToJson(reg.X_phantom_transmitter, reg.std_dev_phantom_transmitter)},
      {"X_stylus_receiver",
       PoseWithStdDevToJson(reg.X_stylus_receiver, reg.std_dev_stylus_receiver)},
      {"std_dev_convention",
       "X = (exp(dr) R, t + dt): rotation_deg about the parent frame's axes, absolute "
       "translation_mm in the parent frame; from ceres::Covariance scaled by the a-posteriori "
       "variance factor, plus the declared near-source distortion's (near_distortion), plus "
       "the stylus poses' shared error (stylus_pose)"},
      {"stylus_pose",
       {{"model",
         "chained from joint readings, the stylus poses share the PHANToM table's error: its "
         "stored covariance propagated to the registration"},
        {"declared", !reg.covariance_stylus_pose.isZero(0.0)}}},
      {"near_distortion",
       {{"model",
         "a smooth field at the near-source samples, per-axis RMS position_mm and rotation_deg, "
         "correlated as exp(-d^2 / (2 correlation_length_mm^2)); its effect on the estimate is "
         "in the covariance"},
        {"position_mm", reg.near_distortion.position_mm},
        {"rotation_deg", RadToDeg(reg.near_distortion.rotation_rad)},
        {"correlation_length_mm", reg.near_distortion.correlation_length_mm},
        {"source", reg.near_distortion.Declared() ? reg.near_distortion_source
                                                  : std::string("none declared")}}},
      {"near_source",
       {{"radius_mm", reg.near_radius_mm},
        {"sample_count", reg.near_indices.size()},
        {"min_samples", options.registration.min_near_samples}}},
      {"residuals", StatsToJson(reg.residuals)},
      {"initial_residuals", StatsToJson(reg.initial_residuals)},
      {"iterations", reg.iterations}};
  Json per_sample = Json::array();
  for (const auto& r : reg.sample_residuals) {
    per_sample.push_back({{"sample", r.sample_index},
                          {"position_mm", r.position_mm},
                          {"orientation_deg", RadToDeg(r.angle_rad)}});
  }
  registration["sample_residuals"] = per_sample;
  Json regions = Json::array();
  for (const auto& b : table.regions()) regions.push_back(BoxToJson(b));
  Json nodes = Json::array();
  for (const auto& n : table.nodes()) {
    nodes.push_back({{"dp_mm", Vector3ToJson(n.dp_mm)},
                     {"rotation_vector_rad", Vector3ToJson(n.rotation_vector_rad)},
                     {"support", n.support},
                     {"supported", n.supported},
                     {"predicted_error_mm", n.predicted_error_mm}});
  }
  const calib::GridGeometry& g = table.grid();
  Json table_json = {
      {"frame", "transmitter"},
      {"origin_mm", Vector3ToJson(g.origin_mm)},
      {"spacing_mm", g.spacing_mm},
      {"dims", Json::array({g.dims[0], g.dims[1], g.dims[2]})},
      {"node_order", "x fastest, then y, then z"},
      {"regions", regions},
      {"smoothing", cal.smoothing},
      {"smoothing_chosen_by", !cal.smoothing_trials.empty() ? "cross-validation"
                              : options.choose_smoothing
                                  ? "default (no cross-validation trial could be fitted)"
                                  : "given"},
      {"min_node_support", options.table.min_node_support},
      {"continuous", table.trust().continuous},
      {"margin_mm", table.trust().margin_mm},
      {"fade_mm", options.table.fade_mm},
      {"far_error_mm", table.trust().far_error_mm},
      {"nodes", nodes}};
  // The per-position far error (TableTrust::FarErrorAt); absent when the table holds no model,
  // and in results stored before it, which predict far_error_mm everywhere outside the grid.
  if (table.trust().range_error.Valid()) {
    table_json["range_error"] = {{"model", "at_1m_mm * (r / 1 m)^exponent, r from the transmitter"},
                                 {"at_1m_mm", table.trust().range_error.at_1m_mm},
                                 {"exponent", table.trust().range_error.exponent},
                                 {"floor_mm", table.trust().range_floor_mm}};
  }
  const calib::TableFitSummary& f = cal.table_fit;
  Json fit = {{"sample_count", f.sample_count},
              {"samples_in_grid", f.samples_in_grid},
              {"samples_outside_table", cal.samples_outside_table},
              {"node_count", f.node_count},
              {"supported_node_count", f.supported_node_count},
              {"usable_cell_count", f.usable_cell_count},
              {"cell_count", f.cell_count},
              {"build_ms", f.build_seconds * 1e3},
              {"trusted_node_count", f.trusted_node_count},
              {"smoothing_trials", SmoothingTrialsToJson(cal.smoothing_trials)},
              {"base_error_mm", f.base_error_mm},
              {"curvature_per_mm", f.curvature_per_mm},
              {"raw_error_in_table", StatsToJson(cal.fit_before)},
              {"corrected_error_in_table", StatsToJson(cal.fit_after)}};
  return {{"format", "colocate-tracker-calibration"},
          {"version", kFormVersion},
          {"registration", registration},
          {"table", table_json},
          {"fit", fit}};
}

LoadedTrackerCalibration TrackerCalibrationFromJson(const Json& json, const std::string& where) {
  // lifecycle and acceptance: the verdict `colocate tracker calibrate` adds to its file; what
  // is loaded does not depend on it.
  RejectUnknownKeys(
      json, {"format", "version", "registration", "table", "fit", "lifecycle", "acceptance"},
      where);
  if (RequireString(json, "format", where) != "colocate-tracker-calibration") {
    throw std::runtime_error(where + ".format: expected 'colocate-tracker-calibration'");
  }
  RequireFormVersion(json, where);
  const std::string reg_where = where + ".registration";
  const Json& reg = RequireKey(json, "registration", where);
  const Eigen::Isometry3d X_pt = PoseFromJson(RequireKey(reg, "X_phantom_transmitter", reg_where),
                                              reg_where + ".X_phantom_transmitter");
  const Eigen::Isometry3d X_sr = PoseFromJson(RequireKey(reg, "X_stylus_receiver", reg_where),
                                              reg_where + ".X_stylus_receiver");

  const std::string tw = where + ".table";
  const Json& t = RequireKey(json, "table", where);
  RejectUnknownKeys(t,
                    {"frame", "origin_mm", "spacing_mm", "dims", "node_order", "regions",
                     "smoothing", "smoothing_chosen_by", "min_node_support", "continuous",
                     "margin_mm", "fade_mm", "far_error_mm", "range_error", "nodes"},
                    tw);
  // A table without "continuous" is of the earlier form: cells without full support pass
  // readings through, and it predicts no error.
  calib::TableTrust trust;
  trust.continuous = false;
  if (t.contains("continuous")) {
    const Json& c = t.at("continuous");
    if (!c.is_boolean()) throw std::runtime_error(tw + ".continuous: expected true or false");
    trust.continuous = c.get<bool>();
  }
  if (trust.continuous) {
    trust.margin_mm = RequireNumber(t, "margin_mm", tw);
    trust.far_error_mm = RequireNumber(t, "far_error_mm", tw);
    // Optional: a table stored before the range model predicts far_error_mm everywhere outside.
    if (t.contains("range_error")) {
      const std::string rw = tw + ".range_error";
      const Json& r = t.at("range_error");
      RejectUnknownKeys(r, {"model", "at_1m_mm", "exponent", "floor_mm"}, rw);
      trust.range_error.at_1m_mm = RequireNumber(r, "at_1m_mm", rw);
      trust.range_error.exponent = RequireNumber(r, "exponent", rw);
      trust.range_floor_mm = RequireNumber(r, "floor_mm", rw);
      if (!(trust.range_error.at_1m_mm > 0.0)) {
        throw std::runtime_error(rw + ".at_1m_mm: must be > 0 (leave range_error out for none)");
      }
      if (!(trust.range_error.exponent >= 0.0 && trust.range_error.exponent <= 8.0)) {
        throw std::runtime_error(rw + ".exponent: must be within [0, 8]");
      }
      if (!(trust.range_floor_mm >= 0.0)) {
        throw std::runtime_error(rw + ".floor_mm: must be >= 0");
      }
    }
  }
  if (RequireString(t, "frame", tw) != "transmitter") {
    throw std::runtime_error(tw + ".frame: expected 'transmitter'");
  }
  calib::GridGeometry grid;
  grid.origin_mm = RequireVector3(t, "origin_mm", tw);
  grid.spacing_mm = RequireNumber(t, "spacing_mm", tw);
  const Json& dims = RequireKey(t, "dims", tw);
  if (!dims.is_array() || dims.size() != 3) {
    throw std::runtime_error(tw + ".dims: expected three integers");
  }
  for (int a = 0; a < 3; ++a) {
    if (!dims[a].is_number_integer() || dims[a].get<long>() < 2 || dims[a].get<long>() > 100000) {
      throw std::runtime_error(tw + ".dims[" + std::to_string(a) + "]: expected an integer >= 2");
    }
    grid.dims[a] = dims[a].get<int>();
  }
  std::vector<calib::Box3> regions;
  const Json& rj = RequireKey(t, "regions", tw);
  if (!rj.is_array()) throw std::runtime_error(tw + ".regions: expected an array");
  for (std::size_t r = 0; r < rj.size(); ++r) {
    const std::string bw = tw + ".regions[" + std::to_string(r) + "]";
    RejectUnknownKeys(rj[r], {"min_mm", "max_mm"}, bw);
    regions.push_back({RequireVector3(rj[r], "min_mm", bw), RequireVector3(rj[r], "max_mm", bw)});
  }
  const Json& nj = RequireKey(t, "nodes", tw);
  if (!nj.is_array() || nj.size() != grid.NodeCount()) {
    throw std::runtime_error(tw + ".nodes: expected an array of " +
                             std::to_string(grid.NodeCount()) + " nodes (dims product), got " +
                             (nj.is_array() ? std::to_string(nj.size()) : std::string("no array")));
  }
  std::vector<calib::NodeCorrection> nodes(nj.size());
  for (std::size_t n = 0; n < nj.size(); ++n) {
    const std::string nw = tw + ".nodes[" + std::to_string(n) + "]";
    RejectUnknownKeys(
        nj[n], {"dp_mm", "rotation_vector_rad", "support", "supported", "predicted_error_mm"}, nw);
    nodes[n].dp_mm = RequireVector3(nj[n], "dp_mm", nw);
    nodes[n].rotation_vector_rad = RequireVector3(nj[n], "rotation_vector_rad", nw);
    nodes[n].support = RequireNumber(nj[n], "support", nw);
    const Json& s = RequireKey(nj[n], "supported", nw);
    if (!s.is_boolean()) throw std::runtime_error(nw + ".supported: expected true or false");
    nodes[n].supported = s.get<bool>();
    if (trust.continuous)
      nodes[n].predicted_error_mm = RequireNumber(nj[n], "predicted_error_mm", nw);
  }
  try {
    return {X_pt, X_sr, calib::CorrectionTable(grid, std::move(regions), std::move(nodes), trust)};
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(tw + ": " + e.what());
  }
}

}  // namespace colocate::estimates
