#include "clients/cli/acquire_arm_stages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "calib/phantom/phantom_calibration.hpp"
#include "calib/registration/screen_registration.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/registration/registration_csv.hpp"

namespace colocate::cli {

namespace {

json Vec(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

std::string Point(const Eigen::Vector3d& p) {
  return "(" + Fixed(p.x()) + ", " + Fixed(p.y()) + ", " + Fixed(p.z()) + ") mm";
}

// A tip sigma for people: "0.52 mm", or "unbounded" while a direction is free.
std::string Sigma(double mm) { return std::isfinite(mm) ? Fixed(mm, 2) + " mm" : "unbounded"; }

json FiniteOrNull(double value) { return std::isfinite(value) ? json(value) : json(); }

}  // namespace

std::vector<GridPoint> ReadGridPoints(const std::string& path, int grid_id) {
  const io::CsvTable table = io::CsvTable::ReadFile(path);
  table.RequireColumns({"qx_mm", "qy_mm", "qz_mm"});
  const bool has_grid = table.HasColumn("grid");
  std::vector<GridPoint> points;
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    GridPoint g;
    g.grid = has_grid ? static_cast<int>(table.Integer(r, "grid")) : (grid_id > 0 ? grid_id : 1);
    if (g.grid < 1) {
      throw std::runtime_error(table.Where(r) + ", column 'grid': must be 1 or more, got " +
                               std::to_string(g.grid));
    }
    if (has_grid && grid_id > 0 && g.grid != grid_id) continue;
    g.p_grid = {table.Number(r, "qx_mm"), table.Number(r, "qy_mm"), table.Number(r, "qz_mm")};
    const bool seen = std::any_of(points.begin(), points.end(), [&](const GridPoint& o) {
      return o.grid == g.grid && o.p_grid == g.p_grid;
    });
    if (!seen) points.push_back(g);
  }
  if (points.empty()) {
    throw std::runtime_error(path + ": no grid points" +
                             (grid_id > 0 ? " of grid " + std::to_string(grid_id) : ""));
  }
  // Grid 1 first: its points fix the frame the others are fitted in.
  std::stable_sort(points.begin(), points.end(),
                   [](const GridPoint& a, const GridPoint& b) { return a.grid < b.grid; });
  return points;
}

GridStage::GridStage(std::vector<GridPoint> points, calib::PhantomModel model,
                     const GridStageOptions& options)
    : points_(std::move(points)),
      touches_(points_.size(), 0),
      model_(std::move(model)),
      options_(options) {
  kinematics_.table = model_.table;
  kinematics_.estimated = calib::EstimatedMask(model_, calib::CalibrationMode::kFull);
  Propose();
}

bool GridStage::Hold(const JointReadings& psi_rad) {
  held_ = psi_rad;
  return true;
}

std::optional<storage::Measurement> GridStage::Make(const acquire::StillSample&,
                                                    std::string* refused) {
  const GridPoint& target = points_[static_cast<std::size_t>(target_)];
  const auto pose = kinematics_.grid_poses.find(target.grid);
  if (fitted_ && options_.point_tolerance_mm > 0 &&
      samples_.size() >= options_.check_after_samples &&
      (target.grid == 1 || pose != kinematics_.grid_poses.end())) {
    const Eigen::Vector3d p_grid1 =
        target.grid == 1 ? target.p_grid : Eigen::Vector3d(pose->second * target.p_grid);
    const Eigen::Vector3d tip =
        calib::TipPosition(kinematics_.table, calib::ToTableJointAngles(held_, model_.joint3));
    const double off = (tip - p_grid1).norm();
    if (off > options_.point_tolerance_mm) {
      *refused = "the tip is " + Fixed(off) + " mm from grid point " + std::to_string(target_) +
                 " " + Point(target.p_grid) + " of grid " + std::to_string(target.grid) +
                 " (the current estimate): touch that point";
      return std::nullopt;
    }
  }
  storage::PhantomGridSample m;
  m.grid = target.grid;
  m.q_mm = io::ToArray3(target.p_grid);
  m.psi_rad = held_;
  return m;
}

void GridStage::Restore(int point, const JointReadings& psi_rad) {
  target_ = point;
  held_ = psi_rad;
  Taken(acquire::StillSample{});
}

void GridStage::Taken(const acquire::StillSample&) {
  const GridPoint& target = points_[static_cast<std::size_t>(target_)];
  calib::GridSample s;
  s.grid = target.grid;
  s.p_grid = target.p_grid;
  s.psi_rad = calib::ToTableJointAngles(held_, model_.joint3);
  samples_.push_back(s);
  sample_point_.push_back(target_);
  ++touches_[static_cast<std::size_t>(target_)];
  Refit();
  Propose();
}

void GridStage::Refit() {
  // The grids with enough points to fit their pose (grid 1 always).
  std::map<int, int> per_grid;
  for (const auto& s : samples_) ++per_grid[s.grid];
  std::vector<calib::GridSample> fit;
  for (const auto& s : samples_) {
    if (s.grid == 1 || per_grid[s.grid] >= 4) fit.push_back(s);
  }
  calib::PhantomCalibrationOptions options;
  options.compute_covariance = false;
  options.max_iterations = 50;
  try {
    const calib::PhantomCalibrationSummary summary = calib::CalibratePhantom(model_, fit, options);
    fitted_ = true;
    fit_error_.clear();
    kinematics_.table = summary.table;
    kinematics_.estimated = summary.estimated;
    kinematics_.grid_poses = summary.grid_poses;
    condition_ = summary.observability.condition_number;
    weakest_ = summary.observability.weakest;
    GateFigures(fit, &gate_condition_, &predicted_tip_);
    const int only = OnlyGrid();
    bool grid_done = only > 0 && one_grid_condition_ == 0.0;
    for (std::size_t i = 0; i < points_.size() && grid_done; ++i) {
      if (points_[i].grid == only && !touches_[i]) grid_done = false;
    }
    if (grid_done) {  // this grid's every point touched, no other grid yet
      one_grid_condition_ = gate_condition_;
      one_grid_tip_mm_ = predicted_tip_.tip_std_dev_mm;
      one_grid_weakest_ = weakest_;
    }
  } catch (const std::invalid_argument& e) {
    fitted_ = false;
    fit_error_ = e.what();
    gate_condition_ = predicted_tip_.tip_std_dev_mm = predicted_tip_.worst_axis_mm =
        std::numeric_limits<double>::infinity();
  }
}

void GridStage::GateFigures(const std::vector<calib::GridSample>& samples, double* condition,
                            calib::PredictedTipUncertainty* tip) const {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  *condition = kInfinity;
  *tip = {kInfinity, kInfinity};
  std::vector<calib::GridSample> training;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (calib::IsEstimateTraining(options_.validation, static_cast<int>(i))) {
      training.push_back(samples[i]);
    }
  }
  try {
    *condition = calib::RankGridPoints(kinematics_, training, {}).now.condition_number;
    *tip =
        calib::PredictTipUncertainty(kinematics_, training, options_.grid_placement_mm, &samples);
  } catch (const std::invalid_argument&) {  // too few training samples for the unknowns
  }
}

void GridStage::Propose() {
  const bool all_touched = std::all_of(touches_.begin(), touches_.end(), [](int t) { return t; });
  // Where each point is in the grid-1 frame, when its grid's pose is known.
  const auto in_grid1 = [&](const GridPoint& g) -> std::optional<Eigen::Vector3d> {
    if (g.grid == 1) return g.p_grid;
    const auto pose = kinematics_.grid_poses.find(g.grid);
    if (pose == kinematics_.grid_poses.end()) return std::nullopt;
    return pose->second * g.p_grid;
  };
  target_condition_ = 0.0;
  if (fitted_) {
    std::vector<calib::GridSample> candidates;
    std::vector<int> index;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (touches_[i] && !all_touched) continue;
      const auto p = in_grid1(points_[i]);
      if (!p) continue;
      // The probe held as in the nearest sample so far.
      std::size_t nearest = 0;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t s = 0; s < samples_.size(); ++s) {
        const double d = (calib::TipPosition(kinematics_.table, samples_[s].psi_rad) - *p).norm();
        if (d < best) best = d, nearest = s;
      }
      const auto psi = calib::ReachWithTable(kinematics_.table, *p, samples_[nearest].psi_rad);
      if (!psi) continue;
      calib::GridSample c;
      c.grid = points_[i].grid;
      c.p_grid = points_[i].p_grid;
      c.psi_rad = *psi;
      candidates.push_back(c);
      index.push_back(static_cast<int>(i));
    }
    std::vector<calib::GridSample> fit;
    for (const auto& s : samples_) {
      if (s.grid == 1 || kinematics_.grid_poses.count(s.grid)) fit.push_back(s);
    }
    // One grid so far: what that grid gives with every point touched.
    grid_floor_ = floor_tip_mm_ = 0.0;
    if (const int only = OnlyGrid(); only > 0) {
      std::vector<calib::GridSample> whole = fit;
      for (const auto& c : candidates) {
        if (c.grid == only) whole.push_back(c);
      }
      if (whole.size() > fit.size()) {
        const calib::ObservabilityReport floor = calib::RankGridPoints(kinematics_, whole, {}).now;
        calib::PredictedTipUncertainty tip;
        GateFigures(whole, &grid_floor_, &tip);
        floor_tip_mm_ = tip.tip_std_dev_mm;
        floor_weakest_ = floor.weakest;
      }
    }
    if (!candidates.empty()) {
      const calib::GridPointRanking ranking = calib::RankGridPoints(kinematics_, fit, candidates);
      // Points of a grid whose pose is not known yet cannot be ranked: they come once the
      // ranked ones are touched (below).
      if (ranking.best >= 0) {
        target_ = index[static_cast<std::size_t>(ranking.best)];
        target_condition_ = ranking.condition_with[static_cast<std::size_t>(ranking.best)];
        return;
      }
    }
  }
  // No ranking: the untouched point farthest from the touched ones of its grid, lowest grid
  // first (a grid with none touched: its first point).
  int best_grid = std::numeric_limits<int>::max();
  double best_distance = -1.0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (touches_[i] && !all_touched) continue;
    double distance = std::numeric_limits<double>::max();
    for (std::size_t j = 0; j < points_.size(); ++j) {
      if (touches_[j] && points_[j].grid == points_[i].grid) {
        distance = std::min(distance, (points_[j].p_grid - points_[i].p_grid).norm());
      }
    }
    if (distance == std::numeric_limits<double>::max()) distance = 1e300 - static_cast<double>(i);
    if (points_[i].grid < best_grid || (points_[i].grid == best_grid && distance > best_distance)) {
      best_grid = points_[i].grid;
      best_distance = distance;
      target_ = static_cast<int>(i);
    }
  }
}

int GridStage::OnlyGrid() const {
  if (samples_.empty()) return 0;
  for (const auto& s : samples_) {
    if (s.grid != samples_.front().grid) return 0;
  }
  return samples_.front().grid;
}

bool GridStage::OneGridShort() const {
  if (!fitted_ || OnlyGrid() == 0) return false;
  const bool measured = one_grid_condition_ > 0 &&
                        (ConditionShort(one_grid_condition_) || TipShort(one_grid_tip_mm_));
  const bool predicted =
      grid_floor_ > 0 && (ConditionShort(grid_floor_) || TipShort(floor_tip_mm_));
  return measured || predicted;
}

std::string GridStage::Figures(double condition, double tip_mm) const {
  return "condition number " + Fixed(condition, 0) + " (gate " + Fixed(options_.max_condition, 0) +
         "), predicted tip sigma " + Sigma(tip_mm) + " (gate " + Sigma(options_.tip_gate_mm()) +
         ")";
}

bool GridStage::HasOtherGrid(int grid) const {
  return std::any_of(points_.begin(), points_.end(),
                     [&](const GridPoint& p) { return p.grid != grid; });
}

bool GridStage::Met() const {
  const long touched = static_cast<long>(
      std::count_if(touches_.begin(), touches_.end(), [](int t) { return t > 0; }));
  const bool covered = options_.min_touched > 0
                           ? static_cast<long>(samples_.size()) >= options_.min_touched
                           : touched == static_cast<long>(points_.size());
  return covered && fitted_ && !ConditionShort(gate_condition_) &&
         !TipShort(predicted_tip_.tip_std_dev_mm);
}

json GridStage::Coverage() const {
  const long touched = static_cast<long>(
      std::count_if(touches_.begin(), touches_.end(), [](int t) { return t > 0; }));
  const GridPoint& next = points_[static_cast<std::size_t>(target_)];
  const int only = OnlyGrid();
  const bool short_of_gate = !Met() && OneGridShort();
  // Sent to a grid none of whose points is touched yet, because the one touched cannot do.
  const int move_to_grid =
      short_of_gate && next.grid != only && one_grid_condition_ > 0 ? next.grid : 0;
  const bool needs_second_grid = short_of_gate && !HasOtherGrid(only) && one_grid_condition_ > 0;
  json weakest = json::array();
  for (std::size_t i = 0; i < weakest_.names.size(); ++i) {
    weakest.push_back({{"name", weakest_.names[i]}, {"component", weakest_.components[i]}});
  }
  return {
      {"points", points_.size()},
      {"touched", touched},
      {"remaining", static_cast<long>(points_.size()) - touched},
      {"fitted", fitted_},
      {"fit_error", fit_error_},
      {"condition_number", fitted_ ? json(condition_) : json()},
      {"gate_condition_number", FiniteOrNull(gate_condition_)},
      {"validation", calib::ToString(options_.validation)},
      {"max_condition", options_.max_condition},
      {"predicted_tip_stddev_mm", FiniteOrNull(predicted_tip_.tip_std_dev_mm)},
      {"predicted_tip_stddev_worst_axis_mm", FiniteOrNull(predicted_tip_.worst_axis_mm)},
      {"max_tip_stddev_mm", options_.max_tip_std_dev_mm},
      {"tip_stddev_gate_mm", options_.tip_gate_mm()},
      {"weakest", weakest},
      {"next_point", target_},
      {"next_grid", next.grid},
      {"next_q_mm", Vec(next.p_grid)},
      {"next_condition", target_condition_ > 0 ? json(target_condition_) : json()},
      {"grid_floor", grid_floor_ > 0 ? json(grid_floor_) : json()},
      {"grid_floor_tip_stddev_mm", grid_floor_ > 0 ? FiniteOrNull(floor_tip_mm_) : json()},
      {"one_grid_condition", one_grid_condition_ > 0 ? json(one_grid_condition_) : json()},
      {"one_grid_tip_stddev_mm", one_grid_condition_ > 0 ? FiniteOrNull(one_grid_tip_mm_) : json()},
      {"move_to_grid", move_to_grid > 0 ? json(move_to_grid) : json()},
      {"needs_second_grid", needs_second_grid}};
}

std::string GridStage::Progress() const {
  const long touched = static_cast<long>(
      std::count_if(touches_.begin(), touches_.end(), [](int t) { return t > 0; }));
  std::string text =
      std::to_string(touched) + " of " + std::to_string(points_.size()) + " grid points touched";
  if (fitted_) {
    text += "; condition number " + Fixed(condition_, 0) + " with every sample; as the server " +
            "fits it (" + calib::ToString(options_.validation) +
            "): " + Figures(gate_condition_, predicted_tip_.tip_std_dev_mm) +
            ", weakest direction " + weakest_.ToString();
  } else {
    text += "; no estimate yet (" + fit_error_ + ")";
  }
  return text;
}

std::string GridStage::Advice() const {
  if (Met()) return "";
  const long touched = static_cast<long>(
      std::count_if(touches_.begin(), touches_.end(), [](int t) { return t > 0; }));
  const GridPoint& next = points_[static_cast<std::size_t>(target_)];
  std::string text = "touch grid point " + std::to_string(target_) + " of grid " +
                     std::to_string(next.grid) + " at " + Point(next.p_grid) + " (" +
                     std::to_string(static_cast<long>(points_.size()) - touched) + " left";
  if (target_condition_ > 0) text += "; condition number then " + Fixed(target_condition_, 0);
  text += ")";
  const int only = OnlyGrid();
  if (OneGridShort()) {
    const bool measured = one_grid_condition_ > 0;
    const double condition = measured ? one_grid_condition_ : grid_floor_;
    const double tip = measured ? one_grid_tip_mm_ : floor_tip_mm_;
    const bool by_condition = ConditionShort(condition), by_tip = TipShort(tip);
    const std::string alone =
        "grid " + std::to_string(only) + " alone cannot reach the " +
        (by_condition ? "gate of " + Fixed(options_.max_condition, 0) : "") +
        (by_condition && by_tip ? " and the " : "") +
        (by_tip ? "tip sigma gate of " + Sigma(options_.tip_gate_mm()) : "") + ": " +
        Figures(condition, tip) +
        (measured ? " with its every point" : " predicted with its every point") +
        ", weakest direction " + (measured ? one_grid_weakest_ : floor_weakest_).ToString();
    if (next.grid != only && measured) {
      return alone + ". Move to grid " + std::to_string(next.grid) +
             " (the second grid, nearly perpendicular to the bench, paper 6): " + text;
    }
    if (!HasOtherGrid(only) && measured) {
      return alone +
             ". Place a second grid nearly perpendicular to the bench and add its points to the "
             "grid file as grid " +
             std::to_string(only + 1) + " (paper 6); until then: " + text +
             ", touching it again with the stylus turned differently";
    }
    text += "; " + alone +
            (HasOtherGrid(only)
                 ? ": grid " + std::to_string(only) + "'s points first, then the next grid"
                 : "");
    return text;
  }
  if (touched == static_cast<long>(points_.size()) && fitted_) {
    const bool by_condition = ConditionShort(gate_condition_);
    const bool by_tip = TipShort(predicted_tip_.tip_std_dev_mm);
    text += ": every point is touched but " +
            std::string(by_condition ? "the condition number is above its gate" : "") +
            (by_condition && by_tip ? " and " : "") +
            (by_tip ? "the predicted tip sigma is above its gate" : "") + " (" +
            Figures(gate_condition_, predicted_tip_.tip_std_dev_mm) +
            "); touch it again holding the stylus turned differently";
  }
  return text;
}

std::vector<ScreenMarker> ScreenMarkers(const std::string& path, double width_mm,
                                        double height_mm) {
  std::vector<ScreenMarker> markers;
  if (path.empty()) {
    for (const char* corner : {"lower_left", "lower_right", "upper_right", "upper_left"}) {
      markers.push_back({corner, calib::ScreenCornerPosition(calib::ParseScreenCorner(corner),
                                                             width_mm, height_mm)});
    }
    return markers;
  }
  const io::CsvTable table = io::CsvTable::ReadFile(path);
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    const std::string corner = table.HasColumn("corner") ? table.Text(r, "corner") : "";
    if (!corner.empty() && !(width_mm > 0 && height_mm > 0)) {
      throw std::runtime_error(table.Where(r) +
                               ": names a corner: --width-mm and --height-mm are required");
    }
    markers.push_back({corner.empty() ? "marker " + std::to_string(r) : corner,
                       io::ScreenPositionAt(table, r, width_mm, height_mm)});
  }
  if (markers.size() < 3) {
    throw std::runtime_error(path + ": " + std::to_string(markers.size()) +
                             " marker(s); a screen registration needs at least 3");
  }
  return markers;
}

std::optional<storage::Measurement> ScreenStage::Make(const acquire::StillSample&, std::string*) {
  const std::size_t i = static_cast<std::size_t>(taken_) % markers_.size();
  storage::ScreenPoint m;
  m.index = taken_;
  m.p_screen_mm = {markers_[i].p_screen.x(), markers_[i].p_screen.y()};
  m.has_joints = true;
  m.psi_rad = held_;
  m.screen_size_mm = size_;
  return m;
}

json ScreenStage::Coverage() const {
  const std::size_t i = static_cast<std::size_t>(taken_) % markers_.size();
  return {{"markers", markers_.size()},
          {"touched", taken_},
          {"remaining", std::max(0L, static_cast<long>(markers_.size()) - taken_)},
          {"next_marker", Met() ? json() : json(markers_[i].label)},
          {"next_screen_mm",
           Met() ? json() : json({markers_[i].p_screen.x(), markers_[i].p_screen.y()})}};
}

std::string ScreenStage::Progress() const {
  return std::to_string(taken_) + " of " + std::to_string(markers_.size()) + " markers touched";
}

std::string ScreenStage::Advice() const {
  if (Met()) return "";
  const ScreenMarker& m = markers_[static_cast<std::size_t>(taken_) % markers_.size()];
  return "touch the " + m.label + " of the screen at (" + Fixed(m.p_screen.x()) + ", " +
         Fixed(m.p_screen.y()) + ") mm, screen coordinates (" +
         std::to_string(static_cast<long>(markers_.size()) - taken_) + " left)";
}

bool WorldStage::Hold(const JointReadings& psi_rad) {
  held_.push_back(psi_rad);
  return held_.size() == 3;
}

std::optional<storage::Measurement> WorldStage::Make(const acquire::StillSample&, std::string*) {
  storage::WorldPoints w;
  w.has_joints = true;
  w.axes_are_points = true;
  w.left_handed = left_handed_;
  w.psi_origin_rad = held_.at(0);
  w.psi_x_rad = held_.at(1);
  w.psi_y_rad = held_.at(2);
  return w;
}

namespace {
const char* kWorldPoints[] = {"the origin", "a point on the x axis", "a point on the y axis"};
}

json WorldStage::Coverage() const {
  return {{"holds", held_.size()},
          {"samples", samples_},
          {"next", Met() ? json() : json(kWorldPoints[held_.size() % 3])}};
}

std::string WorldStage::Progress() const {
  return Met() ? "the origin and both axes are touched"
               : std::to_string(held_.size()) + " of 3 points held";
}

std::string WorldStage::Advice() const {
  if (Met()) return "";
  return std::string("touch ") + kWorldPoints[held_.size() % 3] + " of the world frame" +
         (left_handed_ ? " (left-handed)" : "");
}

}  // namespace colocate::cli
