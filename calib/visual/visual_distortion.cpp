#include "calib/visual/visual_distortion.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace colocate::calib {

EyePair ParallelEyes(double mid_x_mm, double height_mm, double separation_mm) {
  return {Eigen::Vector2d(mid_x_mm - separation_mm / 2.0, height_mm),
          Eigen::Vector2d(mid_x_mm + separation_mm / 2.0, height_mm)};
}

double ScreenIntersectionX(const Eigen::Vector2d& eye, const Eigen::Vector2d& point) {
  const double dz = eye.y() - point.y();
  if (dz == 0.0) {
    throw std::domain_error("the point is at the eye's height: its ray never meets the screen");
  }
  return (point.x() - eye.x()) * eye.y() / dz + eye.x();
}

Eigen::Vector2d PerceivedPoint(const EyePair& actual, const EyePair& modelled,
                               const Eigen::Vector2d& desired) {
  const double Gx = ScreenIntersectionX(modelled.left, desired);   // (5), from B
  const double Hx = ScreenIntersectionX(modelled.right, desired);  // (4), from C
  const double Ax = actual.left.x(), Az = actual.left.y();
  const double Dx = actual.right.x(), Dz = actual.right.y();
  const double denominator = Az * Dx - Ax * Dz + Dz * Gx - Az * Hx;
  if (denominator == 0.0) {
    throw std::domain_error(
        "the actual eyes' rays are parallel: the point is perceived at "
        "infinity");
  }
  return {(Az * Dx * Gx - Ax * Dz * Hx + (Dz - Az) * Gx * Hx) / denominator,  // (2)
          (Az * Dz * Gx - Az * Dz * Hx) / denominator};                       // (3)
}

EyePair ModelledEyesForPositionError(const EyePair& actual, const Eigen::Vector2d& epsilon_mm) {
  return {actual.left + epsilon_mm, actual.right + epsilon_mm};
}

Eigen::Vector2d PositionErrorDisplacement(const Eigen::Vector2d& desired, double eye_height_mm,
                                          const Eigen::Vector2d& epsilon_mm) {
  // With B, C a translate of A, D by eps, the rays' separation at height z scales with
  // z / B_z resp. z / A_z, so F_z = E_z A_z / B_z and F - E = -(E_z / B_z) eps.
  return -(desired.y() / (eye_height_mm + epsilon_mm.y())) * epsilon_mm;
}

double PositionError(const Eigen::Vector2d& desired, double eye_height_mm,
                     const Eigen::Vector2d& epsilon_mm) {
  return std::abs(desired.y()) / std::abs(eye_height_mm + epsilon_mm.y()) * epsilon_mm.norm();
}

double PositionErrorBound(double lambda, double kappa, const Eigen::Vector2d& epsilon_mm) {
  if (!(kappa > 0.0)) {
    throw std::invalid_argument("PositionErrorBound: kappa must be positive, got " +
                                std::to_string(kappa));
  }
  return lambda / kappa * epsilon_mm.norm();
}

bool PositionErrorBoundApplies(const Eigen::Vector2d& desired, double eye_height_mm,
                               const Eigen::Vector2d& epsilon_mm, double lambda, double kappa) {
  const double Az = std::abs(eye_height_mm);
  return std::abs(desired.y()) <= lambda * Az &&       // (9)
         Az - std::abs(epsilon_mm.y()) >= kappa * Az;  // (10), corrected: >= not <=
}

EyePair ModelledEyesForOrientationError(const EyePair& actual, double epsilon_mm) {
  return {Eigen::Vector2d(actual.left.x(), actual.left.y() - epsilon_mm),     // (12), (13)
          Eigen::Vector2d(actual.right.x(), actual.right.y() + epsilon_mm)};  // (14), (15)
}

double OrientationEpsilon(double separation_mm, double angle_rad) {
  return separation_mm / 2.0 * std::sin(angle_rad);
}

namespace {

struct EyeGeometry {
  double mid_x;            // I_x
  double height;           // A_z (= D_z)
  double half_separation;  // e / 2
};

EyeGeometry Geometry(const EyePair& actual) {
  const double half = (actual.right.x() - actual.left.x()) / 2.0;
  if (!(half > 0.0)) {
    throw std::invalid_argument("the right eye must have the larger x (eye separation > 0)");
  }
  return {(actual.left.x() + actual.right.x()) / 2.0, actual.left.y(), half};
}

}  // namespace

double OrientationErrorApprox(const EyePair& actual, const Eigen::Vector2d& desired,
                              double epsilon_mm) {
  // (16) corrected: the paper prints (I_x - E_x) without absolute value; the left side is a
  // length, and without |.| the region (17) would be a half-plane rather than a diamond.
  const EyeGeometry g = Geometry(actual);
  return std::abs(desired.y()) / std::abs(g.height) * std::abs(g.mid_x - desired.x()) /
         g.half_separation * std::abs(epsilon_mm);
}

Eigen::Vector2d OrientationErrorFirstOrder(const EyePair& actual, const Eigen::Vector2d& desired,
                                           double epsilon_mm) {
  const EyeGeometry g = Geometry(actual);
  const double u = (desired.x() - g.mid_x) / g.half_separation;
  const double scale = desired.y() / g.height * epsilon_mm;
  return {scale * g.half_separation * (1.0 - u * u) / (g.height - desired.y()), scale * u};
}

bool InOrientationErrorRegion(const EyePair& actual, const Eigen::Vector2d& desired, double mu) {
  // (17) with the same correction as (16): |I_x - E_x|.
  const EyeGeometry g = Geometry(actual);
  return std::abs(desired.y()) / std::abs(g.height) * std::abs(g.mid_x - desired.x()) /
             g.half_separation <=
         mu;
}

DistortionMap ComputeDistortionMap(const DistortionGrid& grid, const EyePair& actual,
                                   const EyePair& modelled) {
  if (grid.rows < 1 || grid.columns < 1) {
    throw std::invalid_argument("distortion map: the grid needs at least one row and column");
  }
  if (!std::isfinite(grid.x_min_mm) || !std::isfinite(grid.x_max_mm) ||
      !std::isfinite(grid.z_min_mm) || !std::isfinite(grid.z_max_mm)) {
    throw std::invalid_argument("distortion map: grid bounds must be finite");
  }
  DistortionMap map;
  map.rows = grid.rows;
  map.columns = grid.columns;
  const std::size_t count = static_cast<std::size_t>(grid.rows) * grid.columns;
  map.desired.reserve(count);
  map.perceived.reserve(count);
  map.error_mm.reserve(count);
  map.valid.reserve(count);
  for (int r = 0; r < grid.rows; ++r) {
    const double z = grid.rows == 1
                         ? grid.z_min_mm
                         : grid.z_min_mm + (grid.z_max_mm - grid.z_min_mm) * r / (grid.rows - 1);
    for (int c = 0; c < grid.columns; ++c) {
      const double x = grid.columns == 1 ? grid.x_min_mm
                                         : grid.x_min_mm + (grid.x_max_mm - grid.x_min_mm) * c /
                                                               (grid.columns - 1);
      const Eigen::Vector2d E(x, z);
      map.desired.push_back(E);
      try {
        const Eigen::Vector2d F = PerceivedPoint(actual, modelled, E);
        const bool ok = F.allFinite();
        map.perceived.push_back(ok ? F : Eigen::Vector2d::Zero());
        map.error_mm.push_back(ok ? (F - E).norm() : 0.0);
        map.valid.push_back(ok);
      } catch (const std::domain_error&) {
        map.perceived.push_back(Eigen::Vector2d::Zero());
        map.error_mm.push_back(0.0);
        map.valid.push_back(false);
      }
    }
  }
  return map;
}

DistortionMap PositionErrorMap(const DistortionGrid& grid, const EyePair& actual,
                               const Eigen::Vector2d& epsilon_mm) {
  return ComputeDistortionMap(grid, actual, ModelledEyesForPositionError(actual, epsilon_mm));
}

DistortionMap OrientationErrorMap(const DistortionGrid& grid, const EyePair& actual,
                                  double angle_rad) {
  const double separation = actual.right.x() - actual.left.x();
  return ComputeDistortionMap(
      grid, actual,
      ModelledEyesForOrientationError(actual, OrientationEpsilon(separation, angle_rad)));
}

}  // namespace colocate::calib
