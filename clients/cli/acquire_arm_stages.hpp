#pragma once

// The stages `colocate acquire` drives by the PHANToM's joint stream alone (no tracker): the
// grid calibration (phantom-grid), the screen's markers (screen) and the world frame's three
// points (world). Each is a Stage (acquire_stages.hpp): the loop hands it the arm's still hold
// (Hold: the window's mean readings), then asks it for the measurement (Make), tells it the
// measurement is durable (Taken) and prints its coverage, progress and advice.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "calib/phantom/grid_guidance.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "clients/cli/acquire_stages.hpp"

namespace colocate::cli {

using JointReadings = std::array<double, 6>;

// A Stage fed by the arm: Hold gives it the still readings (as the device reports them) of one
// hold before Make; a stage whose measurement takes several holds (world) returns false until
// the last one, and nothing is recorded for the earlier ones (they are kept in memory only).
class ArmStage : public Stage {
 public:
  virtual bool Hold(const JointReadings& psi_rad) = 0;
  // What to touch first (the start event's guidance).
  virtual std::string Next() const = 0;
  // Samples before --min-samples / --max-samples are given.
  virtual long default_min_samples() const = 0;
  virtual long default_max_samples() const = 0;
};

// One point of a calibration grid: its grid id and its coordinates in that grid's frame (mm).
struct GridPoint {
  int grid = 1;
  Eigen::Vector3d p_grid = Eigen::Vector3d::Zero();
};
// The points of a grid description (GRIDS.csv as `colocate record --kind phantom-grid` and
// `colocate phantom calibrate` read it, and as `colocate phantom simulate` writes it: columns
// qx_mm,qy_mm,qz_mm and an optional grid; further columns such as psi1_rad.. are ignored; a
// point listed twice is one point). grid_id: with a grid column, only that grid's rows (0: all);
// without one, every row is of grid grid_id (0: grid 1). Throws std::runtime_error naming the
// file, the row and the column; a file without points is an error.
std::vector<GridPoint> ReadGridPoints(const std::string& path, int grid_id);

// Options of GridStage. Defaults: the paper's gate of 100 on the condition number; a touched
// point checked against the current estimate only once 15 samples fit.
struct GridStageOptions {
  double max_condition = 100.0;
  // A hold whose tip (current estimate) is farther than this from the point asked for is
  // refused (the user touched another point). 0 disables the check.
  double point_tolerance_mm = 25.0;
  // Samples before the tolerance is checked (the estimate must be good enough to judge).
  std::size_t check_after_samples = 15;
  // Coverage: every point touched (default), or just this many samples when > 0.
  long min_touched = 0;
};

// PHANToM grid calibration (paper 4.2): the probe tip held on the grid point the guidance names.
// After each sample the samples so far are calibrated (CalibratePhantom, full mode, from the
// model file) and the condition number of the identification and its weakest direction are
// reported; the next point proposed is, among the points not yet touched (all points once every
// one is), the one whose sample would lower the condition number most (evaluated with the
// current estimate, or the nominal table before a fit is possible; the probe held as in the
// nearest sample so far). Before a fit is possible, the untouched point farthest from those
// touched (grid 1 first). Requirement: every point touched (or options.min_touched samples) and
// the condition number below options.max_condition.
//
// One grid and its limit (paper 6: the bench grid alone gave more than 150, a second grid nearly
// perpendicular to the bench brought it to 70): while every sample is on one grid, the stage also
// predicts the condition number with every point of that grid touched (grid_floor). When that, or
// the grid's measured number once all its points are touched (one_grid_condition), is at or above
// the gate, the advice says that this grid alone cannot reach the gate, names the weakest
// direction, and sends the user to the next grid (move_to_grid) once the current one is done; a
// file with a single grid is told to add a second one nearly perpendicular to the bench
// (needs_second_grid).
class GridStage : public ArmStage {
 public:
  GridStage(std::vector<GridPoint> points, calib::PhantomModel model,
            const GridStageOptions& options);
  bool Hold(const JointReadings& psi_rad) override;
  std::optional<storage::Measurement> Make(const acquire::StillSample& s,
                                           std::string* refused) override;
  void Taken(const acquire::StillSample& s) override;
  bool Met() const override;
  json Coverage() const override;
  std::string Progress() const override;
  std::string Advice() const override;
  std::string Next() const override { return Advice(); }
  storage::ResultKind result_kind() const override { return storage::ResultKind::kPhantom; }
  long default_min_samples() const override { return static_cast<long>(points_.size()); }
  long default_max_samples() const override { return 3 * static_cast<long>(points_.size()); }
  // Takes a sample recorded before (a resumed session's journal) as if just acquired.
  void Restore(int point, const JointReadings& psi_rad);
  int target() const { return target_; }
  double condition_number() const { return condition_; }
  // The condition number measured with every point of the first grid touched and no other grid
  // yet (0 until then).
  double one_grid_condition() const { return one_grid_condition_; }

 private:
  void Refit();
  void Propose();
  // The one grid every sample is on, or 0 (none yet, or several).
  int OnlyGrid() const;
  // Whether the grid every sample is on is known (measured or predicted) not to reach the gate.
  bool OneGridShort() const;
  bool HasOtherGrid(int grid) const;
  std::vector<GridPoint> points_;
  std::vector<int> touches_;
  calib::PhantomModel model_;
  GridStageOptions options_;
  std::vector<calib::GridSample> samples_;  // table convention
  std::vector<int> sample_point_;
  JointReadings held_{};
  int target_ = 0;
  // The current estimate (when a fit is possible) and its observability.
  bool fitted_ = false;
  std::string fit_error_;
  calib::GridKinematics kinematics_;
  double condition_ = 0.0;
  calib::UnidentifiableCombination weakest_;
  double target_condition_ = 0.0;  // the condition number predicted with the target touched
  // While the samples are on one grid: the condition number predicted with every point of that
  // grid touched (0: not evaluated), and the weakest direction then.
  double grid_floor_ = 0.0;
  calib::UnidentifiableCombination floor_weakest_;
  double one_grid_condition_ = 0.0;
  calib::UnidentifiableCombination one_grid_weakest_;
};

// Screen registration (paper 4.1) from the arm: the probe tip on each marker in turn (screen
// coordinates known: a markers file, or the four corners of --width-mm/--height-mm), recorded
// raw (ScreenPoint has_joints; the server computes the tip with the active PHANToM result).
// Requirement: every marker touched.
struct ScreenMarker {
  std::string label;  // the corner's name, or "marker N"
  Eigen::Vector2d p_screen = Eigen::Vector2d::Zero();
};
class ScreenStage : public ArmStage {
 public:
  ScreenStage(std::vector<ScreenMarker> markers, std::array<double, 2> screen_size_mm,
              long already_taken)
      : markers_(std::move(markers)), size_(screen_size_mm), taken_(already_taken) {}
  bool Hold(const JointReadings& psi_rad) override {
    held_ = psi_rad;
    return true;
  }
  std::optional<storage::Measurement> Make(const acquire::StillSample&, std::string*) override;
  void Taken(const acquire::StillSample&) override { ++taken_; }
  bool Met() const override { return taken_ >= static_cast<long>(markers_.size()); }
  json Coverage() const override;
  std::string Progress() const override;
  std::string Advice() const override;
  std::string Next() const override { return Advice(); }
  storage::ResultKind result_kind() const override { return storage::ResultKind::kScreen; }
  long default_min_samples() const override { return static_cast<long>(markers_.size()); }
  long default_max_samples() const override { return static_cast<long>(markers_.size()); }

 private:
  std::vector<ScreenMarker> markers_;
  std::array<double, 2> size_;
  long taken_;
  JointReadings held_{};
};
// --markers FILE (columns corner and/or sx_mm,sy_mm, as `colocate record --kind screen` reads
// them; corners placed by the width and height) or, without a file, the four corners.
std::vector<ScreenMarker> ScreenMarkers(const std::string& path, double width_mm, double height_mm);

// World frame (paper 4.4) from the arm: the origin, a point on the x axis and a point on the y
// axis touched in that order; the three holds make one WorldPoints (has_joints). Requirement:
// one such sample.
class WorldStage : public ArmStage {
 public:
  WorldStage(bool left_handed, long already_taken)
      : left_handed_(left_handed), samples_(already_taken) {}
  bool Hold(const JointReadings& psi_rad) override;
  std::optional<storage::Measurement> Make(const acquire::StillSample&, std::string*) override;
  void Taken(const acquire::StillSample&) override {
    ++samples_;
    held_.clear();
  }
  bool Met() const override { return samples_ >= 1; }
  json Coverage() const override;
  std::string Progress() const override;
  std::string Advice() const override;
  std::string Next() const override { return Advice(); }
  storage::ResultKind result_kind() const override { return storage::ResultKind::kWorld; }
  long default_min_samples() const override { return 1; }
  long default_max_samples() const override { return 1; }
  std::size_t holds() const { return held_.size(); }
  // A hold taken before (a resumed session's journal), as if just held.
  void Restore(const JointReadings& psi_rad) { held_.push_back(psi_rad); }

 private:
  bool left_handed_;
  long samples_;
  std::vector<JointReadings> held_;
};

}  // namespace colocate::cli
