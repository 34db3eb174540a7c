#include "clients/cli/acquire_stages.hpp"

#include <algorithm>

#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/touch_hotspot.hpp"

namespace colocate::cli {

LinkStage::Holes LinkStage::FindHoles() const {
  Holes holes;
  if (cells_.empty()) return holes;
  Cell lo = *cells_.begin(), hi = lo;
  for (const auto& [x, y, z] : cells_) {
    lo = {std::min(std::get<0>(lo), x), std::min(std::get<1>(lo), y), std::min(std::get<2>(lo), z)};
    hi = {std::max(std::get<0>(hi), x), std::max(std::get<1>(hi), y), std::max(std::get<2>(hi), z)};
  }
  long best = -1;
  for (int x = std::get<0>(lo); x <= std::get<0>(hi); ++x) {
    for (int y = std::get<1>(lo); y <= std::get<1>(hi); ++y) {
      for (int z = std::get<2>(lo); z <= std::get<2>(hi); ++z) {
        if (cells_.count({x, y, z})) continue;
        ++holes.count;
        const long dx = x - std::get<0>(last_cell_), dy = y - std::get<1>(last_cell_),
                   dz = z - std::get<2>(last_cell_);
        const long d = dx * dx + dy * dy + dz * dz;
        if (best < 0 || d < best) {
          best = d;
          holes.nearest = Cell{x, y, z};
        }
      }
    }
  }
  return holes;
}

namespace {
json CellCentre(const std::tuple<int, int, int>& c, double size_mm) {
  return {(std::get<0>(c) + 0.5) * size_mm, (std::get<1>(c) + 0.5) * size_mm,
          (std::get<2>(c) + 0.5) * size_mm};
}
}  // namespace

json LinkStage::Coverage() const {
  const Holes holes = FindHoles();
  return {{"near_source", near_},
          {"cells_100mm", cells_.size()},
          {"cell_mm", CellCentre(last_cell_, kCellMm)},
          {"cells_missing", holes.count},
          {"next_cell_mm", holes.nearest ? CellCentre(*holes.nearest, kCellMm) : json()},
          {"psi_rad", last_psi_},
          {"arm_t_us", arm_.latest_t_us()}};
}

std::string LinkStage::Progress() const {
  std::string text = std::to_string(near_) + " near the source, " + std::to_string(cells_.size()) +
                     " cells of 100 mm visited";
  const Holes holes = FindHoles();
  if (holes.nearest) {
    const json c = CellCentre(*holes.nearest, kCellMm);
    text += "; " + std::to_string(holes.count) +
            " cell(s) of the sampled region still without a sample, the nearest centred at (" +
            Fixed(c[0].get<double>(), 0) + ", " + Fixed(c[1].get<double>(), 0) + ", " +
            Fixed(c[2].get<double>(), 0) + ") mm";
  }
  return text;
}

std::optional<storage::Measurement> TouchStage::Make(const acquire::StillSample& s, std::string*) {
  storage::TouchPoint m;
  m.X_transmitter_receiver = io::ToPoseRecord(s.X_mean);
  m.p_touched_mm = io::ToArray3(p_touched_);
  m.raw = raw_;
  return m;
}

void TouchStage::Taken(const acquire::StillSample& s) {
  taken_.push_back(s.X_mean);
  coverage_ = acquire::PivotCoverageOf(taken_);
  if (taken_.size() < 2) return;
  std::vector<calib::HotspotTouch> touches;
  for (const auto& X : taken_) touches.push_back({X, p_touched_});
  try {
    const calib::TouchHotspot h = calib::CalibrateHotspotByTouch(touches);
    const Eigen::Vector3d& c = h.p_receiver_hotspot;
    preliminary_ = std::string(raw_ ? "preliminary (uncorrected): " : "preliminary: ") +
                   "hotspot (" + Fixed(c.x(), 2) + ", " + Fixed(c.y(), 2) + ", " + Fixed(c.z(), 2) +
                   ") mm, RMS " + Fixed(h.rms_residual_mm, 2) + " mm";
  } catch (const std::exception&) {
    preliminary_.clear();
  }
}

std::string PreliminaryPivot(const std::vector<Eigen::Isometry3d>& poses, bool raw) {
  if (poses.size() < 4) return "";
  calib::PivotCalibrationOptions options;
  options.min_angular_spread_rad = calib::DegToRad(2.0);  // live: as soon as it is determined
  options.max_iterations = 10;
  try {
    const calib::PivotCalibration pivot = calib::CalibratePivot(poses, options);
    const Eigen::Vector3d& t = pivot.p_receiver_tip;
    return std::string(raw ? "preliminary (uncorrected): " : "preliminary: ") + "tip (" +
           Fixed(t.x(), 2) + ", " + Fixed(t.y(), 2) + ", " + Fixed(t.z(), 2) + ") mm, RMS " +
           Fixed(pivot.rms_residual_mm, 2) + " mm";
  } catch (const std::exception&) {
    return "";
  }
}

json TouchStage::Coverage() const {
  return {{"spread_deg", calib::RadToDeg(coverage_.rotation_spread_rad)},
          {"max_angle_deg", calib::RadToDeg(coverage_.max_angle_rad)},
          {"point_mm", {p_touched_.x(), p_touched_.y(), p_touched_.z()}}};
}

std::string TouchStage::Progress() const {
  return "orientation spread " + Fixed(calib::RadToDeg(coverage_.rotation_spread_rad)) + " of " +
         Fixed(calib::RadToDeg(min_spread_rad_)) + " degrees";
}

std::string TouchStage::Advice() const {
  if (Met()) return "";
  const std::string point = "(" + Fixed(p_touched_.x()) + ", " + Fixed(p_touched_.y()) + ", " +
                            Fixed(p_touched_.z()) + ") mm";
  if (coverage_.max_angle_rad < min_spread_rad_) {
    return "keep the hotspot on the point " + point +
           " and turn the hand further from the touches so far (widest angle " +
           Fixed(calib::RadToDeg(coverage_.max_angle_rad)) + " degrees)";
  }
  return "keep the hotspot on the point " + point + " and turn the hand about another axis";
}

}  // namespace colocate::cli
