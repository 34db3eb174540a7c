// The server's view solve: each eye's offset against the simulated truth, and the head frame
// once both eyes of the user are known (solved together, or one after the other).
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "clients/sim/registration/view_simulator.hpp"
#include "tests/server/solve/solve_test_support.hpp"

namespace colocate::server::testing {
namespace {

using storage::Eye;
using storage::MeasurementKind;
using storage::ResultKind;
using storage::ResultStatus;

class ViewSolveTest : public SolveTest {
 protected:
  // Records one eye's simulated alignments as session "<user>-<eye>" and returns the truth.
  sim::ViewSimulation RecordEye(const std::string& user, sim::EyeSide side, unsigned seed,
                                const std::optional<std::string>& application = std::nullopt,
                                double tip_noise_mm = 0.5, double max_tip_fraction = 0.6) {
    sim::ViewSimulationOptions options;
    options.seed = seed;
    options.eye = side;
    options.tip_noise_mm = tip_noise_mm;
    options.max_tip_fraction = max_tip_fraction;
    options.min_tip_fraction = std::min(options.min_tip_fraction, 0.5 * max_tip_fraction);
    const sim::ViewSimulation simulation = sim::SimulateViewCalibration(options);
    std::vector<storage::Measurement> measurements;
    for (const auto& a : simulation.alignments) {
      storage::EyeAlignment m;
      m.eye = side == sim::EyeSide::kLeft ? Eye::kLeft : Eye::kRight;
      m.X_frame_head = io::ToPoseRecord(a.X_world_receiver);
      m.p_marker_mm = io::ToArray3(a.p_world_marker);
      m.p_tip_mm = io::ToArray3(a.p_world_tip);
      measurements.push_back(m);
    }
    const std::string name = user + (side == sim::EyeSide::kLeft ? "-left" : "-right");
    Record(name, MeasurementKind::kEyeAlignment, kScreen, measurements, user, application);
    return simulation;
  }

  SolveJob ViewJob(const std::string& user, std::vector<std::string> sessions) const {
    SolveJob job = Job(ResultKind::kView, std::move(sessions));
    job.user = user;
    return job;
  }
};

TEST_F(ViewSolveTest, OneEyeYieldsThatEyeThenTheSecondEyeYieldsTheHead) {
  const sim::ViewSimulation left = RecordEye("alice", sim::EyeSide::kLeft, 11);
  const sim::ViewSimulation right = RecordEye("alice", sim::EyeSide::kRight, 12);

  const SolveOutcome first = Run(ViewJob("alice", {"alice-left"}));
  ASSERT_EQ(first.status, SolveStatus::kOk) << first.message;
  ASSERT_EQ(first.results.size(), 1u);
  const storage::ResultRecord& left_result = first.results[0];
  EXPECT_EQ(left_result.slot.eye, Eye::kLeft);
  EXPECT_EQ(left_result.slot.scope, storage::Scope::kUser);
  EXPECT_EQ(left_result.slot.user, "alice");
  EXPECT_EQ(left_result.status, ResultStatus::kActive);
  const Eigen::Vector3d left_eye = Vector(left_result.estimate.at("eye_offset_mm"));
  std::cout << "left eye error " << (left_eye - left.p_receiver_eye).norm() << " mm\n";
  EXPECT_LT((left_eye - left.p_receiver_eye).norm(), 2.0);
  ASSERT_EQ(first.warnings.size(), 1u);
  EXPECT_NE(first.warnings[0].find("no right eye"), std::string::npos) << first.warnings[0];
  StoreAll(first);

  const SolveOutcome second = Run(ViewJob("alice", {"alice-right"}));
  ASSERT_EQ(second.status, SolveStatus::kOk) << second.message;
  ASSERT_EQ(second.results.size(), 2u);
  EXPECT_EQ(second.results[0].slot.eye, Eye::kRight);
  const Eigen::Vector3d right_eye = Vector(second.results[0].estimate.at("eye_offset_mm"));
  EXPECT_LT((right_eye - right.p_receiver_eye).norm(), 2.0);
  const storage::ResultRecord& head = second.results[1];
  EXPECT_FALSE(head.slot.eye.has_value());
  EXPECT_EQ(head.slot.kind, ResultKind::kView);
  EXPECT_EQ(head.status, ResultStatus::kActive);
  EXPECT_EQ(head.estimate.at("kind"), "view_head");
  // The head result names both eyes' sessions, the stored left eye's included.
  EXPECT_EQ(head.source_sessions, (std::vector<std::string>{"alice-left", "alice-right"}));
  const double true_separation = (right.p_receiver_right_eye - left.p_receiver_left_eye).norm();
  const double separation = head.estimate.at("eye_separation_mm").get<double>();
  std::cout << "eye separation error " << std::abs(separation - true_separation) << " mm\n";
  EXPECT_LT(std::abs(separation - true_separation), 2.0);
  EXPECT_NEAR(Metric(second, "eye_separation_mm"), separation, 1e-12);
  EXPECT_LT((Vector(head.estimate.at("left_eye_offset_mm")) - left_eye).norm(), 1e-9);
  EXPECT_EQ(StoreAll(second).size(), 2u);
}

TEST_F(ViewSolveTest, BothEyesTogetherYieldThreeResults) {
  RecordEye("bob", sim::EyeSide::kLeft, 21);
  RecordEye("bob", sim::EyeSide::kRight, 22);
  SolveJob job = ViewJob("bob", {"bob-left", "bob-right"});
  job.options_json = R"({"pupillometer_mm": 64.0, "tolerance_mm": 3.0})";
  const SolveOutcome outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  ASSERT_EQ(outcome.results.size(), 3u);
  EXPECT_EQ(outcome.results[0].slot.eye, Eye::kLeft);
  EXPECT_EQ(outcome.results[1].slot.eye, Eye::kRight);
  EXPECT_FALSE(outcome.results[2].slot.eye.has_value());
  EXPECT_NEAR(outcome.results[2].estimate.at("pupillometer_mm").get<double>(), 64.0, 1e-12);

  // A pupillometer far off keeps the head result a candidate, the eyes stay active.
  job.options_json = R"({"pupillometer_mm": 58.0})";
  const SolveOutcome disagreeing = Run(job);
  ASSERT_EQ(disagreeing.status, SolveStatus::kValidationFailed) << disagreeing.message;
  EXPECT_EQ(disagreeing.results[0].status, ResultStatus::kActive);
  EXPECT_EQ(disagreeing.results[2].status, ResultStatus::kCandidate);
  EXPECT_EQ(disagreeing.results[2].status_reason.rfind("pupillometer_difference_mm ", 0), 0u)
      << disagreeing.results[2].status_reason;
}

TEST_F(ViewSolveTest, AnotherUsersEyeIsNeverCombined) {
  RecordEye("alice", sim::EyeSide::kLeft, 31);
  RecordEye("carol", sim::EyeSide::kRight, 32);
  StoreAll(Run(ViewJob("alice", {"alice-left"})));
  const SolveOutcome carol = Run(ViewJob("carol", {"carol-right"}));
  ASSERT_EQ(carol.status, SolveStatus::kOk) << carol.message;
  EXPECT_EQ(carol.results.size(), 1u) << "alice's left eye is not carol's";

  const SolveOutcome mixed = Run(ViewJob("alice", {"alice-left", "carol-right"}));
  EXPECT_EQ(mixed.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(mixed.message, "session 'carol-right': recorded for user 'carol', not 'alice'");

  SolveJob no_user = Job(ResultKind::kView, {"alice-left"});
  const SolveOutcome refused = Run(no_user);
  EXPECT_EQ(refused.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(refused.message, "user: view results (eye offsets) need a user");
}

TEST_F(ViewSolveTest, ApplicationSpecificEyesUseTheUsersOtherEye) {
  RecordEye("dave", sim::EyeSide::kLeft, 41);
  RecordEye("dave", sim::EyeSide::kRight, 42, std::string("surgery"));
  StoreAll(Run(ViewJob("dave", {"dave-left"})));
  SolveJob job = ViewJob("dave", {"dave-right"});
  job.application = "surgery";
  const SolveOutcome outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  ASSERT_EQ(outcome.results.size(), 2u);
  EXPECT_EQ(outcome.results[1].slot.scope, storage::Scope::kUserApplication);
  EXPECT_EQ(outcome.results[1].slot.application, "surgery");
}

TEST_F(ViewSolveTest, NoisyAlignmentsStayCandidatesAndParallelLinesAreDegenerate) {
  RecordEye("erin", sim::EyeSide::kLeft, 51, std::nullopt, 6.0);
  const SolveOutcome noisy = Run(ViewJob("erin", {"erin-left"}));
  ASSERT_EQ(noisy.status, SolveStatus::kValidationFailed) << noisy.message;
  EXPECT_EQ(noisy.results[0].status, ResultStatus::kCandidate);
  EXPECT_NE(noisy.results[0].status_reason.find("chi2_per_dof "), std::string::npos)
      << noisy.results[0].status_reason;

  // Every alignment along the same line through the eye: its depth is undetermined.
  storage::EyeAlignment a;
  a.eye = Eye::kLeft;
  a.X_frame_head = io::ToPoseRecord(Eigen::Isometry3d::Identity());
  a.p_marker_mm = {0.0, 0.0, -600.0};
  a.p_tip_mm = {0.0, 0.0, -300.0};
  Record("frank-left", MeasurementKind::kEyeAlignment, kScreen, {a, a, a, a}, std::string("frank"));
  const SolveOutcome parallel = Run(ViewJob("frank", {"frank-left"}));
  EXPECT_EQ(parallel.status, SolveStatus::kDegenerateData);
  EXPECT_EQ(parallel.message.rfind("session 'frank-left', left eye: ", 0), 0u) << parallel.message;

  SolveJob job = ViewJob("erin", {"erin-left"});
  job.options_json = R"({"up": [0, 1]})";
  const SolveOutcome bad = Run(job);
  EXPECT_EQ(bad.status, SolveStatus::kInvalidArgument);
  EXPECT_NE(bad.message.find("options_json.up"), std::string::npos) << bad.message;
}

// Issue 12: the eye-to-line distance grows with the eye's distance from the markers over the
// tip's, not with the eye's error. Tips held close to the markers: eye-to-line RMS above the old
// fixed 3 mm gate, an eye within a few millimetres of the truth, and the result is activated by
// its chi-square test.
TEST_F(ViewSolveTest, AnAccurateEyeWithTipsNearTheMarkersIsActivated) {
  const sim::ViewSimulation truth =
      RecordEye("gina", sim::EyeSide::kLeft, 61, std::nullopt, 0.5, /*max_tip_fraction=*/0.25);
  const SolveOutcome outcome = Run(ViewJob("gina", {"gina-left"}));
  ASSERT_FALSE(outcome.results.empty()) << outcome.message;
  const storage::ResultRecord& eye = outcome.results[0];
  const auto& offset = eye.estimate.at("eye_offset_mm");
  const Eigen::Vector3d p(offset[0].get<double>(), offset[1].get<double>(),
                          offset[2].get<double>());
  std::cout << "eye-to-line rms " << eye.metrics.at("rms_eye_to_line_mm") << " mm, eye error "
            << (p - truth.p_receiver_eye).norm() << " mm, chi2/dof "
            << eye.metrics.at("chi2_per_dof") << "\n";
  EXPECT_GT(eye.metrics.at("rms_eye_to_line_mm").get<double>(), 3.0);
  EXPECT_LT((p - truth.p_receiver_eye).norm(), 5.0);
  EXPECT_EQ(eye.status, ResultStatus::kActive) << eye.status_reason;
}

}  // namespace
}  // namespace colocate::server::testing
