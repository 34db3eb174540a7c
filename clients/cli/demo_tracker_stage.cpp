// The device stages of `colocate demo` besides the PHANToM: the projector's linearisation (on
// the screen surface, first), the screen registration and the magnetic tracker's registration
// and distortion correction, the last two from raw readings (joint readings chained through the
// active PHANToM result), solved by the server and checked against the simulated workbench
// through the device state it publishes, as a workbench application applies it.
#include <cmath>
#include <iostream>
#include <random>

#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/rotation.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/cli/phantom_report.hpp"
#include "clients/lib/apply.hpp"
#include "clients/lib/device_state_subscription.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"

namespace colocate::cli {
namespace {

// The published device state once it holds `ready` (a result of the stage just solved).
template <typename Ready>
std::shared_ptr<const client::DeviceCalibration> PublishedDeviceState(DemoContext& context,
                                                                      Ready ready) {
  client::DeviceStateSubscription subscription(context.connection, context.workbench);
  std::shared_ptr<const client::DeviceCalibration> device = subscription.WaitFor(kDemoTimeout);
  const auto deadline = std::chrono::steady_clock::now() + kDemoTimeout;
  while (device && !ready(*device) && std::chrono::steady_clock::now() < deadline) {
    device = subscription.WaitForRevisionOtherThan(device->revision, std::chrono::seconds(5));
  }
  if (!device || !ready(*device)) throw std::runtime_error("the server did not publish the stage");
  return device;
}

}  // namespace

void RunProjectorStage(DemoContext& context) {
  std::cout << "\n[projector] linearisation of the projected image (paper section 4.1)\n";
  const sim::SimulatedWorkbench& wb = *context.simulated;
  RecordDemoFile(context, "projector-grid", storage::MeasurementKind::kProjectorGrid,
                 kDemoProjector, "", "PROJECTOR.csv");
  client::SolveSpec spec;
  spec.kind = storage::ResultKind::kProjector;
  spec.sessions = {"projector-grid"};
  const client::SolveOutcome outcome =
      SolveDemo(context, spec,
                "keystone and raster bends from " + std::to_string(wb.projector.grid.size()) +
                    " grid intersections read against the sheet");
  const auto device = PublishedDeviceState(context, [&](const client::DeviceCalibration& d) {
    return d.projector && d.projector->result_id == outcome.result_id;
  });
  // Held out: points the grid did not hold, anywhere on the projected image. Where each appears
  // when drawn as meant, and when drawn through the published correction.
  std::mt19937 rng(context.seed * 7919u + 3u);
  std::uniform_real_distribution<double> x(-0.5 * wb.projector_options.width_mm,
                                           0.5 * wb.projector_options.width_mm);
  std::uniform_real_distribution<double> y(-0.5 * wb.projector_options.height_mm,
                                           0.5 * wb.projector_options.height_mm);
  calib::ErrorAccumulator before, after;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d intended(x(rng), y(rng));
    before.Add((wb.projector.distortion.Apply(intended) - intended).norm());
    const Eigen::Vector2d commanded =
        client::PredistortForProjector(*device, intended).p_screen_commanded_mm;
    after.Add((wb.projector.distortion.Apply(commanded) - intended).norm());
  }
  PrintBeforeAfter(context, "where 1000 held-out points appear vs where they are meant, rms",
                   before.Rms(), after.Rms());
}

void RunScreenStage(DemoContext& context) {
  std::cout << "\n[screen] the screen against the PHANToM (paper section 4.1)\n";
  const sim::SimulatedWorkbench& wb = *context.simulated;
  // The screen measured with a tape: the size the projected image fills (the projector's grid).
  RecordInput screen_size;
  screen_size.screen_width_mm = wb.projector_options.width_mm;
  screen_size.screen_height_mm = wb.projector_options.height_mm;
  if (context.simulated_serial) {
    AcquireDemoScreen(context, "screen-markers");
  } else {
    RecordDemoFile(context, "screen-markers", storage::MeasurementKind::kScreen, kDemoScreen, "",
                   "SCREEN.csv", screen_size);
  }
  client::SolveSpec spec;
  spec.kind = storage::ResultKind::kScreen;
  spec.sessions = {"screen-markers"};
  const client::SolveOutcome outcome =
      SolveDemo(context, spec, "X_screen_phantom from 12 markers touched with the probe");
  const auto device = PublishedDeviceState(context, [&](const client::DeviceCalibration& d) {
    return d.screen && d.screen->result_id == outcome.result_id;
  });
  // Before: the bench's drawing (the screen centred on the grid, square to it).
  const Eigen::Isometry3d X_screen_phantom_true = wb.truth.X_phantom_screen.inverse();
  const Eigen::Isometry3d X_screen_phantom_drawing =
      sim::BenchScreenPose(wb.phantom_options, 0.0).inverse();
  // The error where it matters: at the PHANToM's tips over the screen (the bench grid's points).
  calib::ErrorAccumulator before, after;
  for (const auto& t : wb.screen) {
    const Eigen::Vector3d p_phantom =
        wb.truth.X_phantom_screen * Eigen::Vector3d(t.p_screen_mm.x(), t.p_screen_mm.y(), 0.0);
    const Eigen::Vector3d p_true = X_screen_phantom_true * p_phantom;
    before.Add((X_screen_phantom_drawing * p_phantom - p_true).norm());
    after.Add((device->screen->X_screen_phantom * p_phantom - p_true).norm());
  }
  PrintBeforeAfter(context, "PHANToM points in the screen frame, rms (drawing vs registered)",
                   before.Rms(), after.Rms());
}

void RunTrackerStage(DemoContext& context) {
  std::cout << "\n[tracker] registration and distortion correction (paper section 4.3)\n";
  const sim::SimulatedWorkbench& wb = *context.simulated;
  std::cout << "  the Fastrak receiver on the PHANToM's stylus: " << wb.link.samples.size()
            << " raw samples (joint readings, tracker reports) over the interaction region\n";
  if (context.simulated_serial) {
    AcquireDemoLink(context, "tracker-link");
  } else {
    RecordDemoFile(context, "tracker-link", storage::MeasurementKind::kTrackerLink, kDemoTracker,
                   "", "LINK.csv");
  }
  client::SolveSpec spec;
  spec.kind = storage::ResultKind::kTracker;
  spec.sessions = {"tracker-link"};
  // Cells of 75 mm: each holds enough of the samples to be supported.
  spec.options_json = R"({"spacing_mm": 75})";
  const client::SolveOutcome outcome =
      SolveDemo(context, spec, "the registration and correction table");
  const auto device = PublishedDeviceState(context, [&](const client::DeviceCalibration& d) {
    return d.tracker_registration && d.tracker_registration->result_id == outcome.result_id;
  });
  const Eigen::Isometry3d& X_phantom_transmitter =
      device->tracker_registration->X_phantom_transmitter;
  std::cout << "  registration error against the truth: X_phantom_transmitter "
            << Fixed((X_phantom_transmitter.translation() -
                      wb.truth.X_phantom_transmitter.translation())
                         .norm(),
                     0, 2)
            << " mm";
  // X_stylus_receiver is the receiver in the calibrated table's stylus frame, which tip
  // positions leave turned from the true arm's: what says whether it is right is the receiver
  // on the calibrated arm (that frame at each link pose, the simulated arm's own forward model
  // at the published table) against the true receiver.
  if (device->phantom) {
    calib::ErrorAccumulator on_arm;
    double turn_sq = 0.0;
    for (const sim::SimulatedRawLinkSample& s : wb.link.samples) {
      const Eigen::Isometry3d X_phantom_stylus = sim::TrueFramePose(
          device->phantom->table, calib::ToTableJointAngles(s.psi_rad, device->phantom->joint3), 7);
      on_arm.Add(
          ((X_phantom_stylus * device->tracker_registration->X_stylus_receiver).translation() -
           (s.X_phantom_stylus_true * wb.link.truth.X_stylus_receiver).translation())
              .norm());
      turn_sq += std::pow(
          calib::RotationAngleBetween(X_phantom_stylus.linear(), s.X_phantom_stylus_true.linear()),
          2);
    }
    std::cout << ", the receiver on the calibrated arm " << Fixed(on_arm.Rms(), 0, 2)
              << " mm RMS over the link's poses (X_stylus_receiver is in the calibrated table's "
                 "stylus frame, turned "
              << Fixed(calib::RadToDeg(std::sqrt(turn_sq / wb.link.samples.size())), 0, 2)
              << " deg from the true arm's)";
  }
  std::cout << "\n";

  // Held-out readings of the same workbench: registered only against corrected.
  sim::RawLinkSimOptions heldout_options = wb.link_options;
  heldout_options.samples = 1000;
  heldout_options.sample_seed = 1000 + context.seed;
  const sim::RawLinkSimulation heldout =
      sim::SimulateRawLink(wb.phantom, wb.phantom_options, heldout_options);
  // Every held-out reading counts: the correction is continuous, so a reading beyond the
  // trusted region is still corrected (fading out), only flagged.
  calib::ErrorAccumulator raw, corrected;
  int outside = 0;
  for (const auto& s : heldout.samples) {
    const calib::PhantomFramePose pose =
        client::CorrectedReceiverPose(*device, s.X_transmitter_receiver_measured);
    if (!pose.in_table) ++outside;
    const Eigen::Vector3d p_true =
        (wb.truth.X_phantom_transmitter * s.X_transmitter_receiver_true).translation();
    raw.Add(((X_phantom_transmitter * s.X_transmitter_receiver_measured).translation() - p_true)
                .norm());
    corrected.Add((pose.X_phantom_receiver.translation() - p_true).norm());
  }
  PrintBeforeAfter(context, "held-out interaction readings, rms position error", raw.Rms(),
                   corrected.Rms());
  std::cout << "  (all " << heldout.samples.size() << " held-out readings; " << outside
            << " of them lie beyond the table's regions and margin, corrected by its fade and "
               "flagged; the table does not reach head level, see "
               "clients/sim/workbench/README.md)\n";
}

}  // namespace colocate::cli
