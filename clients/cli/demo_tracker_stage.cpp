// Stage 2 of `colocate demo`: the magnetic tracker's registration and distortion correction.
#include <iostream>

#include "calib/tracker/tracker_calibration.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/cli/phantom_report.hpp"
#include "clients/io/tracker/tracker_files.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::cli {
namespace {

storage::PoseRecord ToRecord(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {{X.translation().x(), X.translation().y(), X.translation().z()},
          {q.w(), q.x(), q.y(), q.z()}};
}

}  // namespace

void RunTrackerStage(DemoContext& context) {
  std::cout << "\n[tracker] registration and distortion correction (paper section 4.3)\n";
  sim::TrackerSimOptions options;
  options.seed = context.seed;
  const sim::TrackerSimulation simulation = sim::SimulateTracker(options);
  const std::vector<calib::LinkSample> samples = sim::ReportedSamples(simulation.samples);
  std::cout << "  simulated Fastrak on the rigid link: " << samples.size()
            << " samples near the transmitter, in the interaction region and at head level\n";

  std::vector<storage::Measurement> measurements;
  measurements.reserve(samples.size());
  for (const auto& s : samples) {
    measurements.push_back(storage::TrackerLinkSample{ToRecord(s.X_phantom_stylus),
                                                      ToRecord(s.X_transmitter_receiver_measured)});
  }
  const std::string session = "tracker-link";
  const std::size_t stored =
      RecordDemoSession(context, session, storage::MeasurementKind::kTrackerLink, kDemoTracker,
                        std::nullopt, std::nullopt, measurements);

  const calib::TrackerCalibrationOptions calibration_options;
  const calib::TrackerCalibration calibration =
      calib::CalibrateTracker(samples, calibration_options);
  const calib::Registration& registration = calibration.registration;
  std::cout << "  registration error against the truth: X_phantom_transmitter "
            << Fixed((registration.X_phantom_transmitter.translation() -
                      simulation.truth.X_phantom_transmitter.translation())
                         .norm(),
                     0, 2)
            << " mm, X_stylus_receiver "
            << Fixed((registration.X_stylus_receiver.translation() -
                      simulation.truth.X_stylus_receiver.translation())
                         .norm(),
                     0, 2)
            << " mm\n";

  // Held-out readings of the same workbench, per region.
  sim::TrackerSimOptions heldout_options = options;
  heldout_options.sample_seed = 1000 + context.seed;
  const auto errors = sim::EvaluateAgainstTruth(calibration, sim::SimulateTracker(heldout_options));
  for (const auto& [region, e] : errors) {
    PrintBeforeAfter(
        std::string("held-out ") + sim::TrackerRegionName(region) + " readings, rms position error",
        e.raw.position_rms_mm, e.corrected.position_rms_mm);
  }

  const io::Json result = io::TrackerCalibrationToJson(calibration, calibration_options);
  io::WriteJsonFile((context.dir / "tracker.json").string(), result);
  DemoResult record;
  record.slot.kind = storage::ResultKind::kTracker;
  record.slot.scope = storage::Scope::kDevice;
  record.slot.workbench = context.workbench;
  record.slot.device = kDemoTracker;
  record.estimate = result;
  record.rms_mm = calibration.fit_after.position_rms_mm;
  record.sample_count = static_cast<std::int64_t>(samples.size());
  record.sessions = {session};
  StoreDemoResult(context, record);
  std::cout << "  stored: session '" << session << "' (" << stored
            << " samples) and the registration with its correction table (active)\n";
}

}  // namespace colocate::cli
