#include "clients/cli/acquire_eye_stage.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "clients/io/csv_table.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {

std::vector<Eigen::Vector2d> DefaultEyeMarkers() {
  std::vector<Eigen::Vector2d> out;
  for (int iy = 0; iy < 3; ++iy) {
    for (int ix = 0; ix < 3; ++ix) out.emplace_back(-200.0 + 200.0 * ix, -150.0 + 150.0 * iy);
  }
  return out;
}

std::vector<Eigen::Vector2d> ReadEyeMarkers(const std::string& path) {
  const io::CsvTable table = io::CsvTable::ReadFile(path);
  table.RequireColumns({"marker_x_mm", "marker_y_mm"});
  if (table.row_count() == 0 || table.row_count() > 100) {
    throw std::runtime_error(path + ": --markers needs 1..100 markers, got " +
                             std::to_string(table.row_count()));
  }
  std::vector<Eigen::Vector2d> out;
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    out.emplace_back(table.Number(r, "marker_x_mm"), table.Number(r, "marker_y_mm"));
  }
  return out;
}

int EyeOptionsFrom(const Args& args, TrackerSpec* tracker, EyeStageOptions* options) {
  const std::string eye = args.Get("eye", "");
  if (eye != "left" && eye != "right") {
    throw UsageError("acquire --kind eye-alignment needs --eye left or --eye right" +
                     (eye.empty() ? std::string() : ", got '" + eye + "'"));
  }
  if (args.Get("user", "").empty()) {
    throw UsageError("acquire --kind eye-alignment needs --user U (the eyes are the user's)");
  }
  options->eye = eye == "left" ? storage::Eye::kLeft : storage::Eye::kRight;
  const long head = args.Integer("head-station", 0);
  if (head < 1 || head > 4) {
    throw UsageError(
        "acquire --kind eye-alignment needs --head-station 1..4 (the head "
        "receiver's station), got " +
        (args.Has("head-station") ? std::to_string(head) : std::string("none")));
  }
  if (tracker->log) {
    // A byte log has the stations it was recorded with (checked when it is opened).
  } else {
    tracker->options.config.stations[static_cast<std::size_t>(head - 1)] = true;
  }
  tracker->extra_station = static_cast<int>(head);
  if (args.Has("markers")) options->markers_mm = ReadEyeMarkers(args.Required("markers"));
  options->depths_per_marker = static_cast<int>(args.Integer("depths-per-marker", 2));
  options->min_depth_joint_rad = args.Number("min-depth-joint-rad", 0.02);
  options->pair_tolerance_s = args.Number("pair-tolerance-s", 0.1);
  options->max_eye_stddev_mm = args.Number("max-eye-stddev-mm", 3.0);
  return static_cast<int>(head);
}

EyeStage::EyeStage(const acquire::JointWindow& arm, const EyeStageOptions& options)
    : arm_(arm),
      options_(options),
      depths_(options.markers_mm.size()),
      restored_depths_(options.markers_mm.size(), 0) {
  if (options.markers_mm.empty()) throw UsageError("eye-alignment: no markers");
  if (options.depths_per_marker < 1) throw UsageError("--depths-per-marker must be at least 1");
  if (!(options.min_depth_joint_rad > 0) || !(options.pair_tolerance_s > 0) ||
      !(options.max_eye_stddev_mm >= 0)) {
    throw UsageError(
        "--min-depth-joint-rad and --pair-tolerance-s must be positive, --max-eye-stddev-mm "
        "not negative");
  }
}

std::optional<storage::Measurement> EyeStage::Make(const acquire::StillSample& s,
                                                   std::string* refused) {
  const auto psi = arm_.StillMean();
  if (!psi) {
    *refused = "the arm was moving while the head was still (joint deviation " +
               Fixed(arm_.deviation_rad(), 4) + " rad): hold the probe tip still on the line";
    return std::nullopt;
  }
  // Paired by time: the arm's still window must be of the moment the head's hold ended.
  const double lag_s = std::abs(static_cast<double>(s.last_arrival_us - arm_arrival_us_)) * 1e-6;
  if (lag_s > options_.pair_tolerance_s) {
    *refused = "the arm's newest reading is " + Fixed(lag_s * 1000.0, 0) +
               " ms from the head's (more than --pair-tolerance-s): not of the same moment";
    return std::nullopt;
  }
  const Eigen::Vector2d& marker = options_.markers_mm[next_marker()];
  storage::EyeAlignment m;
  m.eye = options_.eye;
  m.X_frame_head = io::ToPoseRecord(s.X_mean);
  m.p_marker_mm = {marker.x(), marker.y(), 0.0};
  m.raw = true;
  m.psi_rad = *psi;
  last_psi_ = *psi;
  return m;
}

void EyeStage::Taken(const acquire::StillSample&) {
  auto& depths = depths_[next_marker()];
  const bool distinct = std::all_of(depths.begin(), depths.end(), [&](const auto& psi) {
    double d = 0.0;
    for (std::size_t j = 0; j < 6; ++j) d = std::max(d, std::abs(psi[j] - last_psi_[j]));
    return d >= options_.min_depth_joint_rad;
  });
  if (distinct) depths.push_back(last_psi_);
  ++taken_;
}

void EyeStage::Restore(std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) ++restored_depths_[i % depths_.size()];
  taken_ += count;
}

bool EyeStage::Met() const {
  for (std::size_t k = 0; k < depths_.size(); ++k) {
    if (Depths(k) < options_.depths_per_marker) return false;
  }
  return extra_rounds_ == 0 || taken_ >= extra_from_ + options_.markers_mm.size();
}

bool EyeStage::NeedsMore(const client::SolveOutcome& outcome, std::string* advice) {
  const std::string name = options_.eye == storage::Eye::kLeft ? "left" : "right";
  for (const auto& [metric, value] : outcome.metrics) {
    if (metric != name + "_eye_stddev_mm") continue;
    last_stddev_mm_ = value;
    if (value <= options_.max_eye_stddev_mm) return false;
    ++extra_rounds_;
    extra_from_ = taken_;
    *advice = "the solve's " + name + " eye standard deviation is " + Fixed(value, 2) +
              " mm (more than --max-eye-stddev-mm " + Fixed(options_.max_eye_stddev_mm, 2) +
              "): another round of markers; " + NextMarkerText();
    return true;
  }
  return false;  // the solve reported no uncertainty (refused): nothing to improve on
}

std::string EyeStage::NextMarkerText() const {
  const std::size_t k = next_marker();
  const Eigen::Vector2d& m = options_.markers_mm[k];
  const bool near = (taken_ / options_.markers_mm.size()) % 2 == 0;
  return "with the " + std::string(options_.eye == storage::Eye::kLeft ? "left" : "right") +
         " eye, align the probe tip with marker " + std::to_string(k + 1) + " at (" + Fixed(m.x()) +
         ", " + Fixed(m.y()) + ") mm, " +
         (near ? "the tip close to the screen" : "the tip further toward the eye") +
         ", and hold head and probe still";
}

json EyeStage::Coverage() const {
  std::vector<int> per_marker;
  std::size_t complete = 0;
  for (std::size_t k = 0; k < depths_.size(); ++k) {
    per_marker.push_back(Depths(k));
    if (Depths(k) >= options_.depths_per_marker) ++complete;
  }
  const std::size_t k = taken_ == 0 ? 0 : (taken_ - 1) % options_.markers_mm.size();
  const Eigen::Vector2d& m = options_.markers_mm[k];
  return {{"marker", k + 1},
          {"marker_mm", {m.x(), m.y()}},
          {"depths_per_marker", per_marker},
          {"markers_complete", complete},
          {"next_marker", next_marker() + 1},
          {"psi_rad", last_psi_},
          {"arm_t_us", arm_.latest_t_us()}};
}

std::string EyeStage::Progress() const {
  std::size_t complete = 0;
  for (std::size_t k = 0; k < depths_.size(); ++k) {
    if (Depths(k) >= options_.depths_per_marker) ++complete;
  }
  return std::to_string(complete) + " of " + std::to_string(depths_.size()) + " markers at " +
         std::to_string(options_.depths_per_marker) + " depths";
}

std::string EyeStage::Preliminary() const {
  if (!(last_stddev_mm_ > 0)) return "";
  return std::string("last solve: ") + (options_.eye == storage::Eye::kLeft ? "left" : "right") +
         " eye stddev " + Fixed(last_stddev_mm_, 2) + " mm (bound " +
         Fixed(options_.max_eye_stddev_mm, 2) + ")";
}

std::string EyeStage::Advice() const { return Met() ? "" : NextMarkerText(); }

}  // namespace colocate::cli
