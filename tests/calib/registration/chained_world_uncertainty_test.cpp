// Issue 12, the chain: an application's world frame is touched with the calibrated PHANToM, the
// touched tips put in the screen frame through X_screen_phantom, which was registered from tips of
// the same table (server/solve/solve_frames.cpp's SolveWorld). Every point shares the table's
// error and the registration's. Over 50 seeded workbenches (clients/sim/workbench's arm, screen
// and world touches; the PHANToM calibrated from its grids as the server does) and two
// applications each, the world frame must be as uncertain as its covariance says: mean NEES / 6
// in [0.7, 1.4] with the shared error declared (WorldFrameSharedCovariance of
// RegisteredPointUncertainty), and the predicted error at the workspace's far point matching the
// observed one. With precise touches (0.1 mm) the shared error dominates and the touch noise
// alone is far too small. The truth is the simulator's own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/phantom_calibration.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/world_frame.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "tests/calib/pose_nees.hpp"
#include "tests/calib/registration/chained_bench.hpp"

namespace colocate::calib {
namespace {

constexpr int kWorkbenches = 50;
constexpr int kApplications = 2;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using testing::NeesPerDof;
using testing::Perturbation;

struct Figures {
  int frames = 0;
  double declared = 0.0, undeclared = 0.0;  // mean NEES / 6, with and without the shared error
  double far_mm = 0.0, far_predicted_mm = 0.0, far_undeclared_mm = 0.0;  // RMS at (r, r, 0)
};

Figures Measure(double touch_noise_mm) {
  Figures f;
  double far_sq = 0, predicted_sq = 0, undeclared_sq = 0;
  for (int seed = 1; seed <= kWorkbenches; ++seed) {
    const testing::ChainedBench bench = testing::MakeChainedBench(seed);
    if (!bench.table) continue;
    const sim::PhantomSimulator& phantom = *bench.phantom;
    const sim::RawWorkbenchTruth& truth = bench.truth;
    const PhantomModel& calibrated = bench.table->model;
    auto tip_uncertainty = [&](const std::vector<JointAngles>& psi) {
      return testing::TipUncertainty(*bench.table, psi);
    };

    // The screen registered from the same table, its touched points' error declared.
    const testing::BenchTouches bench_touches = testing::TouchesOf(bench);
    const std::vector<ScreenTouch>& touches = bench_touches.touches;
    const std::vector<JointAngles>& touched = bench_touches.psi;
    const double x_max = bench_touches.x_max, y_max = bench_touches.y_max;
    ScreenRegistration reg = RegisterScreen(touches, 2.0 * x_max, 2.0 * y_max);
    DeclareTouchedPointUncertainty(touches, tip_uncertainty(touched), &reg);

    for (int a = 0; a < kApplications; ++a) {
      sim::RawWorldSimOptions world;
      world.seed = static_cast<std::uint32_t>(seed * 100 + a);
      world.touch_noise_mm = touch_noise_mm;
      world.X_screen_world.linear() =
          Eigen::AngleAxisd(DegToRad(30.0) * a, Eigen::Vector3d::UnitZ()).matrix();
      world.X_screen_world.translation() = Eigen::Vector3d(100.0 * a, -50.0 * a, 0.0);
      const sim::RawWorldTouches w = sim::SimulateRawWorld(phantom, truth, world);
      const std::vector<JointAngles> psi = {w.psi_origin_rad, w.psi_x_rad, w.psi_y_rad};
      std::vector<Eigen::Vector3d> p_phantom, p_screen;
      for (const JointAngles& p : psi) {
        p_phantom.push_back(TipPositionFromReadings(calibrated, p));
        p_screen.push_back(reg.X_screen_phantom * p_phantom.back());
      }
      const std::vector<WorldFrameDefinition> definitions = {
          {p_screen[0], p_screen[1] - p_screen[0], p_screen[2] - p_screen[0]}};
      const WorldFrame frame =
          ComputeWorldFrame(definitions[0].p_parent_origin, definitions[0].x_direction_parent,
                            definitions[0].y_direction_parent, Handedness::kRight);
      // The touch noise per axis, as the simulator declares it (3D RMS).
      const Eigen::Matrix<double, 6, 6> white = WorldFrameCovariance(
          definitions, true, touch_noise_mm / std::sqrt(3.0), Handedness::kRight);
      const Eigen::Matrix<double, 6, 6> declared =
          white + WorldFrameSharedCovariance(
                      definitions, true, Handedness::kRight,
                      RegisteredPointUncertainty(reg, p_phantom, tip_uncertainty(psi)));
      Eigen::Isometry3d X_screen_world = Eigen::Isometry3d::Identity();
      X_screen_world.linear() = frame.X_parent_local.linear();
      X_screen_world.translation() = frame.origin();
      const Vector6 e = Perturbation(X_screen_world, world.X_screen_world);
      f.undeclared += NeesPerDof(e, white);
      f.declared += NeesPerDof(e, declared);
      const Eigen::Vector3d far(world.axis_length_mm, world.axis_length_mm, 0.0);
      far_sq += (X_screen_world * far - world.X_screen_world * far).squaredNorm();
      predicted_sq += std::pow(PredictedWorldPointStddevMm(frame, declared, far), 2);
      undeclared_sq += std::pow(PredictedWorldPointStddevMm(frame, white, far), 2);
      ++f.frames;
    }
  }
  f.declared /= f.frames;
  f.undeclared /= f.frames;
  f.far_mm = std::sqrt(far_sq / f.frames);
  f.far_predicted_mm = std::sqrt(predicted_sq / f.frames);
  f.far_undeclared_mm = std::sqrt(undeclared_sq / f.frames);
  std::printf(
      "chained world frame, %d frames, touches %.2f mm: mean NEES/6 %.2f with the shared error "
      "declared, %.2f without; far point error rms %.2f mm, predicted %.2f mm (%.2f mm without)\n",
      f.frames, touch_noise_mm, f.declared, f.undeclared, f.far_mm, f.far_predicted_mm,
      f.far_undeclared_mm);
  return f;
}

void ExpectBelievable(const Figures& f) {
  EXPECT_GE(f.frames, 90);
  EXPECT_GE(f.declared, 0.7);
  EXPECT_LE(f.declared, 1.4);
  // The far point's predicted error within a quarter of the observed (100 frames: ~7%).
  EXPECT_GT(f.far_predicted_mm, 0.8 * f.far_mm);
  EXPECT_LT(f.far_predicted_mm, 1.25 * f.far_mm);
}

TEST(ChainedWorldUncertaintyTest, TheTablesAndTheScreensErrorAreInTheWorldFramesCovariance) {
  const Figures f = Measure(/*touch_noise_mm=*/0.5);  // the demo's touches
  ExpectBelievable(f);
  EXPECT_LT(f.declared, f.undeclared);
}

TEST(ChainedWorldUncertaintyTest, WithPreciseTouchesTheSharedErrorDominates) {
  const Figures f = Measure(/*touch_noise_mm=*/0.1);
  ExpectBelievable(f);
  EXPECT_GT(f.undeclared, 1.4);  // the touch noise alone: far too small
}

// The shared covariance of a world frame whose origin and axis points are the PHANToM points
// `p_phantom` (origin, x point, y point) put in the screen through `reg`, the points' own table
// error `tips`: what the server's chained world solve adds.
Eigen::Matrix<double, 6, 6> SharedCovarianceThrough(const ScreenRegistration& reg,
                                                    const std::vector<Eigen::Vector3d>& p_phantom,
                                                    const TouchedPointUncertainty& tips) {
  std::vector<Eigen::Vector3d> p_screen;
  for (const auto& p : p_phantom) p_screen.push_back(reg.X_screen_phantom * p);
  const std::vector<WorldFrameDefinition> definitions = {
      {p_screen[0], p_screen[1] - p_screen[0], p_screen[2] - p_screen[0]}};
  return WorldFrameSharedCovariance(definitions, true, Handedness::kRight,
                                    RegisteredPointUncertainty(reg, p_phantom, tips));
}

// An error of the table that moves every tip alike (a shift e of all tips) moves the screen
// registration by -R e, and the world points put in the screen through it not at all: the
// registration absorbs it, and the world frame must not count it.
TEST(ChainedWorldUncertaintyTest, AnErrorMovingEveryTipAlikeIsAbsorbedByTheRegistration) {
  const std::vector<ScreenTouch> touches = {{{-100, -100}, {10, 20, 5}},
                                            {{100, -100}, {210, 20, 5}},
                                            {{100, 100}, {210, 220, 5}},
                                            {{-100, 100}, {10, 220, 5}},
                                            {{0, 0}, {110, 120, 5}}};
  ScreenRegistration reg = RegisterScreen(touches, 300, 300);
  TouchedPointUncertainty shift;
  shift.parameter_covariance = Eigen::MatrixXd::Identity(1, 1);  // 1 mm^2 along the tips' x
  shift.jacobians.assign(touches.size(), Eigen::Vector3d::UnitX());
  DeclareTouchedPointUncertainty(touches, shift, &reg);
  reg.covariance_white.setZero();  // the shift alone

  const std::vector<Eigen::Vector3d> p_phantom = {{60, 70, 5}, {210, 70, 5}, {60, 190, 5}};
  shift.jacobians.assign(p_phantom.size(), Eigen::Vector3d::UnitX());
  const Eigen::Matrix<double, 6, 6> C = SharedCovarianceThrough(reg, p_phantom, shift);
  // Counted as independent of the registration it would be 1 mm^2 on the origin.
  EXPECT_LT(C.norm(), 1e-9) << C;
  const double shift_mm2 = reg.covariance_touched_points.bottomRightCorner<3, 3>().trace();
  EXPECT_NEAR(shift_mm2, 1.0, 1e-9);
}

// The same for an error that turns every tip alike about the PHANToM's origin (d p = dtheta x p),
// with a registration that is itself turned and moved: the rotation part of the cancellation.
TEST(ChainedWorldUncertaintyTest, AnErrorTurningEveryTipAlikeIsAbsorbedByTheRegistration) {
  Eigen::Isometry3d X_phantom_screen = Eigen::Isometry3d::Identity();
  X_phantom_screen.linear() = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()))
                                  .matrix();
  X_phantom_screen.translation() = Eigen::Vector3d(400.0, 250.0, -30.0);
  std::vector<ScreenTouch> touches;
  for (const Eigen::Vector2d& s :
       {Eigen::Vector2d(-150, -100), Eigen::Vector2d(150, -100), Eigen::Vector2d(150, 100),
        Eigen::Vector2d(-150, 100), Eigen::Vector2d(0, 0)}) {
    touches.push_back({s, X_phantom_screen * Eigen::Vector3d(s.x(), s.y(), 0.0)});
  }
  ScreenRegistration reg = RegisterScreen(touches, 300, 200);
  auto turn = [](const std::vector<Eigen::Vector3d>& p_phantom) {
    TouchedPointUncertainty points;
    points.parameter_covariance = Eigen::Matrix3d::Identity() * 1e-4;  // (0.57 degree)^2 per axis
    for (const Eigen::Vector3d& p : p_phantom) points.jacobians.push_back(-Skew(p));
    return points;
  };
  std::vector<Eigen::Vector3d> touched;
  for (const ScreenTouch& t : touches) touched.push_back(t.p_phantom);
  DeclareTouchedPointUncertainty(touches, turn(touched), &reg);
  reg.covariance_white.setZero();  // the turn alone

  const std::vector<Eigen::Vector3d> p_phantom = {X_phantom_screen * Eigen::Vector3d(20, 10, 0),
                                                  X_phantom_screen * Eigen::Vector3d(170, 10, 0),
                                                  X_phantom_screen * Eigen::Vector3d(20, 130, 0)};
  const Eigen::Matrix<double, 6, 6> C = SharedCovarianceThrough(reg, p_phantom, turn(p_phantom));
  EXPECT_LT(C.norm(), 1e-9) << C;
  // Counted as independent of the registration it would turn the frame by the table's turn.
  const double turn_rad2 = reg.covariance_touched_points.topLeftCorner<3, 3>().trace();
  EXPECT_GT(turn_rad2, 1e-4);
}

TEST(ChainedWorldUncertaintyTest, MismatchedSizesAreRefusedNamingTheField) {
  const std::vector<WorldFrameDefinition> definitions = {
      {Eigen::Vector3d::Zero(), Eigen::Vector3d(150, 0, 0), Eigen::Vector3d(0, 150, 0)}};
  TouchedPointUncertainty points;
  points.parameter_covariance = Eigen::MatrixXd::Identity(2, 2);
  points.jacobians.assign(2, Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 2));
  try {
    WorldFrameSharedCovariance(definitions, true, Handedness::kRight, points);
    FAIL() << "2 jacobians accepted for 3 touched points";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 jacobians for the 3 touched points"), std::string::npos)
        << e.what();
  }
  // A registration declared for no parameters cannot carry a table's.
  std::vector<ScreenTouch> touches = {{{-100, -100}, {0, 0, 0}},
                                      {{100, -100}, {200, 0, 0}},
                                      {{100, 100}, {200, 200, 0}},
                                      {{-100, 100}, {0, 200, 0}}};
  const ScreenRegistration reg = RegisterScreen(touches, 300, 300);
  points.jacobians.assign(1, Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 2));
  try {
    RegisteredPointUncertainty(reg, {Eigen::Vector3d::Zero()}, points);
    FAIL() << "a 6 x 0 sensitivity accepted for 2 parameters";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sensitivity_touched_points is 6 x 0, the points' "
                                         "parameters are 2"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace colocate::calib
