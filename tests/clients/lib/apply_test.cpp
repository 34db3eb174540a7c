// Decoding published state into calib/ values and applying it, checked against the calib code
// and against simulated truth (fixed seeds): tip positions from joint readings, corrected
// tracker poses, eye positions from head poses, world frames; and malformed messages refused
// naming the field.
#include "clients/lib/apply.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/head_frame.hpp"
#include "calib/registration/world_frame.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"
#include "idl/wire/wire.hpp"
#include "storage/names.hpp"
#include "tests/clients/lib/state_test_messages.hpp"

namespace colocate::client {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using testing::FieldOfError;

DeviceState DeviceMessage() {
  DeviceState msg;
  msg.workbench("bench-1");
  msg.revision(3);
  return msg;
}

TEST(ApplyTest, TipPositionFromJointsIsTheCalibratedKinematicsOnTheSimulatedArm) {
  sim::PhantomSimulatorOptions options;
  options.seed = 3;
  options.joint3 = calib::Joint3Convention::kAbsolute;  // the real device's third encoder
  const sim::PhantomSimulator simulator(options);
  calib::PhantomModel truth = simulator.data().model;
  truth.table = simulator.data().truth;
  DeviceState msg = DeviceMessage();
  msg.phantom(testing::PhantomTable(truth, 41));
  const DeviceCalibration device = DecodeDeviceState(msg);
  ASSERT_TRUE(device.phantom.has_value());
  EXPECT_EQ(device.phantom->table, truth.table);
  EXPECT_EQ(device.phantom->joint3, calib::Joint3Convention::kAbsolute);
  EXPECT_EQ(device.phantom_result_id, 41);

  double max_error_mm = 0.0;
  int grid1 = 0;
  for (const auto& s : simulator.data().samples) {
    const Eigen::Vector3d tip = TipPositionFromJoints(device, s.psi_rad);
    const Eigen::Vector3d expected = calib::TipPosition(
        truth.table, calib::ToTableJointAngles(s.psi_rad, calib::Joint3Convention::kAbsolute));
    EXPECT_EQ(tip, expected);
    if (s.grid == 1) {  // grid 1 is the reference frame: the tip is on the known grid point
      max_error_mm = std::max(max_error_mm, (tip - s.p_grid).norm());
      ++grid1;
    }
  }
  ASSERT_GT(grid1, 20);
  std::cout << "tip on " << grid1 << " grid-1 points: max distance " << max_error_mm
            << " mm from the known grid point (simulated placement noise only)\n";
  // Only the simulated placement noise (|N(0.5, 0.5)| mm) separates them.
  EXPECT_LT(max_error_mm, 3.0);

  calib::JointAngles bad{};
  bad[4] = kNaN;
  EXPECT_THROW(TipPositionFromJoints(device, bad), std::invalid_argument);
  EXPECT_THROW(TipPositionFromJoints(DecodeDeviceState(DeviceMessage()), bad),
               std::invalid_argument);  // no table
}

TEST(ApplyTest, CorrectedTrackerPosesMatchTheCalibrationAndApproachTheTruth) {
  sim::TrackerSimOptions options;
  options.seed = 2;
  options.interaction_samples = 1500;
  options.head_samples = 300;
  const sim::TrackerSimulation simulation = sim::SimulateTracker(options);
  const calib::TrackerCalibration calibration =
      calib::CalibrateTracker(sim::ReportedSamples(simulation.samples));
  DeviceState msg = DeviceMessage();
  TrackerRegistrationMsg reg;
  reg.present(true);
  reg.X_phantom_transmitter(testing::Pose(calibration.registration.X_phantom_transmitter));
  reg.X_stylus_receiver(testing::Pose(calibration.registration.X_stylus_receiver));
  reg.result_id(51);
  msg.tracker_registration(reg);
  msg.tracker_correction(testing::CorrectionTable(*calibration.table, 52));
  const DeviceCalibration device = DecodeDeviceState(msg);
  ASSERT_TRUE(device.tracker_registration && device.tracker_correction);
  EXPECT_EQ(device.tracker_correction->nodes().size(), calibration.table->nodes().size());
  EXPECT_EQ(device.tracker_correction_result_id, 52);

  double raw_sq = 0.0, corrected_sq = 0.0;
  int in_table = 0;
  for (const auto& s : simulation.samples) {
    if (s.region != sim::TrackerRegion::kInteraction) continue;
    const auto& reading = s.sample.X_transmitter_receiver_measured;
    const calib::PhantomFramePose got = CorrectedReceiverPose(device, reading);
    const calib::PhantomFramePose want = calib::CorrectToPhantomFrame(
        calibration.table->View(), calibration.registration.X_phantom_transmitter, reading);
    EXPECT_EQ(got.in_table, want.in_table);
    EXPECT_LT((got.X_phantom_receiver.matrix() - want.X_phantom_receiver.matrix()).norm(), 1e-9);
    EXPECT_FLOAT_EQ(got.predicted_error_mm, want.predicted_error_mm);
    if (!got.in_table) continue;
    ++in_table;
    const Eigen::Vector3d p_true =
        simulation.truth.X_phantom_transmitter * s.X_transmitter_receiver_true.translation();
    const Eigen::Vector3d p_raw =
        calibration.registration.X_phantom_transmitter * reading.translation();
    raw_sq += (p_raw - p_true).squaredNorm();
    corrected_sq += (got.X_phantom_receiver.translation() - p_true).squaredNorm();
  }
  ASSERT_GT(in_table, 1000);
  const double raw_rms = std::sqrt(raw_sq / in_table);
  const double corrected_rms = std::sqrt(corrected_sq / in_table);
  std::cout << "interaction region, " << in_table << " readings: position rms raw " << raw_rms
            << " mm, corrected " << corrected_rms << " mm (against the simulated truth)\n";
  EXPECT_LT(corrected_rms, 0.5 * raw_rms);
  EXPECT_LT(corrected_rms, 2.0);

  // Beyond the grid the decoded table predicts, as the calibration's does, the error at the
  // reading's own position (the range model travels in the message), not one far figure: a
  // reading twice as far from the transmitter is predicted 2^n times the error.
  const calib::TableTrust& trust = device.tracker_correction->trust();
  ASSERT_TRUE(trust.range_error.Valid());
  EXPECT_EQ(trust.range_error.at_1m_mm, calibration.table->trust().range_error.at_1m_mm);
  EXPECT_EQ(trust.range_error.exponent, calibration.table->trust().range_error.exponent);
  EXPECT_EQ(trust.range_floor_mm, calibration.table->trust().range_floor_mm);
  const calib::Box3& box = calibration.table->regions().front();
  const Eigen::Vector3d far_out = box.max_mm + 2.0 * (box.max_mm - box.min_mm);
  Eigen::Isometry3d near_reading = Eigen::Isometry3d::Identity(), far_reading = near_reading;
  near_reading.translation() = far_out;
  far_reading.translation() = 2.0 * far_out;
  const auto near_pose = CorrectedReceiverPose(device, near_reading);
  const auto far_pose = CorrectedReceiverPose(device, far_reading);
  ASSERT_FALSE(near_pose.in_table);
  EXPECT_DOUBLE_EQ(near_pose.predicted_error_mm, trust.FarErrorAt(far_out));
  EXPECT_NEAR(far_pose.predicted_error_mm / near_pose.predicted_error_mm,
              std::pow(2.0, trust.range_error.exponent), 1e-9);

  // Without a table the reading is only re-expressed; without a registration it is an error.
  DeviceState no_table = DeviceMessage();
  no_table.tracker_registration(reg);
  const auto pass = CorrectedReceiverPose(
      DecodeDeviceState(no_table), simulation.samples[0].sample.X_transmitter_receiver_measured);
  EXPECT_FALSE(pass.in_table);
  EXPECT_THROW(
      CorrectedReceiverPose(DecodeDeviceState(DeviceMessage()), Eigen::Isometry3d::Identity()),
      std::invalid_argument);
}

TEST(ApplyTest, EyePositionsFromAHeadPoseAreTheCalibratedOffsetsCarriedByThePose) {
  sim::ViewSimulationOptions left_options;
  left_options.seed = 5;
  const sim::ViewSimulation left = sim::SimulateViewCalibration(left_options);
  sim::ViewSimulationOptions right_options = left_options;
  right_options.eye = sim::EyeSide::kRight;
  const sim::ViewSimulation right = sim::SimulateViewCalibration(right_options);
  const calib::EyeCalibration left_cal = calib::CalibrateEye(left.alignments);
  const calib::EyeCalibration right_cal = calib::CalibrateEye(right.alignments);
  const calib::HeadFrame head =
      calib::ComputeHeadFrame(left_cal.p_receiver_eye, left_cal.covariance_mm2,
                              right_cal.p_receiver_eye, right_cal.covariance_mm2);

  UserProfile msg = testing::ProfileMessage("alice", "", 4);
  msg.left_eye(testing::Eye(left_cal.p_receiver_eye, 61));
  msg.right_eye(testing::Eye(right_cal.p_receiver_eye, 62));
  msg.has_head_frame(true);
  msg.X_receiver_head(testing::Pose(head.X_receiver_head));
  msg.eye_separation_mm(head.eye_separation_mm);
  const Profile profile = DecodeProfile(msg);
  ASSERT_TRUE(profile.left_eye && profile.right_eye && profile.X_receiver_head);
  EXPECT_EQ(profile.left_eye->p_receiver_eye, left_cal.p_receiver_eye);
  EXPECT_LT((profile.X_receiver_head->matrix() - head.X_receiver_head.matrix()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(*profile.eye_separation_mm, head.eye_separation_mm);

  double max_error_mm = 0.0;
  for (const auto& a : left.alignments) {
    const EyePositions eyes = EyePositionsInWorld(profile, a.X_world_receiver);
    ASSERT_TRUE(eyes.p_world_left_eye && eyes.p_world_right_eye);
    EXPECT_LT((*eyes.p_world_left_eye - a.X_world_receiver * left_cal.p_receiver_eye).norm(), 1e-9);
    // Against the truth: the simulated eye carried by the same (noisy) head pose.
    max_error_mm = std::max(
        max_error_mm, (*eyes.p_world_left_eye - a.X_world_receiver * left.p_receiver_eye).norm());
    EXPECT_EQ(EyePositionInWorld(profile, EYE_RIGHT, a.X_world_receiver), *eyes.p_world_right_eye);
  }
  std::cout << "left eye in the world frame: max error " << max_error_mm
            << " mm against the simulated truth over " << left.alignments.size() << " poses\n";
  EXPECT_LT(max_error_mm, 3.0);

  // A user with one eye calibrated so far: that eye only.
  UserProfile one_eye = testing::ProfileMessage("bob", "", 1);
  one_eye.left_eye(testing::Eye(left_cal.p_receiver_eye, 63));
  const Profile bob = DecodeProfile(one_eye);
  EXPECT_TRUE(bob.left_eye.has_value());
  EXPECT_FALSE(bob.right_eye.has_value());
  EXPECT_FALSE(bob.X_receiver_head.has_value());
  EXPECT_FALSE(EyePositionsInWorld(bob, Eigen::Isometry3d::Identity()).p_world_right_eye);
  EXPECT_THROW(EyePositionInWorld(bob, EYE_RIGHT, Eigen::Isometry3d::Identity()),
               std::invalid_argument);
}

TEST(ApplyTest, WorldFramesAndHotspotsDecodeToTheCalibValues) {
  const calib::WorldFrame frame =
      calib::ComputeWorldFrame(Eigen::Vector3d(100, -50, 3), Eigen::Vector3d(1, 0.2, 0),
                               Eigen::Vector3d(-0.1, 1, 0.05), calib::Handedness::kLeft);
  UserProfile msg = testing::ProfileMessage("alice", "sculpt", 2);
  LocalFrameMsg local;
  local.present(true);
  local.p_screen_origin_mm(testing::A3(frame.origin()));
  const Eigen::Matrix3d R = frame.X_parent_local.linear();
  for (int i = 0; i < 9; ++i) local.R_screen_local()[static_cast<std::size_t>(i)] = R(i / 3, i % 3);
  local.left_handed(true);
  local.result_id(71);
  msg.world_frame(local);
  HotspotMsg hotspot;
  hotspot.tool("stylus");
  hotspot.method(RESULT_PIVOT);
  hotspot.p_receiver_tip_mm({1.8, -2.4, 151.5});
  msg.hotspots().push_back(hotspot);
  const Profile profile = DecodeProfile(msg);
  ASSERT_TRUE(profile.world_frame.has_value());
  EXPECT_TRUE(profile.world_frame->left_handed);
  EXPECT_LT((profile.world_frame->X_screen_local.matrix() - frame.X_parent_local.matrix()).norm(),
            1e-12);
  EXPECT_LT(ScreenToLocal(*profile.world_frame, frame.origin()).norm(), 1e-12);
  const Eigen::Vector3d p_local(10, 20, 30);
  EXPECT_LT((ScreenToLocal(*profile.world_frame, frame.X_parent_local * p_local) - p_local).norm(),
            1e-9);
  const Hotspot* stylus = profile.FindHotspot("stylus");
  ASSERT_NE(stylus, nullptr);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(5, 6, 7);
  EXPECT_LT((HotspotInWorld(*stylus, X) - Eigen::Vector3d(6.8, 3.6, 158.5)).norm(), 1e-12);
  EXPECT_EQ(profile.FindHotspot("glove"), nullptr);
}

// The client checks a world frame with the project's one rotation tolerance (the server's): a
// frame within it decodes to its nearest frame of that handedness, one beyond it is refused.
TEST(ApplyTest, WorldFramesWithinTheRotationToleranceDecodeToTheNearestFrame) {
  for (const bool left_handed : {false, true}) {
    UserProfile msg = testing::ProfileMessage("alice", "sculpt", 2);
    LocalFrameMsg local;
    local.present(true);
    // 4e-4 of shear: within calib::kRotationTolerance (1e-3), beyond the 1e-6 the client had.
    const double z = left_handed ? -1.0 : 1.0;
    local.R_screen_local({1.0, 4e-4, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, z});
    local.left_handed(left_handed);
    msg.world_frame(local);
    const Profile profile = DecodeProfile(msg);
    ASSERT_TRUE(profile.world_frame.has_value());
    const Eigen::Matrix3d R = profile.world_frame->X_screen_local.linear();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), z, 1e-12);
    EXPECT_NEAR(R(0, 1), 2e-4, 1e-6);  // the nearest rotation splits the shear
  }
  UserProfile msg = testing::ProfileMessage("alice", "sculpt", 2);
  LocalFrameMsg sheared;
  sheared.present(true);
  sheared.R_screen_local({1.0, 2e-3, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0});
  msg.world_frame(sheared);
  EXPECT_EQ(FieldOfError([&] { DecodeProfile(msg); }), "world_frame.R_screen_local");
}

// A profile lists every application of the database, which holds at most
// storage::kMaxApplications (tests/storage/store_test): that many decode, one more is refused.
TEST(ApplyTest, AProfileListsAsManyApplicationsAsADatabaseHolds) {
  UserProfile p = testing::ProfileMessage("alice", "", 1);
  std::vector<std::string> names;
  for (std::size_t i = 0; i < storage::kMaxApplications; ++i) {
    names.push_back("app" + std::to_string(i));
  }
  p.applications(names);
  EXPECT_EQ(DecodeProfile(p).applications.size(), storage::kMaxApplications);
  names.push_back("one-more");
  p.applications(names);
  EXPECT_EQ(FieldOfError([&] { DecodeProfile(p); }), "applications");
}

TEST(ApplyTest, MalformedMessagesAreRefusedNamingTheField) {
  UserProfile p = testing::ProfileMessage("alice", "", 1);
  p.left_eye(testing::Eye(Eigen::Vector3d(1, kNaN, 3), 1));
  EXPECT_EQ(FieldOfError([&] { DecodeProfile(p); }), "left_eye.p_receiver_eye_mm[1]");

  p = testing::ProfileMessage("alice", "", 1);
  p.has_head_frame(true);
  p.eye_separation_mm(64.0);
  PoseMsg bad_pose;
  bad_pose.q_wxyz({0.9, 0.0, 0.0, 0.0});
  p.X_receiver_head(bad_pose);
  EXPECT_EQ(FieldOfError([&] { DecodeProfile(p); }), "X_receiver_head.q_wxyz");

  p = testing::ProfileMessage("alice", "", 1);
  LocalFrameMsg sheared;
  sheared.present(true);
  sheared.R_screen_local({1, 0.3, 0, 0, 1, 0, 0, 0, 1});
  p.world_frame(sheared);
  EXPECT_EQ(FieldOfError([&] { DecodeProfile(p); }), "world_frame.R_screen_local");

  p = testing::ProfileMessage("", "", 1);
  EXPECT_EQ(FieldOfError([&] { DecodeProfile(p); }), "user");

  p = testing::ProfileMessage("alice", "", 1);
  ResultRefMsg ref;
  ref.kind(static_cast<ResultKindCode>(42));
  p.results().push_back(ref);
  EXPECT_EQ(FieldOfError([&] { DecodeProfile(p); }), "results[0].kind");

  DeviceState d = DeviceMessage();
  CorrectionTableMsg table;
  table.present(true);
  table.spacing_mm(50.0);
  table.dims({2, 2, 3});
  table.nodes().resize(11);
  d.tracker_correction(table);
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(d); }), "tracker_correction.nodes");
  table.dims({2, 1, 3});
  d.tracker_correction(table);
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(d); }), "tracker_correction.dims[1]");
  table.dims({100000, 100000, 100000});  // a million-node claim is refused before allocating
  d.tracker_correction(table);
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(d); }), "tracker_correction.dims");
  // The default limit is the most a server stores and publishes: one node more is refused.
  const int side = static_cast<int>(std::cbrt(static_cast<double>(storage::kMaxCorrectionNodes)));
  table.dims({side, side, static_cast<int>(storage::kMaxCorrectionNodes / (side * side)) + 1});
  d.tracker_correction(table);
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(d); }), "tracker_correction.dims");
  table.dims({side, side, static_cast<int>(storage::kMaxCorrectionNodes / (side * side))});
  d.tracker_correction(table);  // within the limit: refused only for holding no nodes
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(d); }), "tracker_correction.nodes");

  // The trust figures are checked by name: finite, >= 0, the exponent within [0, 8].
  d = DeviceMessage();
  sim::TrackerSimOptions tracker_options;
  tracker_options.seed = 2;
  const calib::TrackerCalibration tracker =
      calib::CalibrateTracker(sim::ReportedSamples(sim::SimulateTracker(tracker_options).samples));
  const CorrectionTableMsg good = testing::CorrectionTable(*tracker.table, 52);
  d.tracker_correction(good);
  EXPECT_NO_THROW(DecodeDeviceState(d));
  struct Bad {
    void (CorrectionTableMsg::*set)(double);
    double value;
    const char* field;
  };
  for (const Bad& bad :
       {Bad{&CorrectionTableMsg::margin_mm, -1.0, "tracker_correction.margin_mm"},
        Bad{&CorrectionTableMsg::far_error_mm, kNaN, "tracker_correction.far_error_mm"},
        Bad{&CorrectionTableMsg::range_error_at_1m_mm, kNaN,
            "tracker_correction.range_error_at_1m_mm"},
        Bad{&CorrectionTableMsg::range_error_at_1m_mm, -2.0,
            "tracker_correction.range_error_at_1m_mm"},
        Bad{&CorrectionTableMsg::range_error_exponent, 9.0,
            "tracker_correction.range_error_exponent"},
        Bad{&CorrectionTableMsg::range_error_exponent, -0.5,
            "tracker_correction.range_error_exponent"},
        Bad{&CorrectionTableMsg::range_error_floor_mm, std::numeric_limits<double>::infinity(),
            "tracker_correction.range_error_floor_mm"}}) {
    CorrectionTableMsg t = good;
    (t.*bad.set)(bad.value);
    d.tracker_correction(t);
    EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(d); }), bad.field) << bad.value;
  }

  d = DeviceMessage();
  PhantomTableMsg phantom;
  phantom.present(true);
  phantom.rows()[3].alpha_rad(kNaN);
  d.phantom(phantom);
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(d); }), "phantom.rows[3].alpha_rad");
}

}  // namespace
}  // namespace colocate::client
