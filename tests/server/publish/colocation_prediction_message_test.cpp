// server/publish: the profile's predicted colocation error reads each stage's declared figure
// from where the solvers store it, and says which is missing rather than publishing a guess.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "calib/geometry/rotation.hpp"
#include "calib/visual/colocation_prediction.hpp"
#include "server/publish/state_messages.hpp"

namespace colocate::server {
namespace {

storage::ProfileEntry Entry(storage::ResultKind kind, std::int64_t id, storage::Json estimate,
                            storage::Json uncertainty, storage::Json metrics) {
  storage::ProfileEntry entry;
  entry.result.id = id;
  entry.result.slot.kind = kind;
  entry.result.estimate = std::move(estimate);
  entry.result.uncertainty = std::move(uncertainty);
  entry.result.metrics = std::move(metrics);
  return entry;
}

// The four device stages as the solvers store their figures (server/solve).
storage::Profile Stages() {
  storage::Profile p;
  p.user = "ana";
  p.entries.push_back(Entry(storage::ResultKind::kPhantom, 1, storage::Json::object(),
                            storage::Json::object(), {{"acceptance", {{"tip_std_dev_mm", 0.48}}}}));
  p.entries.push_back(Entry(storage::ResultKind::kTracker, 2, storage::Json::object(),
                            storage::Json::object(),
                            {{"heldout_position_rms_mm", 1.1},
                             {"heldout_count", 120},
                             {"fit_after_orientation_rms_deg", 0.2}}));
  p.entries.push_back(
      Entry(storage::ResultKind::kScreen, 3, {{"translation_mm", {10.0, -250.0, -40.0}}},
            {{"rotation_deg", {0.02, 0.03, 0.01}}, {"translation_mm", {0.1, 0.2, 0.15}}},
            storage::Json::object()));
  p.entries.push_back(Entry(storage::ResultKind::kProjector, 4, storage::Json::object(),
                            storage::Json::object(), {{"leave_one_out_rms_mm", 0.35}}));
  p.entries.back().result.solver_options = {{"noise", {{"marker_mm", 0.1}}}};
  return p;
}

UserProfile WithEyes() {
  UserProfile msg;
  msg.left_eye().present(true);
  msg.left_eye().p_receiver_eye_mm({-31.0, -42.0, 24.0});
  msg.left_eye().stddev_mm({0.8, 0.9, 1.5});
  msg.right_eye().present(true);
  msg.right_eye().p_receiver_eye_mm({31.0, -42.0, 24.0});
  msg.right_eye().stddev_mm({0.7, 1.0, 1.6});
  msg.has_head_frame(true);
  msg.X_receiver_head().p_mm({0.0, -42.0, 24.0});
  msg.X_receiver_head().q_wxyz({1.0, 0.0, 0.0, 0.0});
  return msg;
}

// What the stored figures of Stages() and WithEyes() say, as calib takes them.
calib::ChainUncertainty Expected() {
  calib::ChainUncertainty u;
  u.phantom_tip_mm = 0.48;
  u.head_position_mm = 1.1;
  u.head_orientation_rad = calib::DegToRad(0.2) / std::sqrt(3.0);
  // Only standard deviations stored: a diagonal covariance.
  const Eigen::Vector3d rotation_rad = Eigen::Vector3d(0.02, 0.03, 0.01) * calib::DegToRad(1.0);
  u.screen_covariance.diagonal() << rotation_rad.cwiseAbs2(), 0.01, 0.04, 0.0225;
  u.p_screen_phantom_mm = {10.0, -250.0, -40.0};
  // The leave-one-out RMS less the left-out point's own reading error (2-D).
  u.projector_mm = std::sqrt(0.35 * 0.35 - 2.0 * 0.1 * 0.1);
  u.p_receiver_left_eye_mm = {-31.0, -42.0, 24.0};
  u.left_eye_covariance_mm2 = Eigen::Vector3d(0.64, 0.81, 2.25).asDiagonal();
  u.p_receiver_right_eye_mm = {31.0, -42.0, 24.0};
  u.right_eye_covariance_mm2 = Eigen::Vector3d(0.49, 1.0, 2.56).asDiagonal();
  u.X_receiver_head.translation() = Eigen::Vector3d(0.0, -42.0, 24.0);
  return u;
}

TEST(PredictedColocationMessage, IsTheChainsPredictionFromTheStoredFigures) {
  const PredictedColocationMsg m = PredictedColocationFor(Stages(), WithEyes());
  ASSERT_TRUE(m.present()) << m.missing();
  const calib::ColocationPrediction expected = calib::PredictColocation(Expected());
  EXPECT_DOUBLE_EQ(m.rms_mm(), expected.rms_mm);
  EXPECT_DOUBLE_EQ(m.p95_mm(), expected.p95_mm);
  EXPECT_DOUBLE_EQ(m.phantom_mm(), expected.phantom_mm);
  EXPECT_DOUBLE_EQ(m.screen_mm(), expected.screen_mm);
  EXPECT_DOUBLE_EQ(m.tracker_mm(), expected.tracker_mm);
  EXPECT_DOUBLE_EQ(m.eyes_mm(), expected.eyes_mm);
  EXPECT_DOUBLE_EQ(m.projector_mm(), expected.projector_mm);
  EXPECT_GT(m.rms_mm(), 0.0);
  // Served from the cache the second time: the same figure.
  EXPECT_EQ(PredictedColocationFor(Stages(), WithEyes()).rms_mm(), m.rms_mm());
}

// The viewing geometry is the workbench's (`colocate-server --viewing-geometry`): a standing
// user farther from the screen gets another prediction, computed over that geometry and cached
// under it (the default's cached figure is not served for it, nor its figure for the default).
TEST(PredictedColocationMessage, AnotherViewingGeometryChangesThePrediction) {
  const PredictedColocationMsg seated = PredictedColocationFor(Stages(), WithEyes());
  ASSERT_TRUE(seated.present()) << seated.missing();
  calib::ColocationGeometry standing;
  standing.p_screen_head_mm = Eigen::Vector3d(0.0, -300.0, 1100.0);
  standing.tip_half_extent_mm = Eigen::Vector3d(300.0, 200.0, 80.0);
  standing.p_screen_tip_mm = Eigen::Vector3d(0.0, 0.0, 250.0);
  const PredictedColocationMsg far = PredictedColocationFor(Stages(), WithEyes(), standing);
  ASSERT_TRUE(far.present()) << far.missing();
  std::printf("predicted colocation rms: seated (default) %.2f mm, standing %.2f mm\n",
              seated.rms_mm(), far.rms_mm());
  EXPECT_DOUBLE_EQ(far.rms_mm(), calib::PredictColocation(Expected(), standing).rms_mm);
  EXPECT_GT(std::abs(far.rms_mm() - seated.rms_mm()), 0.01 * seated.rms_mm())
      << "seated " << seated.rms_mm() << " mm, standing " << far.rms_mm() << " mm";
  EXPECT_EQ(PredictedColocationFor(Stages(), WithEyes()).rms_mm(), seated.rms_mm());
  // An invalid geometry is no prediction, named.
  calib::ColocationGeometry through;
  through.p_screen_tip_mm.z() = 20.0;
  const PredictedColocationMsg none = PredictedColocationFor(Stages(), WithEyes(), through);
  EXPECT_FALSE(none.present());
  EXPECT_NE(none.missing().find("viewing geometry: p_screen_tip_mm"), std::string::npos)
      << none.missing();
}

TEST(PredictedColocationMessage, NamesWhatIsMissingInsteadOfGuessing) {
  UserProfile one_eye = WithEyes();
  one_eye.right_eye().present(false);
  PredictedColocationMsg m = PredictedColocationFor(Stages(), one_eye);
  EXPECT_FALSE(m.present());
  EXPECT_EQ(m.missing(), "both eyes must be calibrated");

  storage::Profile no_projector = Stages();
  no_projector.entries.pop_back();
  m = PredictedColocationFor(no_projector, WithEyes());
  EXPECT_FALSE(m.present());
  EXPECT_EQ(m.missing(), "no active projector result");

  // A tracker solved without a held-out check has no held-out figure; its in-sample fit, which
  // a table can drive to zero, is not taken instead.
  storage::Profile no_heldout = Stages();
  no_heldout.entries[1].result.metrics.erase("heldout_position_rms_mm");
  m = PredictedColocationFor(no_heldout, WithEyes());
  EXPECT_FALSE(m.present());
  EXPECT_EQ(m.missing(), "result 2 (tracker) metrics.heldout_position_rms_mm is not stored");

  storage::Profile none_held_out = Stages();
  none_held_out.entries[1].result.metrics["heldout_count"] = 0;
  m = PredictedColocationFor(none_held_out, WithEyes());
  EXPECT_FALSE(m.present());
  EXPECT_EQ(m.missing(),
            "result 2 (tracker) metrics.heldout_count: no held-out reading was checked");

  UserProfile no_head = WithEyes();
  no_head.has_head_frame(false);
  m = PredictedColocationFor(Stages(), no_head);
  EXPECT_FALSE(m.present());
  EXPECT_EQ(m.missing(), "the user's head frame is not calibrated");

  storage::Profile negative = Stages();
  negative.entries[0].result.metrics["acceptance"]["tip_std_dev_mm"] = -1.0;
  m = PredictedColocationFor(negative, WithEyes());
  EXPECT_FALSE(m.present());
  EXPECT_NE(m.missing().find("acceptance.tip_std_dev_mm is -1"), std::string::npos) << m.missing();

  // A finite but absurd figure breaks the geometry or overflows: withheld with the reason, never
  // published as inf.
  storage::Profile absurd = Stages();
  absurd.entries[0].result.metrics["acceptance"]["tip_std_dev_mm"] = 1e300;
  m = PredictedColocationFor(absurd, WithEyes());
  EXPECT_FALSE(m.present());
  EXPECT_FALSE(m.missing().empty());

  UserProfile bad_eye = WithEyes();
  bad_eye.left_eye().stddev_mm({0.8, std::nan(""), 1.5});
  m = PredictedColocationFor(Stages(), bad_eye);
  EXPECT_FALSE(m.present());
  EXPECT_NE(m.missing().find("left_eye_covariance_mm2: must be finite"), std::string::npos)
      << m.missing();
}

TEST(PredictedColocationMessage, TakesTheScreensFullCovarianceWhereStored) {
  // Rotation and translation of X_screen_phantom correlate strongly (the base the rotation
  // turns about is far from the touched screen); the stored covariance keeps that.
  storage::Profile profile = Stages();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  covariance.diagonal() << 1e-7, 1e-7, 1e-7, 0.04, 0.04, 0.04;
  covariance(0, 4) = covariance(4, 0) = -0.9 * std::sqrt(1e-7 * 0.04);
  storage::Json rows = storage::Json::array();
  for (int r = 0; r < 6; ++r) {
    storage::Json row = storage::Json::array();
    for (int c = 0; c < 6; ++c) row.push_back(covariance(r, c));
    rows.push_back(row);
  }
  profile.entries[2].result.uncertainty["covariance"] = rows;
  const PredictedColocationMsg m = PredictedColocationFor(profile, WithEyes());
  ASSERT_TRUE(m.present()) << m.missing();
  calib::ChainUncertainty u = Expected();
  u.screen_covariance = covariance;
  EXPECT_DOUBLE_EQ(m.screen_mm(), calib::PredictColocation(u).screen_mm);

  profile.entries[2].result.uncertainty["covariance"][5] = {1.0};
  EXPECT_EQ(PredictedColocationFor(profile, WithEyes()).missing(),
            "result 3 (screen) uncertainty.covariance[5]: expected 6 numbers");
}

TEST(PredictedColocationMessage, TakesEachEyesFullCovarianceFromItsViewResult) {
  // An eye's error runs mostly along its lines of sight: the off-diagonal terms the stored
  // covariance has and the published standard deviations lose.
  const Eigen::Matrix3d left =
      (Eigen::Matrix3d() << 0.16, 0.04, -0.21, 0.04, 0.16, -0.21, -0.21, -0.21, 1.22).finished();
  storage::Profile profile = Stages();
  storage::ProfileEntry view;
  view.result.id = 9;
  view.result.slot.kind = storage::ResultKind::kView;
  view.result.slot.eye = storage::Eye::kLeft;
  view.result.estimate = {{"eye_offset_covariance_mm2",
                           {{0.16, 0.04, -0.21}, {0.04, 0.16, -0.21}, {-0.21, -0.21, 1.22}}}};
  profile.entries.push_back(view);
  const PredictedColocationMsg with_covariance = PredictedColocationFor(profile, WithEyes());
  ASSERT_TRUE(with_covariance.present()) << with_covariance.missing();
  calib::ChainUncertainty u = Expected();
  u.left_eye_covariance_mm2 = left;
  EXPECT_DOUBLE_EQ(with_covariance.eyes_mm(), calib::PredictColocation(u).eyes_mm);

  profile.entries.back().result.estimate["eye_offset_covariance_mm2"][2] = {1.0, 2.0};
  const PredictedColocationMsg malformed = PredictedColocationFor(profile, WithEyes());
  EXPECT_FALSE(malformed.present());
  EXPECT_NE(malformed.missing().find("result 9 (view) estimate.eye_offset_covariance_mm2"),
            std::string::npos)
      << malformed.missing();
}

}  // namespace
}  // namespace colocate::server
