#include "calib/registration/touch_hotspot.hpp"

#include <gtest/gtest.h>

#include "clients/sim/registration/touch_simulator.hpp"

namespace colocate::calib {
namespace {

TEST(TouchHotspotTest, RecoversThePinchSpotFromTouches) {
  sim::TouchSimulationOptions options;
  options.seed = 4;
  options.num_touches = 12;
  const auto sim = sim::SimulateTouches(options);
  const TouchHotspot result = CalibrateHotspotByTouch(sim.touches);
  EXPECT_LT((result.p_receiver_hotspot - sim.p_receiver_hotspot).norm(), 1.0);
  EXPECT_EQ(result.num_touches, 12);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(result.hotspot_stddev_mm(k), 0.05);
    EXPECT_LT(result.hotspot_stddev_mm(k), 0.8);
  }
  EXPECT_GT(result.rms_residual_mm, 0.5);
  EXPECT_LT(result.rms_residual_mm, 3.0);
}

TEST(TouchHotspotTest, RefusesTooFewTouchesNanAndNonRotations) {
  sim::TouchSimulationOptions options;
  options.num_touches = 3;
  auto touches = sim::SimulateTouches(options).touches;
  EXPECT_THROW(CalibrateHotspotByTouch({touches[0]}), std::invalid_argument);
  // A single touch fits exactly and would claim zero uncertainty: refused even when asked for.
  TouchHotspotOptions one;
  one.min_touches = 1;
  EXPECT_THROW(CalibrateHotspotByTouch({touches[0]}, one), std::invalid_argument);
  EXPECT_NO_THROW(CalibrateHotspotByTouch({touches[0], touches[1]}, one));
  auto with_nan = touches;
  with_nan[1].p_tracker_target.z() = std::nan("");
  EXPECT_THROW(CalibrateHotspotByTouch(with_nan), std::invalid_argument);
  auto skewed = touches;
  skewed[2].X_tracker_receiver.linear()(1, 0) += 0.2;
  try {
    CalibrateHotspotByTouch(skewed);
    FAIL() << "a non-rotation was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("touch 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace colocate::calib
