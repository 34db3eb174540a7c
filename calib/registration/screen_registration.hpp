#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/registration/touched_point_uncertainty.hpp"

namespace colocate::calib {

// The screen frame S: origin at the centre of the display surface, x to the right, y up along
// the surface, z out of the surface toward the viewer. Points on the surface have z = 0.
enum class ScreenCorner { kLowerLeft, kLowerRight, kUpperRight, kUpperLeft };

// Position of a corner in S for a screen of the given size: (+-width/2, +-height/2).
Eigen::Vector2d ScreenCornerPosition(ScreenCorner corner, double width_mm, double height_mm);
// "lower_left", "lower_right", "upper_right", "upper_left" (also "ll", "lr", "ur", "ul").
// Throws std::invalid_argument naming the text otherwise.
ScreenCorner ParseScreenCorner(const std::string& text);

// A point of known screen position (a corner or marker) touched with the calibrated PHANToM.
struct ScreenTouch {
  Eigen::Vector2d p_screen_mm = Eigen::Vector2d::Zero();  // (x, y) on the surface, z = 0
  Eigen::Vector3d p_phantom = Eigen::Vector3d::Zero();    // measured, PHANToM base frame P0
};

// Options for RegisterScreen.
struct ScreenRegistrationOptions {
  // Touches needed at least (three non-collinear points fix the pose). Default 3.
  int min_touches = 3;
  // Refused when a distance between two touched points differs from the distance between their
  // screen positions by more than this: the width, height or corner labels are wrong.
  // Default 10 mm.
  double max_distance_discrepancy_mm = 10.0;

  // False with *error naming the field for fewer than 3 touches or a discrepancy that is not a
  // finite number > 0.
  bool IsValid(std::string* error) const;
};

// The pose of the PHANToM base in the screen frame, by absolute orientation (Umeyama, no scale)
// of the touched points against their screen positions. Invariant: X_screen_phantom is rigid.
struct ScreenRegistration {
  Eigen::Isometry3d X_screen_phantom = Eigen::Isometry3d::Identity();
  double width_mm = 0.0;
  double height_mm = 0.0;
  // residuals_mm[i] = |X_screen_phantom * p_phantom_i - (x_i, y_i, 0)|;
  // rms_residual_mm = sqrt(mean residuals_mm^2).
  std::vector<double> residuals_mm;
  double rms_residual_mm = 0.0;
  double max_residual_mm = 0.0;
  // RMS of the registered points' z in S: how far the touches are from the surface plane.
  double rms_out_of_plane_mm = 0.0;
  // max over pairs |(|p_phantom_i - p_phantom_j|) - (|p_screen_i - p_screen_j|)|.
  double max_distance_discrepancy_mm = 0.0;
  // Uncertainty of X_screen_phantom as the perturbation (exp(dr) R, t + dt): dr in rad about the
  // screen axes, dt in mm, ordered (rx, ry, rz, tx, ty, tz); covariance
  // nu / (nu - 2) s^2 (J^T J)^-1 with s^2 = sum |residual|^2 / nu, nu = 3 n - 6 (the Student t's
  // covariance: s^2 from so few residuals is itself uncertain). Zero when 3 n - 6 <= 0.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  // The two parts of `covariance`: the touches' own noise (the formula above) and the touched
  // points' shared error (DeclareTouchedPointUncertainty; zero when none is declared). A consumer
  // that also counts the PHANToM table's tip error itself (the eye calibration's shared errors,
  // the colocation prediction) takes covariance_white: the table's error moves the registration
  // and the tips it is used with together, in part cancelling, not adding.
  Eigen::Matrix<double, 6, 6> covariance_white = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> covariance_touched_points = Eigen::Matrix<double, 6, 6>::Zero();
  // d (the perturbation) / d p: how the estimate moves with the touched points' upstream
  // parameters p (DeclareTouchedPointUncertainty's M, 6 x K; 6 x 0 when none is declared), so
  // that a stage using this registration with the same table (the world frame) can count the
  // shared error once: covariance_touched_points = M C_p M^T.
  Eigen::Matrix<double, 6, Eigen::Dynamic> sensitivity_touched_points =
      Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 0);
  Eigen::Vector3d rotation_stddev_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_stddev_mm = Eigen::Vector3d::Zero();
  int num_touches = 0;

  std::string Report() const;
};

// Throws std::invalid_argument for non-finite values, a non-positive size, too few or
// collinear touches, or a distance discrepancy above the option's limit.
ScreenRegistration RegisterScreen(const std::vector<ScreenTouch>& touches, double width_mm,
                                  double height_mm, const ScreenRegistrationOptions& options = {});

// Sets registration->covariance_touched_points to what `points` does to the estimate (the
// touched p_phantom_i's Jacobians T_i: the translation rows of calib::StylusPoseJacobian; it moves
// by M dp, M = -(J^T J)^-1 sum_i J_i^T R T_i, kept as sensitivity_touched_points; J_i = [-[R p_i]x,
// I] the residual's Jacobian, R the estimate's rotation) and the covariance (and standard
// deviations) to covariance_white plus it. The estimate is unchanged. Slightly conservative: the
// part of the table's error that varies between the touches is in s^2 too. Throws
// std::invalid_argument naming the field for a Jacobian count other than the touches', sizes that
// do not match the covariance, or non-finite values.
void DeclareTouchedPointUncertainty(const std::vector<ScreenTouch>& touches,
                                    const TouchedPointUncertainty& points,
                                    ScreenRegistration* registration);

// The uncertainty of PHANToM points put in the screen frame through `registration`
// (p_screen_i = X_screen_phantom p_phantom_i), for a stage that takes them there (the world
// frame): upstream parameters (w, q), w the registration's own error (covariance_white, 6), q the
// parameters of `phantom_points` (those the registration's touches were declared with, whose
// effect on it is sensitivity_touched_points, 6 x K); d p_screen_i / d (w, q) =
// [A_i, A_i M + R T_i], A_i = [-[R p_phantom_i]x, I]. The table's error moves the registration
// and the points together, in part cancelling. phantom_points may be empty (K = 0, no
// Jacobians): points exact in the PHANToM frame, only w carried. Throws std::invalid_argument
// naming the field for a Jacobian count other than the points', non-finite values, or a
// sensitivity_touched_points that is not 6 x K (the registration declared for other parameters).
TouchedPointUncertainty RegisteredPointUncertainty(const ScreenRegistration& registration,
                                                   const std::vector<Eigen::Vector3d>& p_phantom,
                                                   const TouchedPointUncertainty& phantom_points);

// The predicted error of a PHANToM point registered where it lands at p_screen (screen frame,
// mm): the registration's covariance carried to that point, J = [-[p_screen - t]x, I] for the
// perturbation (exp(dr) R, t + dt); returned as the 3D RMS, sqrt(trace(J C J^T)), mm.
double PredictedScreenPointStddevMm(const ScreenRegistration& registration,
                                    const Eigen::Vector3d& p_screen);

// The largest PredictedScreenPointStddevMm over the screen's four corners (+-w/2, +-h/2, 0):
// where the registration's rotation error shows most on the display.
double MaxScreenCornerStddevMm(const ScreenRegistration& registration);

}  // namespace colocate::calib
