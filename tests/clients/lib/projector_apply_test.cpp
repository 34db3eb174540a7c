// The projector stage on the application side: a published ProjectorCorrectionMsg decoded into
// the correction the fit found, points drawn through it appearing where they are meant on the
// simulated projector (its own distortion model, seed fixed), screen points mapped to pixels
// with the documented convention, and malformed corrections refused naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "calib/geometry/error_metrics.hpp"
#include "calib/registration/projector_linearization.hpp"
#include "clients/lib/apply.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "idl/wire/wire.hpp"
#include "tests/clients/lib/state_test_messages.hpp"

namespace colocate::client {
namespace {

using testing::FieldOfError;
using testing::ProjectorCorrection;

DeviceState StateWith(const ProjectorCorrectionMsg& projector) {
  DeviceState state;
  state.workbench("bench-1");
  state.projector(projector);
  ScreenRegistrationMsg screen;
  screen.present(true);
  screen.X_screen_phantom().q_wxyz({1.0, 0.0, 0.0, 0.0});
  screen.width_mm(1200.0);
  screen.height_mm(900.0);
  screen.result_id(4);
  state.screen_registration(screen);
  return state;
}

class ProjectorApplyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sim::ProjectorGridOptions options;
    options.seed = 9;
    simulation_ = sim::SimulateProjectorGrid(options);
    fit_ = calib::FitProjectorCorrection(simulation_.grid);
  }
  sim::ProjectorGridSimulation simulation_;
  calib::ProjectorLinearization fit_;
};

TEST_F(ProjectorApplyTest, PointsDrawnThroughThePublishedCorrectionAppearWhereMeant) {
  const DeviceCalibration device =
      DecodeDeviceState(StateWith(ProjectorCorrection(fit_.correction, 17)));
  ASSERT_TRUE(device.projector.has_value());
  EXPECT_EQ(device.projector->result_id, 17);
  EXPECT_EQ(device.projector->correction.polynomial_degree, 3);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> x(-600.0, 600.0), y(-450.0, 450.0);
  calib::ErrorAccumulator as_drawn, corrected;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d meant(x(rng), y(rng));
    const ProjectorPoint point = PredistortForProjector(device, meant);
    EXPECT_TRUE(point.corrected);
    EXPECT_EQ(point.p_screen_commanded_mm, fit_.correction.Apply(meant));
    as_drawn.Add((simulation_.distortion.Apply(meant) - meant).norm());
    corrected.Add((simulation_.distortion.Apply(point.p_screen_commanded_mm) - meant).norm());
  }
  std::cout << "drawn as meant " << as_drawn.Rms() << " mm, through the correction "
            << corrected.Rms() << " mm rms\n";
  EXPECT_GT(as_drawn.Rms(), 3.0);
  EXPECT_LT(corrected.Rms(), 0.3 * std::sqrt(2.0));  // better than one grid reading

  // Without a projector result the point is drawn as meant, and says so.
  DeviceState bare = StateWith(ProjectorCorrection(fit_.correction, 17));
  bare.projector().present(false);
  const ProjectorPoint same = PredistortForProjector(DecodeDeviceState(bare), {10.0, -20.0});
  EXPECT_FALSE(same.corrected);
  EXPECT_EQ(same.p_screen_commanded_mm, Eigen::Vector2d(10.0, -20.0));
  EXPECT_THROW(PredistortForProjector(device, {std::nan(""), 0.0}), std::invalid_argument);
}

TEST_F(ProjectorApplyTest, ScreenPointsMapToPixelsWithTheDocumentedConvention) {
  const DeviceCalibration device =
      DecodeDeviceState(StateWith(ProjectorCorrection(fit_.correction, 1)));
  const auto px = [&](double x, double y) { return ScreenToPixel(device, {x, y}, 1920, 1440); };
  EXPECT_TRUE(px(-600.0, 450.0).isApprox(Eigen::Vector2d(0.0, 0.0)));  // upper left corner
  EXPECT_TRUE(px(600.0, -450.0).isApprox(Eigen::Vector2d(1920.0, 1440.0)));
  EXPECT_TRUE(px(0.0, 0.0).isApprox(Eigen::Vector2d(960.0, 720.0)));
  EXPECT_TRUE(px(300.0, 225.0).isApprox(Eigen::Vector2d(1440.0, 360.0)));
  EXPECT_EQ(IntendedScreenPointToPixel(device, {100.0, 50.0}, 1920, 1440),
            ScreenToPixel(device, fit_.correction.Apply({100.0, 50.0}), 1920, 1440));
  EXPECT_THROW(ScreenToPixel(device, {0.0, 0.0}, 0, 1440), std::invalid_argument);
  DeviceState no_screen = StateWith(ProjectorCorrection(fit_.correction, 1));
  no_screen.screen_registration().present(false);
  EXPECT_THROW(ScreenToPixel(DecodeDeviceState(no_screen), {0.0, 0.0}, 1920, 1440),
               std::invalid_argument);
}

TEST_F(ProjectorApplyTest, MalformedCorrectionsAreRefusedNamingTheField) {
  ProjectorCorrectionMsg msg = ProjectorCorrection(fit_.correction, 1);
  msg.coefficients().pop_back();
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(StateWith(msg)); }), "projector.coefficients");
  msg = ProjectorCorrection(fit_.correction, 1);
  msg.polynomial_degree(7);
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(StateWith(msg)); }),
            "projector.polynomial_degree");
  msg = ProjectorCorrection(fit_.correction, 1);
  msg.homography()[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(StateWith(msg)); }), "projector.homography[4]");
  msg = ProjectorCorrection(fit_.correction, 1);
  msg.homography({0, 0, 0, 0, 0, 0, 0, 0, 1});
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(StateWith(msg)); }), "projector.homography");
  msg = ProjectorCorrection(fit_.correction, 1);
  msg.scale_mm(0.0);
  EXPECT_EQ(FieldOfError([&] { DecodeDeviceState(StateWith(msg)); }), "projector.scale_mm");
}

}  // namespace
}  // namespace colocate::client
