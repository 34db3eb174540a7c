// Stages 4-6 of `colocate demo`: stylus hotspot and users' eyes from the simulated workbench's
// raw files, and applications' world frames, each recorded and solved over DDS and checked on
// what the server publishes.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "calib/geometry/rotation.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/io/pose_record.hpp"
#include "clients/lib/profile_subscription.hpp"

namespace colocate::cli {
namespace {

Eigen::Vector3d Vector3(const io::Json& json, const std::string& key) {
  const auto a = json.at(key).get<std::array<double, 3>>();
  return {a[0], a[1], a[2]};
}

}  // namespace

// A user's eye before calibration: a textbook offset of the eyes from a head receiver worn on
// the glasses' bridge (mirrored for the right eye). The colocation stage's nominal chain too.
Eigen::Vector3d TextbookEye(bool left) { return {left ? -32.0 : 32.0, -40.0, 25.0}; }

void RunHotspotStage(DemoContext& context) {
  std::cout << "\n[hotspot] stylus tip by pivoting (paper section 4.4)\n";
  const sim::SimulatedWorkbench& wb = *context.simulated;
  const std::size_t poses = RecordDemoFile(
      context, "stylus-pivot", storage::MeasurementKind::kPivot, kDemoTracker, "", "PIVOT.csv");
  client::SolveSpec spec;
  spec.kind = storage::ResultKind::kPivot;
  spec.sessions = {"stylus-pivot"};
  const client::SolveOutcome outcome =
      SolveDemo(context, spec, "the stylus tip (raw readings, corrected by the server)");
  const Eigen::Vector3d tip = Vector3(io::Json::parse(outcome.estimate_json), "tip_offset_mm");
  const Eigen::Vector3d designed(0.0, 0.0, 150.0);  // the stylus drawing's tip offset
  const Eigen::Vector3d& truth = wb.pivot_options.p_receiver_tip_mm;
  PrintBeforeAfter("tip offset from its receiver (" + std::to_string(poses) + " poses)",
                   (designed - truth).norm(), (tip - truth).norm());
}

void RunViewStage(DemoContext& context) {
  std::cout << "\n[view] eye offsets, head frame and eye separation per user (paper 4.4), from "
               "raw head readings\n";
  for (const sim::SimulatedEyeUser& user : context.simulated->users) {
    client::SolveSpec spec;
    spec.kind = storage::ResultKind::kView;
    spec.user = user.name;
    for (const char* eye : {"left", "right"}) {
      const std::string session = user.name + "-" + eye + "-eye";
      RecordDemoFile(context, session, storage::MeasurementKind::kEyeAlignment, kDemoScreen,
                     user.name, "ALIGN-" + user.name + "-" + eye + ".csv",
                     std::string(eye) == "left" ? storage::Eye::kLeft : storage::Eye::kRight);
      spec.sessions.push_back(session);
    }
    SolveDemo(context, spec, user.name + "'s eyes and head frame");
    // What every application gets for this user: the published profile.
    client::ProfileSubscription subscription(context.connection, user.name, "");
    std::optional<client::Profile> profile = subscription.WaitFor(kDemoTimeout);
    const auto deadline = std::chrono::steady_clock::now() + kDemoTimeout;
    while (profile && !profile->eye_separation_mm && std::chrono::steady_clock::now() < deadline) {
      profile = subscription.WaitForChange(*profile, std::chrono::seconds(5));
    }
    if (!profile || !profile->left_eye || !profile->right_eye || !profile->eye_separation_mm) {
      throw std::runtime_error("the server did not publish both of " + user.name + "'s eyes");
    }
    const Eigen::Vector3d truth[2] = {user.p_head_left_eye, user.p_head_right_eye};
    const client::EyeOffset* eyes[2] = {&*profile->left_eye, &*profile->right_eye};
    for (int k = 0; k < 2; ++k) {
      PrintBeforeAfter(user.name + ": " + (k == 0 ? "left" : "right") + " eye offset (published)",
                       (TextbookEye(k == 0) - truth[k]).norm(),
                       (eyes[k]->p_receiver_eye - truth[k]).norm());
    }
    const double true_separation = (truth[1] - truth[0]).norm();
    PrintBeforeAfter(user.name + ": eye separation (textbook 64 mm)",
                     std::abs(64.0 - true_separation),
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
