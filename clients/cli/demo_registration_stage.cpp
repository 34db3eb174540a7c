// Stages 3-5 of `colocate demo`: stylus hotspot, users' eyes and applications' world frames,
// each recorded and solved over DDS and checked on what the server publishes.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "calib/geometry/rotation.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/io/pose_record.hpp"
#include "clients/lib/profile_subscription.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"

namespace colocate::cli {
namespace {

Eigen::Vector3d Vector3(const io::Json& json, const std::string& key) {
  const auto a = json.at(key).get<std::array<double, 3>>();
  return {a[0], a[1], a[2]};
}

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
    measurements.push_back(storage::PivotPose{io::ToPoseRecord(X)});
  }
  RecordDemoSession(context, "stylus-pivot", storage::MeasurementKind::kPivot, kDemoTracker, "", "",
                    measurements);
  client::SolveSpec spec;
  spec.kind = storage::ResultKind::kPivot;
  spec.sessions = {"stylus-pivot"};
  const client::SolveOutcome outcome = SolveDemo(context, spec, "the stylus tip");
  const Eigen::Vector3d tip = Vector3(io::Json::parse(outcome.estimate_json), "tip_offset_mm");
  const Eigen::Vector3d designed(0.0, 0.0, 150.0);  // the stylus drawing's tip offset
  PrintBeforeAfter(
      "tip offset from its receiver (" + std::to_string(measurements.size()) + " poses)",
      (designed - simulation.p_receiver_tip).norm(), (tip - simulation.p_receiver_tip).norm());
}

void RunViewStage(DemoContext& context, const std::vector<std::string>& users) {
  std::cout << "\n[view] eye offsets, head frame and eye separation per user (paper 4.4)\n";
  for (std::size_t u = 0; u < users.size(); ++u) {
    const std::string& user = users[u];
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
      truth[k] = simulation.p_receiver_eye;
      std::vector<storage::Measurement> measurements;
      for (const auto& a : simulation.alignments) {
        storage::EyeAlignment m;
        m.eye = k == 0 ? storage::Eye::kLeft : storage::Eye::kRight;
        m.X_frame_head = io::ToPoseRecord(a.X_world_receiver);
        m.p_marker_mm = io::ToArray3(a.p_world_marker);
        m.p_tip_mm = io::ToArray3(a.p_world_tip);
        measurements.push_back(m);
      }
      const std::string session = user + "-" + eye_name + "-eye";
      RecordDemoSession(context, session, storage::MeasurementKind::kEyeAlignment, kDemoScreen,
                        user, "", measurements);
      client::SolveSpec spec;
      spec.kind = storage::ResultKind::kView;
      spec.sessions = {session};
      spec.user = user;
      SolveDemo(context, spec, user + "'s " + eye_name + " eye");
    }
    // What every application gets for this user: the published profile.
    client::ProfileSubscription subscription(context.connection, user, "");
    std::optional<client::Profile> profile = subscription.WaitFor(kDemoTimeout);
    const auto deadline = std::chrono::steady_clock::now() + kDemoTimeout;
    while (profile && !profile->eye_separation_mm && std::chrono::steady_clock::now() < deadline) {
      profile = subscription.WaitForChange(*profile, std::chrono::seconds(5));
    }
    if (!profile || !profile->left_eye || !profile->right_eye || !profile->eye_separation_mm) {
      throw std::runtime_error("the server did not publish both of " + user + "'s eyes");
    }
    const client::EyeOffset* eyes[2] = {&*profile->left_eye, &*profile->right_eye};
    for (int k = 0; k < 2; ++k) {
      const sim::EyeSide side = k == 0 ? sim::EyeSide::kLeft : sim::EyeSide::kRight;
      PrintBeforeAfter(user + ": " + (k == 0 ? "left" : "right") + " eye offset (published)",
                       (TextbookEye(side) - truth[k]).norm(),
                       (eyes[k]->p_receiver_eye - truth[k]).norm());
    }
    const double true_separation = (truth[1] - truth[0]).norm();
    PrintBeforeAfter(user + ": eye separation (textbook 64 mm)", std::abs(64.0 - true_separation),
                     std::abs(*profile->eye_separation_mm - true_separation));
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
    storage::WorldPoints m;
    m.p_origin_mm = io::ToArray3(origin);
    m.x_axis = io::ToArray3(x);
    m.y_axis = io::ToArray3(y);
    m.axes_are_points = false;
    const std::string session = applications[a] + "-world";
    RecordDemoSession(context, session, storage::MeasurementKind::kWorld, kDemoScreen, "",
                      applications[a], {m});
    client::SolveSpec spec;
    spec.kind = storage::ResultKind::kWorld;
    spec.sessions = {session};
    spec.application = applications[a];
    const client::SolveOutcome outcome =
        SolveDemo(context, spec, applications[a] + "'s local frame");
    const io::Json estimate = io::Json::parse(outcome.estimate_json);
    const Eigen::Vector3d solved_x = Vector3(estimate, "x_axis");
    char line[200];
    std::snprintf(line, sizeof line,
                  "  %s: origin (%.0f, %.0f, %.0f) mm in the screen frame, x axis off by %.3f "
                  "deg, y axis adjusted by %.2f deg to be orthogonal\n",
                  applications[a].c_str(), origin.x(), origin.y(), origin.z(),
                  calib::RadToDeg(std::acos(std::min(1.0, solved_x.dot(x)))),
                  estimate.value("y_adjustment_deg", 0.0));
    std::cout << line;
  }
}

}  // namespace colocate::cli
