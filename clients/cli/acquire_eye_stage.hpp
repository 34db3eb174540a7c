#pragma once

// `colocate acquire --kind eye-alignment`: the user, looking with one eye, holds the PHANToM's
// probe tip on the line of sight through a screen marker and the sample is the raw alignment
// (storage::EyeAlignment, raw form): the head receiver's reading of the hold, the marker's screen
// coordinates and the arm's joint readings of the same moment.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clients/cli/acquire_stages.hpp"
#include "clients/lib/solve_client.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {

// The markers an eye alignment is made on, screen frame (x, y, mm; z = 0 on the surface).
// The default set: 3 x 3 over a 400 x 300 mm area centred on the screen (what
// clients/sim/workbench's view simulation uses).
std::vector<Eigen::Vector2d> DefaultEyeMarkers();
// From a CSV file with columns marker_x_mm and marker_y_mm (one marker per row, in the order
// the user is asked for them). Throws std::runtime_error naming the file, row and column; an
// empty file or more than 100 markers are refused.
std::vector<Eigen::Vector2d> ReadEyeMarkers(const std::string& path);

// Options of EyeStage; defaults as `colocate acquire --help` states them.
struct EyeStageOptions {
  storage::Eye eye = storage::Eye::kLeft;
  std::vector<Eigen::Vector2d> markers_mm = DefaultEyeMarkers();  // at least one
  // Alignments per marker at different depths (the tip at another distance from the screen):
  // lines through one marker at different depths cross at the eye. Default 2.
  int depths_per_marker = 2;
  // Two alignments of one marker count as different depths when the arm's joints differ by at
  // least this much (largest joint difference; about 10 mm of tip at the PHANToM's reach).
  // Default 0.02 rad.
  double min_depth_joint_rad = 0.02;
  // Pairing by time: the arm's newest reading must have arrived within this of the head's last
  // record of the hold (both stamped on arrival by this host's clock). Default 100 ms.
  double pair_tolerance_s = 0.1;
  // The requirement's last part: after a solve whose eye standard deviation (the server's
  // `<eye>_eye_stddev_mm`) exceeds this, one more round of markers. Default 3 mm (the server's
  // default activation limit); 0: none.
  double max_eye_stddev_mm = 3.0;
};

// Invariant: markers_ and depths_ have one entry per marker; the marker asked for next is
// markers_[taken % markers] (round robin, so the user and the guidance agree on it).
class EyeStage : public Stage {
 public:
  // Throws UsageError for no markers, depths_per_marker < 1, non-positive bounds.
  EyeStage(const acquire::JointWindow& arm, const EyeStageOptions& options);
  std::optional<storage::Measurement> Make(const acquire::StillSample& s,
                                           std::string* refused) override;
  void Taken(const acquire::StillSample& s) override;
  bool Met() const override;
  json Coverage() const override;
  std::string Progress() const override;
  std::string Advice() const override;
  storage::ResultKind result_kind() const override { return storage::ResultKind::kView; }
  std::string Opening() const override { return NextMarkerText(); }
  void ArmArrived(std::int64_t arrival_us) override { arm_arrival_us_ = arrival_us; }
  bool WantsTrialSolve() const override { return options_.max_eye_stddev_mm > 0; }
  bool NeedsMore(const client::SolveOutcome& outcome, std::string* advice) override;
  // After a trial solve: its eye standard deviation against the bound.
  std::string Preliminary() const override;

  // A resumed session: its `count` durable alignments were taken on the markers in order (the
  // guidance asked for them round robin), each round at another depth; the order continues at
  // marker count % markers, and each earlier round counts as one depth of its markers (their
  // joint readings are on the server, not here).
  void Restore(std::size_t count);

  // The marker index asked for next, and what the guidance says about it.
  std::size_t next_marker() const { return taken_ % options_.markers_mm.size(); }
  std::string NextMarkerText() const;

 private:
  const acquire::JointWindow& arm_;
  EyeStageOptions options_;
  std::size_t taken_ = 0;
  int extra_rounds_ = 0;  // rounds asked for by a solve's uncertainty
  std::size_t extra_from_ = 0;
  std::int64_t arm_arrival_us_ = 0;
  std::array<double, 6> last_psi_{};
  // Per marker: the joint readings of its alignments at distinct depths, and the depths of a
  // resumed session's earlier alignments (Restore).
  std::vector<std::vector<std::array<double, 6>>> depths_;
  std::vector<int> restored_depths_;
  int Depths(std::size_t marker) const {
    return static_cast<int>(depths_[marker].size()) + restored_depths_[marker];
  }
  double last_stddev_mm_ = 0.0;
};

// The eye-alignment options of `colocate acquire` (--eye, --user, --head-station, --markers,
// --depths-per-marker, --min-depth-joint-rad, --pair-tolerance-s, --max-eye-stddev-mm) into
// *options; enables the head station in *tracker besides its own. Returns the head station.
// Throws UsageError naming the option (missing --eye or --user, a station outside 1..4).
int EyeOptionsFrom(const Args& args, TrackerSpec* tracker, EyeStageOptions* options);

}  // namespace colocate::cli
