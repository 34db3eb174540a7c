// Issue 12: every Options struct of a solve validates itself (Ceres' IsValid(std::string*)):
// its defaults are valid, and a value out of range is refused naming the field, both by
// IsValid and by the solve that takes it (before any work).
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "calib/phantom/phantom_calibration.hpp"
#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "calib/solver/noise_model.hpp"
#include "calib/tracker/tracker_calibration.hpp"

namespace colocate::calib {
namespace {

template <typename Options>
std::string WhyInvalid(const Options& options) {
  std::string why;
  return options.IsValid(&why) ? std::string("valid") : why;
}

TEST(OptionsValidationTest, DefaultsAreValid) {
  const TableFitOptions table;
  EXPECT_EQ(WhyInvalid(table), "valid");
  EXPECT_EQ(WhyInvalid(RegistrationOptions{}), "valid");
  const TrackerCalibrationOptions tracker;
  EXPECT_EQ(WhyInvalid(tracker), "valid");
  EXPECT_EQ(WhyInvalid(PivotCalibrationOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(TouchHotspotOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(EyeCalibrationOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(PhantomCalibrationOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(NoiseModel{}), "valid");
}

TEST(OptionsValidationTest, ABadFieldIsNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  TableFitOptions spacing;
  spacing.spacing_mm = 0.0;
  EXPECT_EQ(WhyInvalid(spacing).rfind("spacing_mm: expected a finite number > 0", 0), 0u);
  TableFitOptions smoothing;
  smoothing.smoothing = nan;
  EXPECT_EQ(WhyInvalid(smoothing).rfind("smoothing: ", 0), 0u);
  TableFitOptions nodes;
  nodes.max_nodes = 0;
  EXPECT_EQ(WhyInvalid(nodes).rfind("max_nodes: expected at least 8", 0), 0u);

  TrackerCalibrationOptions far;
  far.registration.near_radius_mm = -1.0;
  EXPECT_EQ(WhyInvalid(far).rfind("registration: near_radius_mm: ", 0), 0u);
  TrackerCalibrationOptions jump;
  jump.table.fade_mm = 0.0;
  EXPECT_EQ(WhyInvalid(jump).rfind("table: fade_mm (a zero fade is a jump): ", 0), 0u);
  TrackerCalibrationOptions holdout;
  holdout.holdout_every = 1;
  EXPECT_EQ(WhyInvalid(holdout).rfind("holdout_every: expected 0", 0), 0u);
  TrackerCalibrationOptions blocks;
  blocks.extrapolation_block_mm = -1.0;
  EXPECT_EQ(WhyInvalid(blocks).rfind("extrapolation_block_mm: ", 0), 0u);
  TableFitOptions scale;
  scale.curvature_scale = 0.0;
  EXPECT_EQ(WhyInvalid(scale).rfind("curvature_scale: ", 0), 0u);
  TrackerCalibrationOptions candidates;
  candidates.smoothing_candidates = {0.1, -1.0};
  EXPECT_EQ(WhyInvalid(candidates).rfind("smoothing_candidates: ", 0), 0u);

  PivotCalibrationOptions pivot;
  pivot.loss = ParseRobustLoss("huber:1");
  pivot.loss.scale_mm = 0.0;
  EXPECT_EQ(WhyInvalid(pivot).rfind("loss.scale_mm: ", 0), 0u);
  pivot = {};
  pivot.max_iterations = 0;
  EXPECT_EQ(WhyInvalid(pivot).rfind("max_iterations: expected at least 1", 0), 0u);
  pivot = {};
  pivot.model_error_length_mm = 0.0;
  EXPECT_EQ(WhyInvalid(pivot).rfind("model_error_length_mm: ", 0), 0u);

  TouchHotspotOptions touch;
  touch.model_error_mm = -0.1;
  EXPECT_EQ(WhyInvalid(touch).rfind("model_error_mm: ", 0), 0u);
  touch = {};
  touch.model_error_length_mm = 0.0;
  EXPECT_EQ(WhyInvalid(touch).rfind("model_error_length_mm: ", 0), 0u);

  EyeCalibrationOptions eye;
  eye.min_alignments = 1;
  EXPECT_EQ(WhyInvalid(eye).rfind("min_alignments: expected at least 2", 0), 0u);

  PhantomCalibrationOptions phantom;
  phantom.condition_warning = -5.0;
  EXPECT_EQ(WhyInvalid(phantom).rfind("condition_warning: ", 0), 0u);
  phantom = {};
  phantom.observability.unidentifiable_ratio = 2.0;
  EXPECT_EQ(WhyInvalid(phantom).rfind("observability.unidentifiable_ratio: ", 0), 0u);
}

TEST(OptionsValidationTest, SolvesRefuseInvalidOptionsBeforeAnyWork) {
  PivotCalibrationOptions pivot;
  pivot.max_iterations = 0;
  try {
    CalibratePivot({}, pivot);  // no poses either: the options are checked first
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "pivot calibration: max_iterations: expected at least 1, got 0");
  }
  TrackerCalibrationOptions tracker;
  tracker.table.spacing_mm = -50.0;
  try {
    CalibrateTracker({}, tracker);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("table: spacing_mm: ", 0), 0u) << e.what();
  }
  EyeCalibrationOptions eye;
  eye.max_iterations = -3;
  EXPECT_THROW(CalibrateEye({}, eye), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
