// Stages 4-6 of `colocate demo`: stylus hotspot and users' eyes from the simulated workbench's
// raw files, and applications' world frames, each recorded and solved over DDS and checked on
// what the server publishes.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "calib/geometry/rotation.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/pose_record.hpp"
#include "clients/lib/profile_subscription.hpp"
#include "clients/sim/fastrak/fastrak_sim.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
#include "clients/sim/workbench/eye_holds_sim.hpp"

namespace colocate::cli {
namespace {

Eigen::Vector3d Vector3(const io::Json& json, const std::string& key) {
  const auto a = json.at(key).get<std::array<double, 3>>();
  return {a[0], a[1], a[2]};
}

// The pivot stage from a simulated Fastrak: the stylus held at each of the workbench's true
// pivot poses in turn (100 records still, 40 moving), distorted and noisy as the workbench's
// tracker, read by `colocate acquire` through a pseudo-terminal. Returns the samples taken.
std::size_t AcquireDemoPivot(DemoContext& context) {
  const sim::SimulatedWorkbench& wb = *context.simulated;
  sim::SimulatedFastrakOptions options;
  options.seed = context.seed;
  options.distortion = wb.truth.distortion;
  options.position_noise_mm = wb.truth.position_noise_mm;
  options.orientation_noise_rad = wb.truth.orientation_noise_rad;
  sim::SimulatedFastrak fastrak(sim::HoldAndMove(wb.pivot.X_transmitter_receiver_true, 100, 40),
                                options);
  std::cout << "  acquiring from a simulated Fastrak on " << fastrak.device_path()
            << " (inches, binary; `colocate acquire --auto`)\n";
  const int code = RunAcquireCommand(WithDemoConnection(
      context, {"--kind", "pivot", "--session", "stylus-pivot", "--auto", "--no-solve",
                "--min-samples", "20", "--device", kDemoTracker, "--tracker",
                "fastrak:" + fastrak.device_path() + ",units=in,format=binary"}));
  if (code != 0)
    throw std::runtime_error("the pivot acquisition failed (exit " + std::to_string(code) + ")");
  client::RecordSession session;
  session.session = "stylus-pivot";
  session.kind = storage::MeasurementKind::kPivot;
  session.workbench = context.workbench;
  session.device = kDemoTracker;
  session.client = "colocate-acquire";
  return static_cast<std::size_t>(context.recorder.MaxDurableSeq(session) + 1);
}

// One eye's alignments from a simulated Fastrak streaming two stations (the head receiver on
// station 2, the stylus's on 1) and the simulated arm in step with it, read by `colocate acquire
// --kind eye-alignment --auto`: the user holds head and probe still at each of the workbench's
// alignments in turn. The markers file lists the alignments' markers in their order, one depth
// each, so the guidance names the marker of each hold.
void AcquireDemoEye(DemoContext& context, const sim::SimulatedEyeUser& user, bool left,
                    const std::string& session) {
  const sim::SimulatedWorkbench& wb = *context.simulated;
  const std::vector<sim::RawViewAlignment>& alignments = left ? user.left : user.right;
  const Eigen::Isometry3d X_transmitter_screen =
      wb.truth.X_phantom_transmitter.inverse() * wb.truth.X_phantom_screen;
  std::vector<sim::EyeHold> holds;
  io::CsvWriter markers({"marker_x_mm", "marker_y_mm"});
  for (const sim::RawViewAlignment& a : alignments) {
    holds.push_back({X_transmitter_screen * a.X_screen_head_true, a.psi_rad, false, false,
                     static_cast<int>(holds.size())});
    markers.AddRow({a.p_screen_marker_mm.x(), a.p_screen_marker_mm.y()});
  }
  const std::string file = (context.dir / ("MARKERS-" + session + ".csv")).string();
  markers.WriteFile(file);
  sim::SimulatedFastrakOptions options;
  options.seed = context.seed * 7 + (left ? 1 : 2);
  options.distortion = wb.truth.distortion;
  options.position_noise_mm = wb.truth.position_noise_mm;
  options.orientation_noise_rad = wb.truth.orientation_noise_rad;
  options.paced_by_reader = true;
  options.disconnect_after_frames = 2 * holds.size() * sim::kEyePeriod;
  std::unique_ptr<sim::DrivenArmStream> arm;
  options.on_frame = [&arm](std::uint64_t f) { arm->Send(f); };
  sim::ArmStreamOptions arm_options;
  arm_options.period_us = 16667;  // one sample per frame of two stations
  arm = std::make_unique<sim::DrivenArmStream>(sim::EyeHoldArm(holds), arm_options);
  sim::SimulatedFastrak fastrak(
      sim::EyeHoldTruth(holds, 2, Eigen::Isometry3d(Eigen::Translation3d(250.0, 0.0, 100.0))),
      options);
  std::cout << "  acquiring " << user.name << "'s " << (left ? "left" : "right")
            << " eye from a simulated Fastrak on " << fastrak.device_path()
            << " (stations 1 and 2) and the arm on 127.0.0.1:" << arm->port() << "\n";
  const std::string n = std::to_string(holds.size());
  const int code = RunAcquireCommand(
      WithDemoConnection(context, {"--kind",
                                   "eye-alignment",
                                   "--eye",
                                   left ? "left" : "right",
                                   "--user",
                                   user.name,
                                   "--session",
                                   session,
                                   "--auto",
                                   "--no-solve",
                                   "--still-s",
                                   "0.2",
                                   "--depths-per-marker",
                                   "1",
                                   "--max-eye-stddev-mm",
                                   "0",
                                   "--min-samples",
                                   n,
                                   "--max-samples",
                                   n,
                                   "--markers",
                                   file,
                                   "--device",
                                   kDemoScreen,
                                   "--tracker",
                                   "fastrak:" + fastrak.device_path() + ",station=1",
                                   "--head-station",
                                   "2",
                                   "--phantom",
                                   "tcp:127.0.0.1:" + std::to_string(arm->port())}));
  if (code != 0) {
    throw std::runtime_error("the eye acquisition of " + user.name + " failed (exit " +
                             std::to_string(code) + ")");
  }
}

}  // namespace

// A user's eye before calibration: a textbook offset of the eyes from a head receiver worn on
// the glasses' bridge (mirrored for the right eye). The colocation stage's nominal chain too.
Eigen::Vector3d TextbookEye(bool left) { return {left ? -32.0 : 32.0, -40.0, 25.0}; }

void RunHotspotStage(DemoContext& context) {
  std::cout << "\n[hotspot] stylus tip by pivoting (paper section 4.4)\n";
  const sim::SimulatedWorkbench& wb = *context.simulated;
  std::size_t poses = 0;
  if (context.simulated_serial) {
    poses = AcquireDemoPivot(context);
  } else {
    poses = RecordDemoFile(context, "stylus-pivot", storage::MeasurementKind::kPivot, kDemoTracker,
                           "", "PIVOT.csv");
  }
  client::SolveSpec spec;
  spec.kind = storage::ResultKind::kPivot;
  spec.sessions = {"stylus-pivot"};
  const client::SolveOutcome outcome =
      SolveDemo(context, spec, "the stylus tip (raw readings, corrected by the server)");
  const Eigen::Vector3d tip = Vector3(io::Json::parse(outcome.estimate_json), "tip_offset_mm");
  const Eigen::Vector3d designed(0.0, 0.0, 150.0);  // the stylus drawing's tip offset
  const Eigen::Vector3d& truth = wb.pivot_options.p_receiver_tip_mm;
  PrintBeforeAfter(context, "tip offset from its receiver (" + std::to_string(poses) + " poses)",
                   (designed - truth).norm(), (tip - truth).norm());

  std::cout << "  each user's pinch glove by touch: the glove's hotspot on the probe tip\n";
  for (const sim::SimulatedEyeUser& user : wb.users) {
    const std::string session = user.name + "-glove";
    const std::size_t touches =
        RecordDemoFile(context, session, storage::MeasurementKind::kTouch, kDemoGlove, user.name,
                       "TOUCH-" + user.name + ".csv");
    client::SolveSpec touch;
    touch.kind = storage::ResultKind::kTouch;
    touch.sessions = {session};
    touch.user = user.name;
    const client::SolveOutcome solved = SolveDemo(
        context, touch, user.name + "'s glove hotspot (raw readings, joint-reading points)");
    const Eigen::Vector3d hotspot =
        Vector3(io::Json::parse(solved.estimate_json), "hotspot_offset_mm");
    const Eigen::Vector3d& glove_truth = user.glove_options.p_receiver_hotspot_mm;
    const Eigen::Vector3d glove_drawing(0.0, -60.0, -20.0);  // the glove's drawing
    PrintBeforeAfter(context,
                     user.name + ": glove hotspot (" + std::to_string(touches) + " touches)",
                     (glove_drawing - glove_truth).norm(), (hotspot - glove_truth).norm());
  }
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
      RecordInput input;
      input.eye = std::string(eye) == "left" ? storage::Eye::kLeft : storage::Eye::kRight;
      if (context.simulated_serial) {
        AcquireDemoEye(context, user, input.eye == storage::Eye::kLeft, session);
      } else {
        RecordDemoFile(context, session, storage::MeasurementKind::kEyeAlignment, kDemoScreen,
                       user.name, "ALIGN-" + user.name + "-" + eye + ".csv", input);
      }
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
      throw std::runtime_error(
          "the server did not publish both of " + user.name + "'s eyes" +
          (subscription.rejected_messages() > 0
               ? " (this client refused " + std::to_string(subscription.rejected_messages()) +
                     " profile messages, the last: " + subscription.last_error() + ")"
               : std::string()));
    }
    const Eigen::Vector3d truth[2] = {user.p_head_left_eye, user.p_head_right_eye};
    const client::EyeOffset* eyes[2] = {&*profile->left_eye, &*profile->right_eye};
    for (int k = 0; k < 2; ++k) {
      PrintBeforeAfter(
          context, user.name + ": " + (k == 0 ? "left" : "right") + " eye offset (published)",
          (TextbookEye(k == 0) - truth[k]).norm(), (eyes[k]->p_receiver_eye - truth[k]).norm());
    }
    const double true_separation = (truth[1] - truth[0]).norm();
    PrintBeforeAfter(context, user.name + ": eye separation (textbook 64 mm)",
                     std::abs(64.0 - true_separation),
                     std::abs(*profile->eye_separation_mm - true_separation));
  }
}

void RunWorldStage(DemoContext& context) {
  std::cout << "\n[world] each application's local frame (paper 4.4), touched with the probe\n";
  for (const sim::SimulatedApplication& app : context.simulated->applications) {
    const std::string session = app.name + "-world";
    if (context.simulated_serial) {
      AcquireDemoWorld(context, app, session);
    } else {
      RecordDemoFile(context, session, storage::MeasurementKind::kWorld, kDemoScreen, "",
                     "WORLD-" + app.name + ".csv", {}, app.name);
    }
    client::SolveSpec spec;
    spec.kind = storage::ResultKind::kWorld;
    spec.sessions = {session};
    spec.application = app.name;
    const client::SolveOutcome outcome =
        SolveDemo(context, spec, app.name + "'s local frame (joint readings)");
    const io::Json estimate = io::Json::parse(outcome.estimate_json);
    const Eigen::Vector3d origin = Vector3(estimate, "origin_mm");
    const Eigen::Vector3d x = Vector3(estimate, "x_axis");
    const Eigen::Vector3d true_x = app.X_screen_world.linear().col(0);
    char line[240];
    std::snprintf(line, sizeof line,
                  "  %s: origin off by %.2f mm from the true (%.0f, %.0f, %.0f) mm, x axis by "
                  "%.3f deg\n",
                  app.name.c_str(), (origin - app.X_screen_world.translation()).norm(),
                  app.X_screen_world.translation().x(), app.X_screen_world.translation().y(),
                  app.X_screen_world.translation().z(),
                  calib::RadToDeg(std::acos(std::min(1.0, x.normalized().dot(true_x)))));
    std::cout << line;
  }
}

}  // namespace colocate::cli
