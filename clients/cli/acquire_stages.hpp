#pragma once

// The stages `colocate acquire` takes samples for: what each kind makes of a still tracker
// window (the measurement, or why it refuses one), its coverage so far, whether its requirement
// is met and what the user should do next (printed as guidance and sent as --json events).
#include <Eigen/Geometry>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "clients/acquire/stillness.hpp"
#include "clients/cli/acquire_sources.hpp"
#include "clients/io/pose_record.hpp"
#include "clients/lib/solve_client.hpp"
#include "storage/measurements.hpp"
#include "storage/names.hpp"

namespace colocate::cli {

using nlohmann::json;

// What one kind needs of a still tracker window: the sample it makes (or why it refuses one),
// its coverage so far, whether its requirement is met and what to do next.
class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::optional<storage::Measurement> Make(const acquire::StillSample& s,
                                                   std::string* refused) = 0;
  virtual void Taken(const acquire::StillSample& s) = 0;
  virtual bool Met() const = 0;
  virtual json Coverage() const = 0;
  virtual std::string Progress() const = 0;
  virtual std::string Advice() const = 0;
  virtual storage::ResultKind result_kind() const = 0;
  // What to do first (printed as guidance before the first sample); empty: nothing to add.
  virtual std::string Opening() const { return ""; }
  // The live preliminary result of the samples so far (the live status line shows it); empty:
  // the stage has none (yet).
  virtual std::string Preliminary() const { return ""; }
  // A reading of the arm's stream arrived (this host's clock, microseconds since the epoch).
  virtual void ArmArrived(std::int64_t /*arrival_us*/) {}
  // Whether the requirement's last word is the solve's own: the command then solves once the
  // coverage is met and asks NeedsMore whether to go on acquiring.
  virtual bool WantsTrialSolve() const { return false; }
  // After such a solve: true (with advice) when its reported uncertainty asks for more samples;
  // Met() is then false until they are taken.
  virtual bool NeedsMore(const client::SolveOutcome& /*outcome*/, std::string* /*advice*/) {
    return false;
  }
};

// The pivot solved on the still poses so far, as the live line shows it (the tip in the
// receiver frame and the residuals' RMS; `raw`: said to be of uncorrected readings); empty
// below 4 poses or while the poses do not determine it.
std::string PreliminaryPivot(const std::vector<Eigen::Isometry3d>& poses, bool raw);

class PivotStage : public Stage {
 public:
  PivotStage(bool raw, double min_spread_rad) : raw_(raw), min_spread_rad_(min_spread_rad) {}
  std::optional<storage::Measurement> Make(const acquire::StillSample& s, std::string*) override {
    return storage::PivotPose{io::ToPoseRecord(s.X_mean), raw_};
  }
  void Taken(const acquire::StillSample& s) override {
    taken_.push_back(s.X_mean);
    coverage_ = acquire::PivotCoverageOf(taken_);
    preliminary_ = PreliminaryPivot(taken_, raw_);
  }
  bool Met() const override { return coverage_.rotation_spread_rad >= min_spread_rad_; }
  json Coverage() const override {
    return {{"spread_deg", calib::RadToDeg(coverage_.rotation_spread_rad)},
            {"max_angle_deg", calib::RadToDeg(coverage_.max_angle_rad)}};
  }
  std::string Preliminary() const override { return preliminary_; }
  std::string Progress() const override {
    return "spread " + Fixed(calib::RadToDeg(coverage_.rotation_spread_rad)) + " of " +
           Fixed(calib::RadToDeg(min_spread_rad_)) + " degrees";
  }
  std::string Advice() const override {
    if (Met()) return "";
    if (coverage_.max_angle_rad < min_spread_rad_) {
      return "tilt the stylus further from the poses so far (widest angle " +
             Fixed(calib::RadToDeg(coverage_.max_angle_rad)) + " degrees)";
    }
    return "turn the stylus about another axis, or twist it about its own (spread " +
           Fixed(calib::RadToDeg(coverage_.rotation_spread_rad)) + " of " +
           Fixed(calib::RadToDeg(min_spread_rad_)) + " degrees about the least-turned axis)";
  }
  storage::ResultKind result_kind() const override { return storage::ResultKind::kPivot; }

 private:
  bool raw_;
  double min_spread_rad_;
  std::vector<Eigen::Isometry3d> taken_;
  acquire::PivotCoverage coverage_;
  std::string preliminary_;
};

// The rigid link: the arm's still readings with the receiver's. Coverage: samples near the
// transmitter (where its field is strong and the table starts), the 100 mm cells visited, and
// the cells of the sampled region (the box the visited cells span) still without a sample, the
// nearest to the stylus named: where the correction table would be interpolated from afar.
class LinkStage : public Stage {
 public:
  LinkStage(const acquire::JointWindow& arm, double near_mm, long min_near)
      : arm_(arm), near_mm_(near_mm), min_near_(min_near) {}
  std::optional<storage::Measurement> Make(const acquire::StillSample& s,
                                           std::string* refused) override {
    const auto psi = arm_.StillMean();
    if (!psi) {
      *refused = "the arm was moving while the tracker was still (joint deviation " +
                 Fixed(arm_.deviation_rad(), 4) + " rad): hold both still";
      return std::nullopt;
    }
    storage::TrackerLinkSample m;
    m.X_transmitter_receiver = io::ToPoseRecord(s.X_mean);
    m.has_joints = true;
    m.psi_rad = *psi;
    last_psi_ = *psi;
    return m;
  }
  void Taken(const acquire::StillSample& s) override {
    const Eigen::Vector3d p = s.X_mean.translation();
    if (p.norm() <= near_mm_) ++near_;
    last_cell_ = {static_cast<int>(std::floor(p.x() / kCellMm)),
                  static_cast<int>(std::floor(p.y() / kCellMm)),
                  static_cast<int>(std::floor(p.z() / kCellMm))};
    cells_.insert(last_cell_);
  }
  bool Met() const override { return near_ >= min_near_; }
  json Coverage() const override;
  std::string Progress() const override;
  std::string Advice() const override {
    if (Met()) return "";
    return "bring the stylus closer to the transmitter: " + std::to_string(near_) + " of " +
           std::to_string(min_near_) + " samples within " + Fixed(near_mm_, 0) + " mm";
  }
  storage::ResultKind result_kind() const override { return storage::ResultKind::kTracker; }

 private:
  const acquire::JointWindow& arm_;
  double near_mm_;
  long min_near_;
  long near_ = 0;
  std::array<double, 6> last_psi_{};
  using Cell = std::tuple<int, int, int>;
  static constexpr double kCellMm = 100.0;
  // The cells inside the box the visited cells span that have no sample yet (the sampled
  // region's holes), and the one nearest the last sample's cell.
  struct Holes {
    std::size_t count = 0;
    std::optional<Cell> nearest;
  };
  Holes FindHoles() const;
  std::set<Cell> cells_;
  Cell last_cell_{};
};

// Hotspot by touch (paper 4.4) at one fixed, precisely known point p_touched (transmitter
// frame, mm): each still hold is the receiver's pose with the hotspot on the point, in another
// orientation. raw: the readings as the tracker reports them (the server corrects them with
// the active tracker result); otherwise used as given. Requirement: the orientations' spread
// about their least-turned axis (as for the pivot: the offset is only as good as the turns
// that separate it from the point) at least min_spread_rad.
class TouchStage : public Stage {
 public:
  TouchStage(const Eigen::Vector3d& p_touched, bool raw, double min_spread_rad)
      : p_touched_(p_touched), raw_(raw), min_spread_rad_(min_spread_rad) {}
  std::optional<storage::Measurement> Make(const acquire::StillSample& s, std::string*) override;
  void Taken(const acquire::StillSample& s) override;
  bool Met() const override { return coverage_.rotation_spread_rad >= min_spread_rad_; }
  json Coverage() const override;
  std::string Progress() const override;
  std::string Advice() const override;
  storage::ResultKind result_kind() const override { return storage::ResultKind::kTouch; }
  std::string Preliminary() const override { return preliminary_; }

 private:
  Eigen::Vector3d p_touched_;
  bool raw_;
  double min_spread_rad_;
  std::vector<Eigen::Isometry3d> taken_;
  acquire::PivotCoverage coverage_;
  std::string preliminary_;
};

}  // namespace colocate::cli
