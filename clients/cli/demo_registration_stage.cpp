// Stages 3-5 of `colocate demo`: stylus hotspot, users' eyes and applications' world frames.
#include <cstdio>
#include <iostream>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/head_frame.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/world_frame.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/io/registration/registration_json.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"

namespace colocate::cli {
namespace {

storage::PoseRecord ToRecord(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {{X.translation().x(), X.translation().y(), X.translation().z()},
          {q.w(), q.x(), q.y(), q.z()}};
}

std::array<double, 3> ToArray(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A user's eye before calibration: a textbook offset of the eyes from a head receiver worn on
// the glasses' bridge (mirrored for the right eye).
Eigen::Vector3d TextbookEye(sim::EyeSide side) {
  return {side == sim::EyeSide::kLeft ? -32.0 : 32.0, -40.0, 25.0};
}

}  // namespace

void RunHotspotStage(DemoContext& context) {
  std::cout << "\n[hotspot] stylus tip by pivoting (paper section 4.4)\n";
  sim::PivotSimulationOptions options;
  options.seed = context.seed;
  const sim::PivotSimulation simulation = sim::SimulatePivoting(options);
  std::vector<storage::Measurement> measurements;
  for (const auto& X : simulation.X_tracker_receiver) {
    measurements.push_back(storage::PivotPose{ToRecord(X)});
  }
  const std::string session = "stylus-pivot";
  RecordDemoSession(context, session, storage::MeasurementKind::kPivot, kDemoTracker, std::nullopt,
                    std::nullopt, measurements);
  const calib::PivotCalibration pivot = calib::CalibratePivot(simulation.X_tracker_receiver);
  const Eigen::Vector3d designed(0.0, 0.0, 150.0);  // the stylus drawing's tip offset
  PrintBeforeAfter("tip offset from its receiver (" + std::to_string(pivot.num_poses) + " poses)",
                   (designed - simulation.p_receiver_tip).norm(),
                   (pivot.p_receiver_tip - simulation.p_receiver_tip).norm());
  DemoResult record;
  record.slot.kind = storage::ResultKind::kPivot;
  record.slot.scope = storage::Scope::kDevice;
  record.slot.workbench = context.workbench;
  record.slot.device = kDemoTracker;
  record.estimate = io::PivotCalibrationToJson(pivot);
  record.rms_mm = pivot.rms_residual_mm;
  record.sample_count = pivot.num_poses;
  record.sessions = {session};
  StoreDemoResult(context, record);
}

void RunViewStage(DemoContext& context, const std::vector<std::string>& users) {
  std::cout << "\n[view] eye offsets, head frame and eye separation per user (paper 4.4)\n";
  for (std::size_t u = 0; u < users.size(); ++u) {
    const std::string& user = users[u];
    calib::EyeCalibration eyes[2];
    Eigen::Vector3d truth[2];
    for (const sim::EyeSide side : {sim::EyeSide::kLeft, sim::EyeSide::kRight}) {
      const int k = side == sim::EyeSide::kLeft ? 0 : 1;
      const char* eye_name = k == 0 ? "left" : "right";
      sim::ViewSimulationOptions options;
      options.seed = context.seed * 100 + static_cast<unsigned>(u) * 10 + k;
      options.eye = side;
      // Each user has their own eyes: shift the simulated truth a little per user.
      options.p_receiver_left_eye += Eigen::Vector3d(-1.5, 2.0, -3.0) * static_cast<double>(u);
      options.p_receiver_right_eye += Eigen::Vector3d(2.0, 1.0, -2.5) * static_cast<double>(u);
      const sim::ViewSimulation simulation = sim::SimulateViewCalibration(options);
      std::vector<storage::Measurement> measurements;
      for (const auto& a : simulation.alignments) {
        storage::EyeAlignment m;
        m.eye = k == 0 ? storage::Eye::kLeft : storage::Eye::kRight;
        m.X_frame_head = ToRecord(a.X_world_receiver);
        m.p_marker_mm = ToArray(a.p_world_marker);
        m.p_tip_mm = ToArray(a.p_world_tip);
        measurements.push_back(m);
      }
      const std::string session = user + "-" + eye_name + "-eye";
      RecordDemoSession(context, session, storage::MeasurementKind::kEyeAlignment, kDemoScreen,
                        user, std::nullopt, measurements);
      eyes[k] = calib::CalibrateEye(simulation.alignments);
      truth[k] = simulation.p_receiver_eye;
      PrintBeforeAfter(user + ": " + eye_name + " eye offset (" +
                           std::to_string(eyes[k].num_alignments) + " alignments)",
                       (TextbookEye(side) - truth[k]).norm(),
                       (eyes[k].p_receiver_eye - truth[k]).norm());
      DemoResult record;
      record.slot.kind = storage::ResultKind::kView;
      record.slot.scope = storage::Scope::kUser;
      record.slot.user = user;
      record.slot.eye = k == 0 ? storage::Eye::kLeft : storage::Eye::kRight;
      record.estimate = io::EyeCalibrationToJson(eyes[k], eye_name);
      record.rms_mm = eyes[k].rms_eye_to_line_mm;
      record.sample_count = eyes[k].num_alignments;
      record.sessions = {session};
      StoreDemoResult(context, record);
    }
    const calib::HeadFrame head =
        calib::ComputeHeadFrame(eyes[0].p_receiver_eye, eyes[0].covariance_mm2,
                                eyes[1].p_receiver_eye, eyes[1].covariance_mm2);
    const double true_separation = (truth[1] - truth[0]).norm();
    PrintBeforeAfter(user + ": eye separation (textbook 64 mm)", std::abs(64.0 - true_separation),
                     std::abs(head.eye_separation_mm - true_separation));
    io::EyeOffsetFile left{"left", eyes[0].p_receiver_eye, eyes[0].covariance_mm2};
    io::EyeOffsetFile right{"right", eyes[1].p_receiver_eye, eyes[1].covariance_mm2};
    DemoResult record;
    record.slot.kind = storage::ResultKind::kView;
    record.slot.scope = storage::Scope::kUser;
    record.slot.user = user;
    record.estimate = io::HeadFrameToJson(head, left, right);
    record.sample_count = eyes[0].num_alignments + eyes[1].num_alignments;
    record.sessions = {user + "-left-eye", user + "-right-eye"};
    StoreDemoResult(context, record);
  }
}

void RunWorldStage(DemoContext& context, const std::vector<std::string>& applications) {
  std::cout << "\n[world] each application's local frame (paper 4.4)\n";
  for (std::size_t a = 0; a < applications.size(); ++a) {
    // One application puts its origin at the screen centre with the screen's axes, the other
    // 200 mm to the right, turned by 30 degrees about the screen normal.
    const double angle = a == 0 ? 0.0 : calib::DegToRad(30.0);
    const Eigen::Vector3d origin(a == 0 ? 0.0 : 200.0, 0.0, 0.0);
    const Eigen::Vector3d x(std::cos(angle), std::sin(angle), 0.0);
    // The y axis as a person points it: 2 degrees off a right angle to x.
    const Eigen::Vector3d y(-std::sin(angle + calib::DegToRad(2.0)),
                            std::cos(angle + calib::DegToRad(2.0)), 0.0);
    const calib::WorldFrame frame =
        calib::ComputeWorldFrame(origin, x, y, calib::Handedness::kRight);
    storage::WorldPoints m;
    m.p_origin_mm = ToArray(origin);
    m.x_axis = ToArray(x);
    m.y_axis = ToArray(y);
    m.axes_are_points = false;
    const std::string session = applications[a] + "-world";
    RecordDemoSession(context, session, storage::MeasurementKind::kWorld, kDemoScreen, std::nullopt,
                      applications[a], {m});
    std::cout << "  " << applications[a] << ": origin (" << origin.x() << ", " << origin.y() << ", "
              << origin.z() << ") mm in the screen frame, y axis adjusted by "
              << calib::RadToDeg(frame.y_adjustment_rad) << " deg to be orthogonal\n";
    DemoResult record;
    record.slot.kind = storage::ResultKind::kWorld;
    record.slot.scope = storage::Scope::kApplication;
    record.slot.application = applications[a];
    record.estimate = io::WorldFrameToJson(frame, "screen");
    record.sample_count = 1;
    record.sessions = {session};
    StoreDemoResult(context, record);
  }
}

}  // namespace colocate::cli
