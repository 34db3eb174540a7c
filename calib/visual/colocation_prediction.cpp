#include "calib/visual/colocation_prediction.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "calib/visual/colocation.hpp"

namespace colocate::calib {
namespace {

bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}

std::string Text(double value) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

// A figure that must be a finite standard deviation (>= 0).
bool CheckSpread(double value, const std::string& field, std::string* why) {
  if (std::isfinite(value) && value >= 0.0) return true;
  return Fail(why, field + ": must be finite and >= 0, got " + Text(value));
}

bool CheckSpread(const Eigen::Vector3d& value, const std::string& field, std::string* why) {
  for (int i = 0; i < 3; ++i) {
    if (!CheckSpread(value[i], field + "[" + std::to_string(i) + "]", why)) return false;
  }
  return true;
}

bool CheckFinite(const Eigen::Vector3d& value, const std::string& field, std::string* why) {
  if (value.allFinite()) return true;
  return Fail(why, field + ": must be finite");
}

// A symmetric positive semi-definite matrix (to rounding) or a reason why not.
template <int N>
bool CheckCovariance(const Eigen::Matrix<double, N, N>& c, const std::string& field,
                     std::string* why) {
  if (!c.allFinite()) return Fail(why, field + ": must be finite");
  const double scale = std::max(1.0, c.cwiseAbs().maxCoeff());
  if ((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return Fail(why, field + ": must be symmetric");
  }
  const double smallest =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>>(c).eigenvalues().minCoeff();
  if (smallest < -1e-9 * scale) {
    return Fail(why,
                field + ": must be positive semi-definite (eigenvalue " + Text(smallest) + ")");
  }
  return true;
}

bool CheckRigid(const Eigen::Isometry3d& X, const std::string& field, std::string* why) {
  if (!X.matrix().allFinite()) return Fail(why, field + ": must be finite");
  const Eigen::Matrix3d R = X.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0.0) {
    return Fail(why, field + ": its rotation is not a rotation");
  }
  return true;
}

// S with S S^T = c for a covariance c (negative rounding in an eigenvalue taken as zero).
template <int N>
Eigen::Matrix<double, N, N> SquareRoot(const Eigen::Matrix<double, N, N>& c) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eigen(c);
  return eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

// L with L L^T = c, lower triangular (a covariance semi-definite to rounding gets a ridge of
// 1e-12 of its trace).
Eigen::Matrix3d CholeskyRoot(const Eigen::Matrix3d& c) {
  if (c.isZero(0.0)) return Eigen::Matrix3d::Zero();
  const Eigen::LLT<Eigen::Matrix3d> llt(c + 1e-12 * c.trace() * Eigen::Matrix3d::Identity());
  if (llt.info() == Eigen::Success) return llt.matrixL();
  return SquareRoot<3>(c);
}

Eigen::Matrix3d RotationOf(const Eigen::Vector3d& rotation_vector_rad) {
  const double angle = rotation_vector_rad.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rotation_vector_rad / angle).toRotationMatrix();
}

// One draw of the geometry and of every stage's error, in units of its standard deviation.
struct Draw {
  Eigen::Isometry3d X_screen_head = Eigen::Isometry3d::Identity();  // the head frame H
  Eigen::Vector3d p_screen_tip = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> screen;
  Eigen::Vector3d tip, head_position, head_rotation, left_eye, right_eye, both_eyes;
  Eigen::Vector2d image;
};

// Which stages' errors a pass includes.
struct Sources {
  bool phantom = true, screen = true, tracker = true, eyes = true, projector = true;
};

double RmsOf(const std::vector<double>& errors) {
  double sum = 0.0;
  for (double e : errors) sum += e * e;
  return std::sqrt(sum / static_cast<double>(errors.size()));
}

std::vector<double> Errors(const ChainUncertainty& u, const std::vector<Draw>& draws,
                           const Sources& on) {
  const double per_axis_tip = u.phantom_tip_mm / std::sqrt(3.0);
  const double per_axis_head = u.head_position_mm / std::sqrt(3.0);
  const double per_axis_image = u.projector_mm / std::sqrt(2.0);
  // One draw of the shared error drives both eyes: Cholesky factors, which for two similar
  // covariances are similar, so the eyes move together.
  const Eigen::Matrix3d left_shared_root = CholeskyRoot(u.left_eye_shared_covariance_mm2);
  const Eigen::Matrix3d right_shared_root = CholeskyRoot(u.right_eye_shared_covariance_mm2);
  const Eigen::Matrix3d left_root = SquareRoot<3>(u.left_eye_covariance_mm2);
  const Eigen::Matrix3d right_root = SquareRoot<3>(u.right_eye_covariance_mm2);
  const Eigen::Matrix<double, 6, 6> screen_root = SquareRoot<6>(u.screen_covariance);
  const Eigen::Isometry3d X_head_receiver = u.X_receiver_head.inverse();
  std::vector<double> errors;
  errors.reserve(draws.size());
  for (const Draw& d : draws) {
    // What the chain believes, in the screen frame before the screen registration's error.
    const Eigen::Vector3d tip_drawn = d.p_screen_tip + (on.phantom ? per_axis_tip : 0.0) * d.tip;
    // The head receiver where it is (the head frame drawn, the receiver mounted on it as the
    // user's head frame says) and where the corrected tracker puts it.
    const Eigen::Isometry3d X_screen_receiver = d.X_screen_head * X_head_receiver;
    Eigen::Isometry3d X_screen_receiver_modelled = X_screen_receiver;
    if (on.tracker) {
      X_screen_receiver_modelled.linear() =
          RotationOf(u.head_orientation_rad * d.head_rotation) * X_screen_receiver.linear();
      X_screen_receiver_modelled.translation() += per_axis_head * d.head_position;
    }
    const double eyes_on = on.eyes ? 1.0 : 0.0;
    const Eigen::Vector3d left =
        u.p_receiver_left_eye_mm +
        eyes_on * (left_root * d.left_eye + left_shared_root * d.both_eyes);
    const Eigen::Vector3d right =
        u.p_receiver_right_eye_mm +
        eyes_on * (right_root * d.right_eye + right_shared_root * d.both_eyes);
    // Everything the chain puts in the screen frame passes through X_screen_phantom: its error
    // moves the drawn tip and the modelled eyes together (about the PHANToM base).
    const Eigen::Matrix<double, 6, 1> screen_error =
        on.screen ? Eigen::Matrix<double, 6, 1>(screen_root * d.screen)
                  : Eigen::Matrix<double, 6, 1>::Zero();
    const Eigen::Matrix3d dR = RotationOf(screen_error.head<3>());
    auto through_screen = [&](const Eigen::Vector3d& p_screen) -> Eigen::Vector3d {
      return dR * (p_screen - u.p_screen_phantom_mm) + u.p_screen_phantom_mm +
             screen_error.tail<3>();
    };
    const StereoEyes actual{X_screen_receiver * u.p_receiver_left_eye_mm,
                            X_screen_receiver * u.p_receiver_right_eye_mm};
    const StereoEyes modelled{through_screen(X_screen_receiver_modelled * left),
                              through_screen(X_screen_receiver_modelled * right)};
    const Eigen::Vector2d image_offset =
        on.projector ? Eigen::Vector2d(per_axis_image * d.image) : Eigen::Vector2d::Zero();
    const DisplayMap display = [&image_offset](const Eigen::Vector2d& p) {
      return Eigen::Vector2d(p + image_offset);
    };
    errors.push_back(
        ColocationError(actual, modelled, through_screen(tip_drawn), d.p_screen_tip, display));
  }
  return errors;
}

std::vector<Draw> DrawAll(const ColocationGeometry& g) {
  std::mt19937 rng(g.seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto box = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
    return Eigen::Vector3d(
        centre + half.cwiseProduct(Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng))));
  };
  auto gaussian3 = [&] { return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)); };
  std::vector<Draw> draws(static_cast<std::size_t>(g.samples));
  for (Draw& d : draws) {
    d.X_screen_head.linear() =
        (Eigen::AngleAxisd(g.head_tilt_rad * uniform(rng), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(g.head_tilt_rad * uniform(rng), Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
    d.X_screen_head.translation() = box(g.p_screen_head_mm, g.head_half_extent_mm);
    d.p_screen_tip = box(g.p_screen_tip_mm, g.tip_half_extent_mm);
    d.tip = gaussian3();
    d.screen << gaussian3(), gaussian3();
    d.head_position = gaussian3();
    d.head_rotation = gaussian3();
    d.left_eye = gaussian3();
    d.right_eye = gaussian3();
    d.both_eyes = gaussian3();
    d.image = Eigen::Vector2d(normal(rng), normal(rng));
  }
  return draws;
}

}  // namespace

bool ChainUncertainty::IsValid(std::string* why) const {
  return CheckSpread(phantom_tip_mm, "phantom_tip_mm", why) &&
         CheckCovariance<6>(screen_covariance, "screen_covariance", why) &&
         CheckRigid(X_receiver_head, "X_receiver_head", why) &&
         CheckFinite(p_screen_phantom_mm, "p_screen_phantom_mm", why) &&
         CheckSpread(head_position_mm, "head_position_mm", why) &&
         CheckSpread(head_orientation_rad, "head_orientation_rad", why) &&
         CheckFinite(p_receiver_left_eye_mm, "p_receiver_left_eye_mm", why) &&
         CheckFinite(p_receiver_right_eye_mm, "p_receiver_right_eye_mm", why) &&
         CheckCovariance<3>(left_eye_covariance_mm2, "left_eye_covariance_mm2", why) &&
         CheckCovariance<3>(right_eye_covariance_mm2, "right_eye_covariance_mm2", why) &&
         CheckCovariance<3>(left_eye_shared_covariance_mm2, "left_eye_shared_covariance_mm2",
                            why) &&
         CheckCovariance<3>(right_eye_shared_covariance_mm2, "right_eye_shared_covariance_mm2",
                            why) &&
         CheckSpread(projector_mm, "projector_mm", why);
}

bool ColocationGeometry::IsValid(std::string* why) const {
  if (!CheckFinite(p_screen_head_mm, "p_screen_head_mm", why) ||
      !CheckSpread(head_half_extent_mm, "head_half_extent_mm", why) ||
      !CheckFinite(p_screen_tip_mm, "p_screen_tip_mm", why) ||
      !CheckSpread(tip_half_extent_mm, "tip_half_extent_mm", why) ||
      !CheckSpread(head_tilt_rad, "head_tilt_rad", why)) {
    return false;
  }
  if (head_tilt_rad >= std::acos(0.0)) {
    return Fail(why, "head_tilt_rad: must be below 90 degrees, got " + Text(head_tilt_rad));
  }
  if (samples < 10 || samples > 1000000) {
    return Fail(why, "samples: must be in [10, 1000000], got " + std::to_string(samples));
  }
  // The closest a head (its receiver; eyes sit within a head's reach of it) and a tip come to
  // the screen and to each other.
  const double head_nearest_mm = p_screen_head_mm.z() - head_half_extent_mm.z();
  const double tip_nearest_mm = p_screen_tip_mm.z() - tip_half_extent_mm.z();
  const double tip_farthest_mm = p_screen_tip_mm.z() + tip_half_extent_mm.z();
  if (!(tip_nearest_mm > 0.0)) {
    return Fail(why, "p_screen_tip_mm: tips reach the screen (nearest z " + Text(tip_nearest_mm) +
                         " mm); they must stay in front of it");
  }
  if (!(head_nearest_mm > tip_farthest_mm + 150.0)) {
    return Fail(why, "p_screen_head_mm: heads come within 150 mm of a tip (head z from " +
                         Text(head_nearest_mm) + " mm, tips up to " + Text(tip_farthest_mm) +
                         " mm)");
  }
  return true;
}

std::string ColocationPrediction::ToString() const {
  char text[240];
  std::snprintf(text, sizeof text,
                "rms %.2f mm, 95%% %.2f mm (PHANToM %.2f, screen %.2f, tracker %.2f, eyes %.2f, "
                "projector %.2f mm)",
                rms_mm, p95_mm, phantom_mm, screen_mm, tracker_mm, eyes_mm, projector_mm);
  return text;
}

ColocationPrediction PredictColocation(const ChainUncertainty& uncertainty,
                                       const ColocationGeometry& geometry) {
  std::string why;
  if (!uncertainty.IsValid(&why)) throw std::invalid_argument("PredictColocation: " + why);
  if (!geometry.IsValid(&why)) throw std::invalid_argument("PredictColocation: geometry." + why);
  // The same draws for the total and every share (common random numbers): the shares and the
  // total are then comparable, and the result depends only on the inputs.
  const std::vector<Draw> draws = DrawAll(geometry);
  ColocationPrediction out;
  out.samples = geometry.samples;
  std::vector<double> total = Errors(uncertainty, draws, Sources{});
  out.rms_mm = RmsOf(total);
  std::sort(total.begin(), total.end());
  out.p95_mm = total[static_cast<std::size_t>(0.95 * static_cast<double>(total.size() - 1))];
  auto only = [&](bool Sources::*source) {
    Sources s{false, false, false, false, false};
    s.*source = true;
    return RmsOf(Errors(uncertainty, draws, s));
  };
  out.phantom_mm = only(&Sources::phantom);
  out.screen_mm = only(&Sources::screen);
  out.tracker_mm = only(&Sources::tracker);
  out.eyes_mm = only(&Sources::eyes);
  out.projector_mm = only(&Sources::projector);
  return out;
}

}  // namespace colocate::calib
