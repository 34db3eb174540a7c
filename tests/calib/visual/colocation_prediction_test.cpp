// The predicted colocation error against closed forms for one source at a time: a drawn tip's
// error is seen as it is, a common eye error is scaled by equation (8)'s depth ratio, an image
// shift on the screen by the complementary ratio; and the inputs are checked by name.
#include "calib/visual/colocation_prediction.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

namespace colocate::calib {
namespace {

// One head pose and one tip (extents zero): only the errors vary between draws. Eyes at
// z = 620 mm, the tip 180 mm in front of the screen.
ColocationGeometry FixedGeometry() {
  ColocationGeometry g;
  g.head_half_extent_mm.setZero();
  g.head_tilt_rad = 0.0;
  g.tip_half_extent_mm.setZero();
  g.p_screen_head_mm = {0.0, -150.0, 620.0};
  g.p_screen_tip_mm = {0.0, 0.0, 180.0};
  g.samples = 4000;
  return g;
}

// A receiver mounted square on the head, 42 mm above and 24 mm behind the eyes.
ChainUncertainty Eyes() {
  ChainUncertainty u;
  u.p_receiver_left_eye_mm = {-31.0, -42.0, 24.0};
  u.p_receiver_right_eye_mm = {31.0, -42.0, 24.0};
  u.X_receiver_head.translation() = Eigen::Vector3d(0.0, -42.0, 24.0);
  return u;
}

// The same user with the receiver mounted turned: `R_head_receiver` the receiver's axes in the
// head frame. Every receiver-frame input turns with it.
ChainUncertainty Remounted(ChainUncertainty u, const Eigen::Matrix3d& R_head_receiver) {
  Eigen::Isometry3d X_head_receiver_old = u.X_receiver_head.inverse();
  Eigen::Isometry3d X_head_receiver_new = Eigen::Isometry3d::Identity();
  X_head_receiver_new.linear() = R_head_receiver;
  X_head_receiver_new.translation() = X_head_receiver_old.translation();
  const Eigen::Isometry3d X_new_old = X_head_receiver_new.inverse() * X_head_receiver_old;
  u.p_receiver_left_eye_mm = X_new_old * u.p_receiver_left_eye_mm;
  u.p_receiver_right_eye_mm = X_new_old * u.p_receiver_right_eye_mm;
  const Eigen::Matrix3d R = X_new_old.linear();
  u.left_eye_covariance_mm2 = R * u.left_eye_covariance_mm2 * R.transpose();
  u.right_eye_covariance_mm2 = R * u.right_eye_covariance_mm2 * R.transpose();
  u.X_receiver_head = X_head_receiver_new.inverse();
  return u;
}

// The RMS of 4000 draws is within about 1.1% (one standard error) of the true RMS; 4% is 3.5
// standard errors.
constexpr double kMonteCarloTolerance = 0.04;

TEST(ColocationPredictionTest, NoErrorAnywhereIsNoColocationError) {
  const ColocationPrediction p = PredictColocation(Eyes());
  EXPECT_LT(p.rms_mm, 1e-9);
  EXPECT_LT(p.p95_mm, 1e-9);
  EXPECT_EQ(p.samples, ColocationGeometry{}.samples);
}

TEST(ColocationPredictionTest, ATipErrorIsSeenAsItIs) {
  // With the eyes right, the user sees the point where it is drawn: the colocation error is the
  // drawn tip's error, 1.0 mm RMS in 3-D.
  ChainUncertainty u = Eyes();
  u.phantom_tip_mm = 1.0;
  const ColocationPrediction p = PredictColocation(u, FixedGeometry());
  EXPECT_NEAR(p.rms_mm, 1.0, kMonteCarloTolerance);
  EXPECT_DOUBLE_EQ(p.phantom_mm, p.rms_mm);
  EXPECT_LT(p.tracker_mm, 1e-9);  // rounding only
  EXPECT_LT(p.eyes_mm, 1e-9);
  EXPECT_LT(p.screen_mm, 1e-9);
  EXPECT_LT(p.projector_mm, 1e-9);
  // |e| of a 3-D Gaussian: its 95th percentile is 2.80 sigma per axis = 1.62 RMS.
  EXPECT_NEAR(p.p95_mm, 2.7955 / std::sqrt(3.0), 0.05);
}

TEST(ColocationPredictionTest, AHeadPositionErrorIsScaledByEquationEight) {
  // Both eyes move by the head's error eps: |F - E| = |E_z| / |A_z + eps_z| |eps|, here
  // 180 / 620 of the head's 2.0 mm (eps_z << A_z).
  ChainUncertainty u = Eyes();
  u.head_position_mm = 2.0;
  const ColocationPrediction p = PredictColocation(u, FixedGeometry());
  EXPECT_NEAR(p.rms_mm / (2.0 * 180.0 / 620.0), 1.0, kMonteCarloTolerance);
  EXPECT_DOUBLE_EQ(p.tracker_mm, p.rms_mm);
}

TEST(ColocationPredictionTest, AnErrorBothEyesShareMattersLessThanIndependentOnes) {
  // Shared by both offsets, an eye error moves the seen point as a head error does
  // (equation 8); the same error in each eye independently changes the disparity, and the
  // seen depth with it.
  ChainUncertainty shared = Eyes();
  shared.left_eye_shared_covariance_mm2 = Eigen::Matrix3d::Identity() * (4.0 / 3.0);
  shared.right_eye_shared_covariance_mm2 = Eigen::Matrix3d::Identity() * (4.0 / 3.0);
  const ColocationPrediction common = PredictColocation(shared, FixedGeometry());
  EXPECT_NEAR(common.rms_mm / (2.0 * 180.0 / 620.0), 1.0, kMonteCarloTolerance);
  EXPECT_DOUBLE_EQ(common.eyes_mm, common.rms_mm);
  ChainUncertainty independent = Eyes();
  independent.left_eye_covariance_mm2 = Eigen::Matrix3d::Identity() * (4.0 / 3.0);
  independent.right_eye_covariance_mm2 = Eigen::Matrix3d::Identity() * (4.0 / 3.0);
  EXPECT_GT(PredictColocation(independent, FixedGeometry()).rms_mm, 2.0 * common.rms_mm);
}

TEST(ColocationPredictionTest, AnImageShiftOnTheScreenIsScaledByTheComplementaryRatio) {
  // Both images move by d on the screen: by similar triangles the seen point moves by
  // d (A_z - E_z) / A_z, here (620 - 180) / 620 of the projector's 0.5 mm.
  ChainUncertainty u = Eyes();
  u.projector_mm = 0.5;
  const ColocationPrediction p = PredictColocation(u, FixedGeometry());
  EXPECT_NEAR(p.rms_mm / (0.5 * 440.0 / 620.0), 1.0, kMonteCarloTolerance);
  EXPECT_DOUBLE_EQ(p.projector_mm, p.rms_mm);
}

TEST(ColocationPredictionTest, AScreenTranslationMovesTipAndEyesTogether) {
  // A translation error of X_screen_phantom along the screen moves the drawn tip and the
  // modelled eyes by the same vector, so both images move by it: the tip is seen displaced by
  // (1 - E_z / A_z) of it, less than a tip error alone of the same size.
  ChainUncertainty u = Eyes();
  u.screen_covariance.diagonal() << 0.0, 0.0, 0.0, 1.0, 1.0, 0.0;
  const ColocationPrediction screen = PredictColocation(u, FixedGeometry());
  EXPECT_NEAR(screen.rms_mm / (std::sqrt(2.0) * 440.0 / 620.0), 1.0, kMonteCarloTolerance);
  EXPECT_DOUBLE_EQ(screen.screen_mm, screen.rms_mm);
}

TEST(ColocationPredictionTest, SharesAddRoughlyInQuadratureAndTheFigureIsRepeatable) {
  ChainUncertainty u = Eyes();
  u.phantom_tip_mm = 0.5;
  u.head_position_mm = 1.0;
  u.head_orientation_rad = 0.003;
  u.left_eye_covariance_mm2 = Eigen::Vector3d(1.0, 1.0, 4.0).asDiagonal();
  u.right_eye_covariance_mm2 = Eigen::Vector3d(1.0, 1.0, 4.0).asDiagonal();
  u.left_eye_shared_covariance_mm2 = Eigen::Matrix3d::Identity() / 3.0;
  u.right_eye_shared_covariance_mm2 = Eigen::Matrix3d::Identity() / 3.0;
  u.projector_mm = 0.3;
  u.screen_covariance.diagonal() << 1e-6, 1e-6, 1e-6, 0.09, 0.09, 0.09;
  const ColocationPrediction a = PredictColocation(u);
  const ColocationPrediction b = PredictColocation(u);
  EXPECT_EQ(a.rms_mm, b.rms_mm);  // a fixed seed: a republished profile does not change
  const double quadrature = std::sqrt(a.phantom_mm * a.phantom_mm + a.screen_mm * a.screen_mm +
                                      a.tracker_mm * a.tracker_mm + a.eyes_mm * a.eyes_mm +
                                      a.projector_mm * a.projector_mm);
  EXPECT_NEAR(a.rms_mm / quadrature, 1.0, 0.1) << a.ToString();
  EXPECT_GT(a.p95_mm, a.rms_mm);
  EXPECT_NE(a.ToString().find("eyes"), std::string::npos);
}

TEST(ColocationPredictionTest, HowTheReceiverSitsOnTheHeadDoesNotMatter) {
  // The eyes face the screen whatever the mount: the same user, the same errors in head-frame
  // terms, with the receiver turned a quarter about x (cable to the back) and upside down.
  ChainUncertainty u = Eyes();
  u.left_eye_covariance_mm2 = Eigen::Vector3d(0.2, 0.3, 1.2).asDiagonal();
  u.right_eye_covariance_mm2 = Eigen::Vector3d(0.2, 0.3, 1.2).asDiagonal();
  u.head_position_mm = 1.0;
  u.phantom_tip_mm = 0.5;
  const double square = PredictColocation(u).rms_mm;
  const Eigen::Matrix3d quarter =
      Eigen::AngleAxisd(EIGEN_PI / 2, Eigen::Vector3d::UnitX()).matrix();
  const Eigen::Matrix3d upside_down =
      Eigen::AngleAxisd(EIGEN_PI, Eigen::Vector3d::UnitZ()).matrix();
  for (const Eigen::Matrix3d& R : {quarter, upside_down}) {
    const ChainUncertainty turned = Remounted(u, R);
    EXPECT_GT((turned.p_receiver_left_eye_mm - u.p_receiver_left_eye_mm).norm(), 10.0);
    // Different draws of the same distributions (the covariances' square roots turn too).
    EXPECT_NEAR(PredictColocation(turned).rms_mm / square, 1.0, 0.05);
  }
}

TEST(ColocationPredictionTest, BadInputIsRefusedByName) {
  auto message = [](const ChainUncertainty& u, const ColocationGeometry& g) -> std::string {
    try {
      PredictColocation(u, g);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  ChainUncertainty u = Eyes();
  u.phantom_tip_mm = std::nan("");
  EXPECT_NE(message(u, {}).find("phantom_tip_mm"), std::string::npos);
  u = Eyes();
  u.left_eye_covariance_mm2(0, 1) = 0.5;  // not symmetric
  EXPECT_NE(message(u, {}).find("left_eye_covariance_mm2: must be symmetric"), std::string::npos);
  u = Eyes();
  u.right_eye_covariance_mm2 = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();
  EXPECT_NE(message(u, {}).find("right_eye_covariance_mm2: must be positive semi-definite"),
            std::string::npos);
  u = Eyes();
  u.left_eye_shared_covariance_mm2(2, 2) = -0.1;
  EXPECT_NE(message(u, {}).find("left_eye_shared_covariance_mm2"), std::string::npos);
  u = Eyes();
  u.p_receiver_right_eye_mm.x() = INFINITY;
  EXPECT_NE(message(u, {}).find("p_receiver_right_eye_mm"), std::string::npos);
  ColocationGeometry g;
  g.p_screen_tip_mm.z() = 20.0;
  EXPECT_NE(message(Eyes(), g).find("tips reach the screen"), std::string::npos);
  g = ColocationGeometry{};
  g.p_screen_head_mm.z() = 300.0;
  EXPECT_NE(message(Eyes(), g).find("within 150 mm of a tip"), std::string::npos);
  u = Eyes();
  u.screen_covariance(3, 3) = -1.0;
  EXPECT_NE(message(u, {}).find("screen_covariance: must be positive semi-definite"),
            std::string::npos);
  u = Eyes();
  u.X_receiver_head.linear() *= 2.0;
  EXPECT_NE(message(u, {}).find("X_receiver_head"), std::string::npos);
  g = ColocationGeometry{};
  g.samples = 0;
  EXPECT_NE(message(Eyes(), g).find("samples"), std::string::npos);
}

}  // namespace
}  // namespace colocate::calib
