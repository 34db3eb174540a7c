#pragma once

// The stages `colocate acquire` drives by the PHANToM's joint stream alone (no tracker): the
// grid calibration (phantom-grid), the screen's markers (screen) and the world frame's three
// points (world). Each is a Stage (acquire_stages.hpp): the loop hands it the arm's still hold
// (Hold: the window's mean readings), then asks it for the measurement (Make), tells it the
// measurement is durable (Taken) and prints its coverage, progress and advice.
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "calib/phantom/acceptance.hpp"
#include "calib/phantom/grid_guidance.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "calib/phantom/validation.hpp"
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

// Options of GridStage. The requirement's limits default to the activation gate's
// (calib::PhantomAcceptanceOptions, what the server's solve decides with), so that a stage that
// ends by itself ends on a result the server activates.
struct GridStageOptions {
  // The condition number gate (the scaled Jacobian's; met at or below). Default: the acceptance's
  // condition_limit (200); the paper's rule of thumb is 100 (--max-condition 100).
  double max_condition = calib::PhantomAcceptanceOptions{}.condition_limit;
  // The limit on the predicted tip standard deviation over the sampled poses (mm, 3D; the
  // acceptance's tip_std_dev_mm). Default: the acceptance's max_tip_std_dev_mm (1.0).
  double max_tip_std_dev_mm = calib::PhantomAcceptanceOptions{}.max_tip_std_dev_mm;
  // The prediction must be at or below tip_margin * max_tip_std_dev_mm. Default 0.8: the solved
  // figure scales the covariance by the a-posteriori noise (the residuals'), not the declared
  // one; 0.8 leaves it 25% above the declared noise before the result would be refused, so a
  // stage that ends on its prediction is not borderline for the solved result.
  double tip_margin = 0.8;
  // The validation the server's solve will make (its options' "validate"; default
  // calib::kDefaultPhantomValidation, every third sample held out): the gated figures, condition
  // number and tip sigma, are those of the fit to its training samples, as the acceptance's are.
  calib::ValidationScheme validation =
      calib::ValidationSchemeFromString(calib::kDefaultPhantomValidation);
  // The declared per-axis noise of the probe on a grid point (mm) the prediction uses. Default:
  // the acceptance's grid_placement_mm (0.41, NoiseModel).
  double grid_placement_mm = calib::PhantomAcceptanceOptions{}.grid_placement_mm;
  // A hold whose tip (current estimate) is farther than this from the point asked for is
  // refused (the user touched another point). 0 disables the check.
  double point_tolerance_mm = 25.0;
  // Samples before the tolerance is checked (the estimate must be good enough to judge).
  std::size_t check_after_samples = 15;
  // Coverage: every point touched (default), or just this many samples when > 0.
  long min_touched = 0;
  // The predicted tip sigma the stage ends at or below (mm).
  double tip_gate_mm() const { return tip_margin * max_tip_std_dev_mm; }
};

// PHANToM grid calibration (paper 4.2): the probe tip held on the grid point the guidance names.
// After each sample the samples so far are calibrated (CalibratePhantom, full mode, from the
// model file) and the condition number of the identification, its weakest direction and the
// predicted tip standard deviation (calib::PredictTipUncertainty at the current estimate with the
// declared placement noise: what the acceptance's tip_std_dev_mm will be) are reported; the next
// point proposed is, among the points not yet touched (all points once every one is), the one
// whose sample would lower the condition number most (evaluated with the current estimate, or the
// nominal table before a fit is possible; the probe held as in the nearest sample so far). Before
// a fit is possible, the untouched point farthest from those touched (grid 1 first).
// Requirement (Met): every point of every grid in use touched (or options.min_touched samples),
// the predicted tip sigma at or below options.tip_gate_mm() and the condition number at or below
// options.max_condition: the activation gate's figures, judged before the solve.
//
// One grid and its limit (paper 6: the bench grid alone gave more than 150, a second grid nearly
// perpendicular to the bench brought it to 70): while every sample is on one grid, the stage also
// predicts the condition number and tip sigma with every point of that grid touched (grid_floor).
// When that, or the grid's measured figures once all its points are touched
// (one_grid_condition), miss the requirement, the advice says that this grid alone cannot reach
// it, names the weakest direction, and sends the user to the next grid (move_to_grid) once the
// current one is done; a file with a single grid is told to add a second one nearly perpendicular
// to the bench (needs_second_grid).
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
  // The condition number of the fit the server's validation makes (options.validation's
  // training samples): the one gated (infinite before a fit).
  double gate_condition_number() const { return gate_condition_; }
  // The predicted tip sigma with the samples so far (mm; infinite before a fit or while a
  // direction is free).
  double predicted_tip_std_dev_mm() const { return predicted_tip_.tip_std_dev_mm; }
  // The condition number measured with every point of the first grid touched and no other grid
  // yet (0 until then).
  double one_grid_condition() const { return one_grid_condition_; }

 private:
  void Refit();
  // The gated figures of `samples` (in the order the server will see them) at the current
  // kinematics: the condition number and tip sigma of the fit to options.validation's training
  // samples, the sigma averaged over every sample's pose. Infinite where it cannot be evaluated.
  void GateFigures(const std::vector<calib::GridSample>& samples, double* condition,
                   calib::PredictedTipUncertainty* tip) const;
  void Propose();
  // The one grid every sample is on, or 0 (none yet, or several).
  int OnlyGrid() const;
  // Whether the grid every sample is on is known (measured or predicted) not to meet the
  // requirement: its condition number above the gate or its tip sigma above the tip gate.
  bool OneGridShort() const;
  // The figures of a (measured or predicted) set of samples against the requirement.
  bool ConditionShort(double condition) const { return condition > options_.max_condition; }
  bool TipShort(double tip_mm) const { return tip_mm > options_.tip_gate_mm(); }
  // "condition number 201 (gate 200), predicted tip sigma 0.93 mm (gate 0.80)"
  std::string Figures(double condition, double tip_mm) const;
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
  double gate_condition_ = std::numeric_limits<double>::infinity();
  calib::PredictedTipUncertainty predicted_tip_{std::numeric_limits<double>::infinity(),
                                                std::numeric_limits<double>::infinity()};
  double target_condition_ = 0.0;  // the condition number predicted with the target touched
  // While the samples are on one grid: the condition number predicted with every point of that
  // grid touched (0: not evaluated), and the weakest direction then.
  double grid_floor_ = 0.0;
  double floor_tip_mm_ = 0.0;
  calib::UnidentifiableCombination floor_weakest_;
  double one_grid_condition_ = 0.0;
  double one_grid_tip_mm_ = 0.0;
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
