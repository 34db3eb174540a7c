#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/geometry/error_metrics.hpp"
#include "calib/tracker/hand_eye.hpp"
#include "calib/tracker/link_sample.hpp"

namespace colocate::calib {

// The tracker's error at the near-source samples that no residual shows: the distortion left
// near the source, smooth, so shared by nearby samples, whose rigid part the two poses absorb
// (a bias, not noise). Modelled as a zero-mean field with per-axis RMS position_mm and
// rotation_rad (of the reported pose's position and left rotation perturbation), correlated
// between samples as exp(-d^2 / (2 correlation_length_mm^2)), d the distance between their
// reported positions. Its effect on the estimate is added to the covariance by the sandwich
// H^-1 J^T S C S J H^-1 (J the weighted Jacobian of the residuals, S the residual weights, C the
// field's covariance over the samples). Zero (the default) declares none. Invariant: all three
// finite, the sizes >= 0, the length > 0, max_kernel_cells >= 100.
struct NearSourceDistortion {
  double position_mm = 0.0;
  double rotation_rad = 0.0;
  // Default 150 mm: about the near-source shell's radius (100-280 mm), over which a field
  // growing as r^4 and a metal object's bump change by their own size.
  double correlation_length_mm = 150.0;
  // The correlation's sums over pairs of samples (the covariance's sandwich and the residual
  // test's effective dof) cost n^2 (2,000 samples are 4 M pairs, about 0.1 s; 200,000 would take
  // 10,000 times that): exact up to this many near-source samples, beyond it taken over at most
  // this many cells of samples, the kernel at their centroids (point_cells.hpp). Default 2,000; at
  // least 100.
  int max_kernel_cells = 2000;
  bool Declared() const { return position_mm > 0.0 || rotation_rad > 0.0; }
  // False with *error naming the field.
  bool IsValid(std::string* error) const;
};

// Options of RegisterTracker.
struct RegistrationOptions {
  // Samples whose reported receiver position lies within this distance of the transmitter are
  // "near-source": there the distortion is negligible and they alone determine the
  // registration. Default 300 mm (a Fastrak's error grows roughly with the fourth power of the
  // distance and is well under a millimetre at 300 mm in ordinary rooms).
  double near_radius_mm = 300.0;
  // Fewer near-source samples than this is an error. Default 20 (12 unknowns, 6 residuals per
  // sample, and enough spread of orientations).
  int min_near_samples = 20;
  // Residual weights: the expected noise of one reading, the standard deviation per axis of the
  // position and of the rotation vector (each residual component is divided by it). Defaults
  // 0.8 mm and 0.15 degree (the Fastrak's specification). The server and `colocate tracker
  // calibrate` set them from the declared NoiseModel (tracker_position_mm,
  // tracker_orientation_rad), which the registration's residual test is against.
  double position_sigma_mm = 0.8;
  double orientation_sigma_rad = 0.15 * 3.14159265358979323846 / 180.0;
  HandEyeOptions closed_form;
  int max_iterations = 100;
  // The near-source distortion declared for the uncertainty (NearSourceDistortion). Default
  // none here; CalibrateTracker declares its table's correction at the near-source samples
  // unless one is given (TrackerCalibrationOptions::near_distortion_from_table).
  NearSourceDistortion near_distortion;

  // False with *error naming the field for a radius, sigma or spread out of range, fewer than
  // 2 near samples or pairs, or fewer than 1 iteration.
  bool IsValid(std::string* error) const;
};

// Statistics of pose residuals (or errors) over a set of samples.
struct PoseErrorStats {
  std::size_t count = 0;
  double position_rms_mm = 0.0;
  double position_max_mm = 0.0;
  double orientation_rms_rad = 0.0;
  double orientation_max_rad = 0.0;
  // Accumulates one position error (mm) and one rotation angle (rad).
  void Add(double position_error_mm, double angle_rad);
  // Turns the accumulated squares into RMS values; call once after the last Add.
  void Finish();
  std::string ToString() const;  // "n=.. position rms .. max .. mm, orientation rms .. max .. deg"

 private:
  ErrorAccumulator position_, angle_;
};

// The registration of the tracker with the PHANToM and the rigid link, with uncertainties.
// Standard deviations are of the perturbation X = (exp(dr) * R_estimated, t_estimated + dt): small
// rotations (rad) about the parent frame's axes and absolute translations (mm) in the parent
// frame, ordered (rx, ry, rz, tx, ty, tz) -- the solver's own parameterisation. They come from
// ceres::Covariance scaled by the a-posteriori variance factor (weighted residual sum of squares /
// (residuals - 12)), plus the declared near-source distortion's (DeclareNearSourceDistortion)
// and the stylus poses' own (DeclareStylusPoseUncertainty).
struct Registration {
  Eigen::Isometry3d X_phantom_transmitter = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_stylus_receiver = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 1> std_dev_phantom_transmitter = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> std_dev_stylus_receiver = Eigen::Matrix<double, 6, 1>::Zero();
  // The whole covariance of both perturbations, (phantom_transmitter, stylus_receiver), each
  // ordered as the standard deviations (whose squares are its diagonal): the white-noise part
  // (variance_factor * H^-1) plus the declared near-source distortion's plus the stylus poses'.
  Eigen::Matrix<double, 12, 12> covariance = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 12, 12> covariance_white = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 12, 12> covariance_near_distortion = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 12, 12> covariance_stylus_pose = Eigen::Matrix<double, 12, 12>::Zero();
  double variance_factor = 1.0;  // weighted residual sum of squares / (6 N - 12)
  // The near-source distortion included in the covariance (none when not Declared()), and
  // where its figures came from ("given", or what CalibrateTracker measured them from).
  NearSourceDistortion near_distortion;
  std::string near_distortion_source;
  // The edge of the cells of samples the field's pair sums were taken over (point_cells.hpp):
  // 0 when exact (at most max_kernel_cells near-source samples). Measured on 3,000 near-source
  // samples against the exact sums: with cells up to 0.9 correlation lengths wide the field's
  // standard deviations within 8% and the covariance's within 2%; 2.2 lengths wide, 10.3% and
  // 6.5% (in either direction: a cell's samples add before the kernel). Wider than one length
  // ToString says the field's share is approximate.
  double near_distortion_cell_mm = 0.0;
  HandEyeResult initial;  // the closed-form guess the solver started from
  double near_radius_mm = 0.0;
  std::vector<std::size_t> near_indices;  // indices of the near-source samples used
  PoseErrorStats residuals;               // over the near-source samples, after the fit
  // Per near-source sample after the fit: |p_predicted - p_measured| and the rotation angle
  // between predicted and measured orientation, in near_indices order.
  struct SampleResidual {
    std::size_t sample_index = 0;  // into the samples given to RegisterTracker
    double position_mm = 0.0;
    double angle_rad = 0.0;
    Eigen::Vector3d p_transmitter_receiver_mm = Eigen::Vector3d::Zero();  // the reading's
    // How the declared stylus pose uncertainty's parameters (DeclareStylusPoseUncertainty) move
    // this residual after the fit (position mm, rotation rad, per unit of each parameter; the
    // registration takes up what the poses share); empty when none is declared. With
    // stylus_parameter_covariance it is the residual's share of the calibrated PHANToM's error,
    // which the residual test adds to the tracker's noise.
    Eigen::Matrix<double, 6, Eigen::Dynamic> stylus_jacobian;
  };
  std::vector<SampleResidual> sample_residuals;
  // The declared stylus pose uncertainty's parameter covariance (empty when none).
  Eigen::MatrixXd stylus_parameter_covariance;
  PoseErrorStats initial_residuals;  // same, at the closed-form guess
  int iterations = 0;
  std::string solver_report;  // ceres::Solver::Summary::BriefReport()
  std::string ToString() const;
};

// The receiver pose in the transmitter frame that the rigid link implies for a stylus pose:
// X_transmitter_receiver = X_phantom_transmitter^-1 * X_phantom_stylus * X_stylus_receiver.
Eigen::Isometry3d ReceiverPoseFromStylus(const Eigen::Isometry3d& X_phantom_transmitter,
                                         const Eigen::Isometry3d& X_stylus_receiver,
                                         const Eigen::Isometry3d& X_phantom_stylus);

// Registers the tracker: selects the near-source samples, solves the closed form
// (SolveLinkClosedForm) and refines both poses by weighted nonlinear least squares (Ceres,
// Levenberg-Marquardt) over the position and rotation residuals between the reported and the
// link-implied receiver poses. Throws std::invalid_argument naming the problem for invalid
// samples, too few near-source samples, or a degenerate link motion.
Registration RegisterTracker(const std::vector<LinkSample>& samples,
                             const RegistrationOptions& options = {});

// Sets *reg's covariance (and standard deviations) to its white-noise part plus what
// `distortion` does to the estimate through the near-source samples (reg->near_indices into
// `samples`, the samples RegisterTracker was given), and records it with `source`. The estimate
// is unchanged. Throws std::invalid_argument for an invalid distortion.
void DeclareNearSourceDistortion(const std::vector<LinkSample>& samples,
                                 const RegistrationOptions& options,
                                 const NearSourceDistortion& distortion, const std::string& source,
                                 Registration* reg);

// The stylus poses' own error, shared by every sample: they come from a calibrated model (the
// PHANToM's table, chained) whose K estimated parameters p have covariance
// `parameter_covariance` (K x K). `jacobians[n]` (6 x K) is the change of the n-th near-source
// sample's stylus pose (reg->near_indices order) per unit change of p, as a rotation vector
// about the phantom frame's axes (X = (exp(dr) R, t + dt)) then dt (mm): StylusPoseJacobian.
// The variance factor sees only what of that error varies from pose to pose; what the poses
// share moves the registration unseen, and this declares it.
struct StylusPoseUncertainty {
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> jacobians;
  Eigen::MatrixXd parameter_covariance;
};

// Sets reg->covariance_stylus_pose to what `stylus` does to the estimate (the estimate moves by
// -H^-1 sum_i J_i^T (d r_i / d s_i) S_i dp, H = J^T J of the weighted residuals) and the
// covariance (and standard deviations) to the sum of the three parts. The estimate is unchanged.
// X_stylus_receiver's part is against the stylus frame of the table the poses came from (the
// frame it is composed with), which moves with dp by the poses' mean body twist: a tip-only
// PHANToM calibration leaves that frame turned degrees from the device's (3.9 degrees RMS over
// 50 chained workbenches), a turn the receiver's pose in it absorbs and no use of the link sees.
// Slightly conservative: the part of the table's error that varies from pose to pose is in the
// variance factor too (NEES/6 0.79 for X_phantom_transmitter and 0.74 for X_stylus_receiver in
// that frame, over 50 chained workbenches).
// Throws std::invalid_argument naming the field for a Jacobian count other than the near-source
// samples', sizes that do not match the covariance, or non-finite values.
void DeclareStylusPoseUncertainty(const std::vector<LinkSample>& samples,
                                  const RegistrationOptions& options,
                                  const StylusPoseUncertainty& stylus, Registration* reg);

}  // namespace colocate::calib
