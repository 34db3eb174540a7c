#pragma once

#include <Eigen/Core>
#include <vector>

// Paper section 5: how head-tracking and viewing errors distort the perceived virtual space, in
// the two-dimensional parallel case. Coordinates are (x, z) in mm: x along the projection line
// (the screen), z its normal, the screen at z = 0 and the eyes at z > 0. Equation numbers are the
// paper's; corrections of printed typos are marked "corrected" and explained in README.md.
namespace colocate::calib {

// A pair of eye positions (x, z): the actual eyes A, D or the modelled eyes B, C.
// `left` is the eye with the smaller x.
struct EyePair {
  Eigen::Vector2d left = Eigen::Vector2d::Zero();
  Eigen::Vector2d right = Eigen::Vector2d::Zero();
};

// Actual eyes for the parallel case: midpoint (mid_x, height), separation e along x.
EyePair ParallelEyes(double mid_x_mm, double height_mm, double separation_mm);

// x where the ray from `eye` through `point` meets the screen z = 0: equations (4) and (5),
// G_x = (E_x - B_x) B_z / (B_z - E_z) + B_x. Throws std::domain_error when point and eye are at
// the same height (the ray never meets the screen).
double ScreenIntersectionX(const Eigen::Vector2d& eye, const Eigen::Vector2d& point);

// The perceived point F: the modelled eyes B, C draw the desired point E at G_x and H_x on the
// screen, the actual eyes A, D see those images, and F is where their rays cross: equations (2)
// and (3) (general A_z, D_z). Throws std::domain_error when the rays are parallel (F at
// infinity) or a projection is undefined.
Eigen::Vector2d PerceivedPoint(const EyePair& actual, const EyePair& modelled,
                               const Eigen::Vector2d& desired);

// Position error, (6) and (7): B = A + eps, C = D + eps.
EyePair ModelledEyesForPositionError(const EyePair& actual, const Eigen::Vector2d& epsilon_mm);
// F - E for a head position error with A_z = D_z: -(E_z / (A_z + eps_z)) eps, whose length is
// equation (8). Exact, not an approximation.
Eigen::Vector2d PositionErrorDisplacement(const Eigen::Vector2d& desired, double eye_height_mm,
                                          const Eigen::Vector2d& epsilon_mm);
// Equation (8): |F - E| = |E_z| / |A_z + eps_z| * |eps|.
double PositionError(const Eigen::Vector2d& desired, double eye_height_mm,
                     const Eigen::Vector2d& epsilon_mm);
// Equation (11): lambda / kappa * |eps|.
double PositionErrorBound(double lambda, double kappa, const Eigen::Vector2d& epsilon_mm);
// Whether (9) |E_z| <= lambda |A_z| and (10, corrected) |A_z| - |eps_z| >= kappa |A_z| hold, the
// conditions under which (11) bounds (8). The paper prints (10) with <=, which does not imply
// the bound.
bool PositionErrorBoundApplies(const Eigen::Vector2d& desired, double eye_height_mm,
                               const Eigen::Vector2d& epsilon_mm, double lambda, double kappa);

// Orientation error about the eye midpoint, (12)-(15): B = (A_x, A_z - eps), C = (D_x, D_z + eps).
// eps is the eyes' displacement normal to the screen in mm.
EyePair ModelledEyesForOrientationError(const EyePair& actual, double epsilon_mm);
// eps of (12)-(15) for a head rotation error of `angle_rad` (left eye toward the screen for a
// positive angle): eps = (e/2) sin(angle).
double OrientationEpsilon(double separation_mm, double angle_rad);
// Equation (16), corrected to use |I_x - E_x|: |E_z|/|A_z| * |I_x - E_x| / (e/2) * |eps|. It is
// the first-order (in eps) displacement of F along z; see OrientationErrorFirstOrder for both
// components.
double OrientationErrorApprox(const EyePair& actual, const Eigen::Vector2d& desired,
                              double epsilon_mm);
// First-order F - E for (12)-(15) with A_z = D_z = a, u = (E_x - I_x)/(e/2):
//   dF_z = (E_z / a) u eps                      (the signed form of (16))
//   dF_x = (E_z / a) (e/2) (1 - u^2) / (a - E_z) eps
// dF_x is what (16) leaves out; it is small by (e/2)/(a - E_z) relative to the eps scale.
Eigen::Vector2d OrientationErrorFirstOrder(const EyePair& actual, const Eigen::Vector2d& desired,
                                           double epsilon_mm);
// Equation (17), corrected like (16): |E_z|/|A_z| * |I_x - E_x| / (e/2) <= mu. The region is
// bounded by the hyperbolas |E_z| |I_x - E_x| = mu |A_z| e/2: a four-pointed "diamond" centred
// where the eyes' bisector meets the screen (I_x, 0).
bool InOrientationErrorRegion(const EyePair& actual, const Eigen::Vector2d& desired, double mu);

// A regular grid of desired points E: columns along x, rows along z.
struct DistortionGrid {
  double x_min_mm = -250.0, x_max_mm = 250.0;
  double z_min_mm = -250.0, z_max_mm = 250.0;
  int columns = 11;
  int rows = 11;
};

// The data of Figures 5 and 6: the true grid (thin) and its perceived counterpart (thick).
// Invariant: every vector has rows * columns entries, index row * columns + column.
struct DistortionMap {
  int rows = 0;
  int columns = 0;
  std::vector<Eigen::Vector2d> desired;    // E
  std::vector<Eigen::Vector2d> perceived;  // F (zero where !valid)
  std::vector<double> error_mm;            // |F - E| (0 where !valid)
  std::vector<bool> valid;                 // false where F is at infinity or undefined
};

// F for every grid point. Throws std::invalid_argument for an empty grid or non-finite bounds.
DistortionMap ComputeDistortionMap(const DistortionGrid& grid, const EyePair& actual,
                                   const EyePair& modelled);
// Figure 5: head position error eps (mm).
DistortionMap PositionErrorMap(const DistortionGrid& grid, const EyePair& actual,
                               const Eigen::Vector2d& epsilon_mm);
// Figure 6: head orientation error of angle_rad (+10 deg in the paper), by (12)-(15).
DistortionMap OrientationErrorMap(const DistortionGrid& grid, const EyePair& actual,
                                  double angle_rad);

}  // namespace colocate::calib
