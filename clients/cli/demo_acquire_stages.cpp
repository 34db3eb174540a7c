// The stages `colocate demo --devices simulated-serial` acquires with `colocate acquire` from the
// simulated workbench's devices instead of recording its files: the tracker link (a simulated
// Fastrak on a pseudo-terminal with the simulated arm's joint stream in step over loopback TCP),
// the screen markers and each application's world frame (the arm's joint stream alone). Each
// holds the devices at the very poses the files list, in their order; the stage then solves as
// the files' samples are (demo_tracker_stage.cpp, demo_registration_stage.cpp). The pivot and
// the eyes: demo_registration_stage.cpp.
#include <fstream>
#include <iostream>

#include "clients/cli/child_process.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/sim/fastrak/fastrak_sim.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
#include "clients/sim/workbench/eye_holds_sim.hpp"

namespace colocate::cli {
namespace {

// The arm's stream of the arm-only stages: 120 samples a second, so a hold of kEyeHoldFrames
// lasts 0.33 s of the stream and --still-s 0.2 takes one sample in each.
constexpr std::int64_t kDemoArmPeriodUs = 8333;

// Runs `colocate acquire` with `arguments` and the demo's connection (domain, partition,
// workbench, timeout). With `log` given, its text goes to that file instead of the demo's
// output and only its last line (the samples durable) is printed. Throws std::runtime_error
// naming `what` unless it exits 0.
void RunDemoAcquire(DemoContext& context, std::vector<std::string> arguments,
                    const std::string& what, const std::filesystem::path& log = {}) {
  arguments = WithDemoConnection(context, std::move(arguments));
  int code = 0;
  if (log.empty()) {
    code = RunAcquireCommand(arguments);
  } else {
    std::ofstream out(log);
    if (!out) throw std::runtime_error("cannot write " + log.string());
    std::streambuf* const saved = std::cout.rdbuf(out.rdbuf());
    try {
      code = RunAcquireCommand(arguments);
    } catch (...) {
      std::cout.rdbuf(saved);
      throw;
    }
    std::cout.rdbuf(saved);
    out.close();
    std::cout << "  " << LogTail(log.string(), 1) << "\n    (its " << what
              << " acquisition's lines: " << log.string() << ")\n";
  }
  if (code != 0) {
    throw std::runtime_error("the " + what + " acquisition failed (exit " + std::to_string(code) +
                             ")" + (log.empty() ? "" : "; see " + log.string()));
  }
}

// The arm holding each of `poses` in turn (kEyeHoldFrames samples each, kEyeMoveFrames moving
// to the next), streamed over loopback TCP as fast as `colocate acquire` reads it.
std::unique_ptr<sim::SimulatedArmStream> HoldEachOnTheArm(
    const std::vector<calib::JointAngles>& poses) {
  std::vector<sim::EyeHold> holds;
  for (const calib::JointAngles& psi : poses) {
    sim::EyeHold hold;
    hold.psi_rad = psi;
    holds.push_back(hold);
  }
  sim::ArmStreamOptions options;
  options.period_us = kDemoArmPeriodUs;
  return sim::SimulatedArmStream::ListenLoopback(sim::EyeHoldArm(std::move(holds)), options);
}

}  // namespace

std::size_t AcquireDemoLink(DemoContext& context, const std::string& session) {
  const sim::SimulatedWorkbench& wb = *context.simulated;
  // Station 1 on the stylus at each link sample's true pose, the arm at its joint readings,
  // frame by frame in step; the holds in the order of LINK.csv. Short holds (kLinkHold frames,
  // 0.13 s at 120 Hz; --still-s 0.1 takes one sample in each) keep 4000 of them quick.
  constexpr std::uint64_t kLinkHold = 16, kLinkMove = 4, kLinkPeriod = kLinkHold + kLinkMove;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<calib::JointAngles> joints;
  for (const sim::SimulatedRawLinkSample& s : wb.link.samples) {
    poses.push_back(s.X_transmitter_receiver_true);
    joints.push_back(s.psi_rad);
  }
  const std::size_t holds = poses.size();
  sim::SimulatedFastrakOptions options;
  options.seed = context.seed * 7 + 3;
  options.distortion = wb.truth.distortion;
  options.position_noise_mm = wb.truth.position_noise_mm;
  options.orientation_noise_rad = wb.truth.orientation_noise_rad;
  options.paced_by_reader = true;
  // Once round and a second time for holds refused: then the line drops (a pulled cable).
  options.disconnect_after_frames = 2 * holds * kLinkPeriod;
  std::unique_ptr<sim::DrivenArmStream> arm;
  options.on_frame = [&arm](std::uint64_t f) { arm->Send(f); };
  sim::ArmStreamOptions arm_options;
  arm_options.period_us = kDemoArmPeriodUs;  // one sample per Fastrak frame (one station)
  arm = std::make_unique<sim::DrivenArmStream>(
      [joints = std::move(joints)](std::uint64_t k) {
        const std::uint64_t h = k / kLinkPeriod, in = k % kLinkPeriod;
        sim::ArmSample a;
        a.psi_rad = joints[h % joints.size()];
        if (in >= kLinkHold) {
          const calib::JointAngles& next = joints[(h + 1) % joints.size()];
          const double t = static_cast<double>(in - kLinkHold + 1) / (kLinkMove + 1);
          for (std::size_t j = 0; j < 6; ++j) a.psi_rad[j] += t * (next[j] - a.psi_rad[j]);
        }
        return a;
      },
      arm_options);
  sim::SimulatedFastrak fastrak(sim::HoldAndMove(std::move(poses), kLinkHold, kLinkMove), options);
  std::cout << "  acquiring the link from a simulated Fastrak on " << fastrak.device_path()
            << " and the arm on 127.0.0.1:" << arm->port()
            << " (`colocate acquire --kind tracker-link --auto`, " << holds << " holds)\n";
  const std::string n = std::to_string(holds);
  RunDemoAcquire(context,
                 {"--kind", "tracker-link", "--session", session, "--auto", "--no-solve",
                  "--still-s", "0.1", "--min-samples", n, "--max-samples", n, "--device",
                  kDemoTracker, "--tracker", "fastrak:" + fastrak.device_path(), "--phantom",
                  "tcp:127.0.0.1:" + std::to_string(arm->port())},
                 "tracker-link", context.dir / ("acquire-" + session + ".log"));
  client::RecordSession recorded;
  recorded.session = session;
  recorded.kind = storage::MeasurementKind::kTrackerLink;
  recorded.workbench = context.workbench;
  recorded.device = kDemoTracker;
  recorded.client = "colocate-acquire";
  return static_cast<std::size_t>(context.recorder.MaxDurableSeq(recorded) + 1);
}

void AcquireDemoScreen(DemoContext& context, const std::string& session) {
  const sim::SimulatedWorkbench& wb = *context.simulated;
  // The markers' screen coordinates in the order the probe touches them, as SCREEN.csv lists
  // them; the screen's size as the files demo records it (the projected image's).
  io::CsvWriter markers({"sx_mm", "sy_mm"});
  std::vector<calib::JointAngles> poses;
  for (const sim::RawScreenTouch& t : wb.screen) {
    markers.AddRow({t.p_screen_mm.x(), t.p_screen_mm.y()});
    poses.push_back(t.psi_rad);
  }
  const std::string file = (context.dir / ("MARKERS-" + session + ".csv")).string();
  markers.WriteFile(file);
  const auto arm = HoldEachOnTheArm(poses);
  std::cout << "  acquiring the screen markers from the arm on 127.0.0.1:" << arm->port()
            << " (`colocate acquire --kind screen --auto`)\n";
  RunDemoAcquire(
      context,
      {"--kind", "screen", "--session", session, "--auto", "--no-solve", "--still-s", "0.2",
       "--markers", file, "--width-mm", std::to_string(wb.projector_options.width_mm),
       "--height-mm", std::to_string(wb.projector_options.height_mm), "--device", kDemoScreen,
       "--phantom", "tcp:127.0.0.1:" + std::to_string(arm->port())},
      "screen");
}

void AcquireDemoWorld(DemoContext& context, const sim::SimulatedApplication& app,
                      const std::string& session) {
  const auto arm =
      HoldEachOnTheArm({app.touches.psi_origin_rad, app.touches.psi_x_rad, app.touches.psi_y_rad});
  std::cout << "  acquiring " << app.name
            << "'s origin, x and y points from the arm on 127.0.0.1:" << arm->port()
            << " (`colocate acquire --kind world --auto`)\n";
  RunDemoAcquire(context,
                 {"--kind", "world", "--session", session, "--app", app.name, "--auto",
                  "--no-solve", "--still-s", "0.2", "--device", kDemoScreen, "--phantom",
                  "tcp:127.0.0.1:" + std::to_string(arm->port())},
                 app.name + "'s world frame");
}

}  // namespace colocate::cli
