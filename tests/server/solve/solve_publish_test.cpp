// The two ends of the stored estimate forms agree: results of every kind solved by server/solve,
// stored through storage::Store, read back by server/publish into the messages the server
// publishes (DeviceState and UserProfile), with the figures the solves found.
#include <gtest/gtest.h>

#include "clients/io/phantom/phantom_files.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "clients/sim/registration/touch_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"
#include "server/publish/state_messages.hpp"
#include "tests/server/solve/solve_test_support.hpp"

namespace colocate::server::testing {
namespace {

using storage::MeasurementKind;
using storage::ResultKind;

class SolvePublishTest : public SolveTest {
 protected:
  // Solves `job`, requires success and stores the results.
  SolveOutcome SolveAndStore(const SolveJob& job) {
    SolveOutcome outcome = Run(job);
    EXPECT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
    StoreAll(outcome);
    return outcome;
  }

  void RecordDevices() {
    const sim::PhantomSimulator phantom(sim::PhantomSimulatorOptions{});
    Record("grids", MeasurementKind::kPhantomGrid, kPhantom,
           GridMeasurements(phantom.data().samples));
    SolveJob job = Job(ResultKind::kPhantom, {"grids"});
    job.model_json = estimates::PhantomModelToJson(phantom.data().model).dump();
    SolveAndStore(job);

    std::vector<storage::Measurement> m;
    for (const auto& s : sim::ReportedSamples(sim::SimulateTracker({}).samples)) {
      m.push_back(storage::TrackerLinkSample{io::ToPoseRecord(s.X_phantom_stylus),
                                             io::ToPoseRecord(s.X_transmitter_receiver_measured)});
    }
    Record("link", MeasurementKind::kTrackerLink, kTracker, m);
    SolveAndStore(Job(ResultKind::kTracker, {"link"}));

    m.clear();
    screen_ = sim::SimulateScreenTouches({});
    for (std::size_t i = 0; i < screen_.touches.size(); ++i) {
      const auto& t = screen_.touches[i];
      m.push_back(storage::ScreenPoint{static_cast<std::int64_t>(i),
                                       io::ToArray3(t.p_phantom),
                                       {t.p_screen_mm.x(), t.p_screen_mm.y()}});
    }
    Record("screen", MeasurementKind::kScreen, kScreen, m);
    SolveAndStore(Job(ResultKind::kScreen, {"screen"}));
  }

  sim::ScreenSimulation screen_;
};

TEST_F(SolvePublishTest, DeviceStateCarriesEveryDeviceResult) {
  RecordDevices();
  storage::HistoryFilter filter;
  filter.status = storage::ResultStatus::kActive;
  const DeviceState state = ToWireDeviceState(kWorkbench, reader_->History(filter).results, 1, 0);
  EXPECT_TRUE(state.phantom().present());
  EXPECT_TRUE(state.tracker_registration().present());
  EXPECT_TRUE(state.tracker_correction().present());
  EXPECT_GT(state.tracker_correction().nodes().size(), 100u);
  ASSERT_TRUE(state.screen_registration().present());
  EXPECT_NEAR(state.screen_registration().width_mm(), 1200.0, 1e-9);
  const auto& p = state.screen_registration().X_screen_phantom().p_mm();
  EXPECT_LT((Eigen::Vector3d(p[0], p[1], p[2]) - screen_.X_screen_phantom.translation()).norm(),
            2.0);
}

TEST_F(SolvePublishTest, ProfileCarriesEyesHeadHotspotsAndWorldFrame) {
  std::vector<storage::Measurement> m;
  for (const auto& X : sim::SimulatePivoting({}).X_tracker_receiver) {
    m.push_back(storage::PivotPose{io::ToPoseRecord(X)});
  }
  Record("pivot", MeasurementKind::kPivot, kTracker, m);
  const SolveOutcome pivot = SolveAndStore(Job(ResultKind::kPivot, {"pivot"}));

  m.clear();
  for (const auto& t : sim::SimulateTouches({}).touches) {
    m.push_back(storage::TouchPoint{io::ToPoseRecord(t.X_tracker_receiver),
                                    io::ToArray3(t.p_tracker_target)});
  }
  Record("pinch", MeasurementKind::kTouch, kTracker, m, std::string("alice"));
  SolveJob job = Job(ResultKind::kTouch, {"pinch"});
  job.user = "alice";
  SolveAndStore(job);

  for (const auto side : {sim::EyeSide::kLeft, sim::EyeSide::kRight}) {
    sim::ViewSimulationOptions options;
    options.eye = side;
    options.seed = side == sim::EyeSide::kLeft ? 1 : 2;
    m.clear();
    for (const auto& a : sim::SimulateViewCalibration(options).alignments) {
      storage::EyeAlignment e;
      e.eye = side == sim::EyeSide::kLeft ? storage::Eye::kLeft : storage::Eye::kRight;
      e.X_frame_head = io::ToPoseRecord(a.X_world_receiver);
      e.p_marker_mm = io::ToArray3(a.p_world_marker);
      e.p_tip_mm = io::ToArray3(a.p_world_tip);
      m.push_back(e);
    }
    const std::string name = side == sim::EyeSide::kLeft ? "alice-left" : "alice-right";
    Record(name, MeasurementKind::kEyeAlignment, kScreen, m, std::string("alice"));
    job = Job(ResultKind::kView, {name});
    job.user = "alice";
    SolveAndStore(job);
  }

  storage::WorldPoints world;
  world.p_origin_mm = {200.0, 0.0, 5.0};
  world.x_axis = {1.0, 0.0, 0.0};
  world.y_axis = {0.0, 1.0, 0.0};
  world.axes_are_points = false;
  Record("surgery-world", MeasurementKind::kWorld, kScreen, {world}, std::nullopt,
         std::string("surgery"));
  job = Job(ResultKind::kWorld, {"surgery-world"});
  job.application = "surgery";
  SolveAndStore(job);

  storage::ProfileQuery query;
  query.user = "alice";
  query.application = "surgery";
  query.workbench = kWorkbench;
  const UserProfile profile = ToWireProfile(reader_->ActiveProfile(query), kWorkbench, 1, 0);
  EXPECT_TRUE(profile.left_eye().present());
  EXPECT_TRUE(profile.right_eye().present());
  EXPECT_TRUE(profile.has_head_frame());
  EXPECT_GT(profile.eye_separation_mm(), 55.0);
  EXPECT_LT(profile.eye_separation_mm(), 75.0);
  ASSERT_EQ(profile.hotspots().size(), 2u);
  const Eigen::Vector3d tip = Vector(pivot.results[0].estimate.at("tip_offset_mm"));
  bool found_pivot = false;
  for (const auto& h : profile.hotspots()) {
    // Both hotspots are the tracker's tool: alice's touch through her session's device.
    EXPECT_EQ(h.tool(), kTracker);
    if (h.method() != RESULT_PIVOT) continue;
    found_pivot = true;
    const auto& p = h.p_receiver_tip_mm();
    EXPECT_LT((Eigen::Vector3d(p[0], p[1], p[2]) - tip).norm(), 1e-9);
  }
  EXPECT_TRUE(found_pivot) << "the device's pivot hotspot, tool = its device";
  ASSERT_TRUE(profile.world_frame().present());
  EXPECT_NEAR(profile.world_frame().p_screen_origin_mm()[0], 200.0, 1e-12);
  EXPECT_FALSE(profile.world_frame().left_handed());
}

}  // namespace
}  // namespace colocate::server::testing
