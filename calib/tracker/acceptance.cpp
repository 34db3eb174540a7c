#include "calib/tracker/acceptance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "calib/solver/option_checks.hpp"
#include "calib/tracker/point_cells.hpp"

namespace colocate::calib {

namespace {

// One held-out check of `figure` (held out, or in sample when there is no held-out fit).
AcceptanceCheck HeldOutCheck(const std::string& name, double heldout, double in_sample,
                             double limit, const TrackerCalibration& calibration,
                             int holdout_every) {
  AcceptanceCheck check = CheckAtMost(name, heldout, limit);
  if (holdout_every <= 0) {
    check.value = in_sample;
    check.passed = false;
    std::ostringstream why;
    why << name << ": no held-out check (holdout_every 0; in sample " << std::fixed
        << std::setprecision(3) << in_sample
        << "): the fit's own samples say nothing of the readings between them";
    check.reason = why.str();
  } else if (!calibration.heldout_unavailable.empty()) {
    check.passed = false;
    check.reason =
        name + ": the held-out check was not possible: " + calibration.heldout_unavailable;
  } else if (calibration.heldout_after.count == 0) {
    check.passed = false;
    check.reason =
        name + ": no held-out sample lies within the correction table's regions and margin";
  }
  return check;
}

}  // namespace

bool TrackerAcceptanceLimits::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::Positive(max_position_rms_mm, "max_position_rms_mm", error) &&
         c::Positive(max_orientation_rms_rad, "max_orientation_rms_rad", error);
}

ResidualTest TestRegistrationResiduals(const Registration& registration, const NoiseModel& noise,
                                       const ResidualTestOptions& options) {
  std::string why;
  if (!noise.IsValid(&why)) throw std::invalid_argument("registration residual test: " + why);
  const std::vector<Registration::SampleResidual>& residuals = registration.sample_residuals;
  const std::size_t n = residuals.size();
  if (n < 3) {
    throw std::invalid_argument("registration residual test: " + std::to_string(n) +
                                " near-source residuals, at least 3 needed");
  }
  const NearSourceDistortion& near = registration.near_distortion;
  if (!near.IsValid(&why)) {
    throw std::invalid_argument("registration residual test: near_distortion: " + why);
  }
  // Per block (0 position, 1 rotation): the white noise's and the distortion's variance per axis.
  const double white[2] = {noise.tracker_position_mm * noise.tracker_position_mm,
                           noise.tracker_orientation_rad * noise.tracker_orientation_rad};
  const double field[2] = {near.position_mm * near.position_mm,
                           near.rotation_rad * near.rotation_rad};
  if (!(white[0] + field[0] > 0.0) || !(white[1] + field[1] > 0.0)) {
    throw std::invalid_argument(
        "registration residual test: tracker_position_mm and tracker_orientation_rad must be > 0 "
        "(they weigh the registration's residuals)");
  }
  const Eigen::MatrixXd& C = registration.stylus_parameter_covariance;
  const bool stylus = C.size() > 0;
  for (const auto& r : residuals) {
    if (stylus && (r.stylus_jacobian.cols() != C.rows() || C.rows() != C.cols())) {
      throw std::invalid_argument(
          "registration residual test: stylus_jacobian and stylus_parameter_covariance sizes "
          "differ");
    }
  }

  // Each residual component's predicted variance v = white + field + stylus share (share: the
  // trace of the block's L_i C L_i^T, over its 3 axes); chi2 the sum of the squared residuals
  // over v.
  std::vector<std::array<double, 2>> share(n, {0.0, 0.0});
  std::vector<std::array<double, 2>> v(n);
  double chi2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int b = 0; b < 2; ++b) {
      if (stylus) {
        const auto rows = residuals[i].stylus_jacobian.middleRows(3 * b, 3);
        share[i][b] = (rows * C * rows.transpose()).trace();
      }
      v[i][b] = white[b] + field[b] + share[i][b] / 3.0;
    }
    chi2 += residuals[i].position_mm * residuals[i].position_mm / v[i][0] +
            residuals[i].angle_rad * residuals[i].angle_rad / v[i][1];
  }

  // The residuals are not 6 n independent numbers: the distortion is smooth (correlated over
  // correlation_length_mm) and the stylus poses share the PHANToM table's few parameters. With
  // Z the normalised residuals' predicted covariance (white and field per axis, the kernel
  // k_ij = exp(-|p_i - p_j|^2 / 2 L^2) between readings, the stylus share L_i C L_j^T), chi2 has
  // mean tr(Z) = 6 n and variance 2 tr(Z^2), and is tested as a scaled chi-square with the
  // Satterthwaite degrees of freedom tr(Z)^2 / tr(Z^2), less the 12 the fit takes in proportion
  // (6 n - 12 for white noise alone). The cross term of field and stylus is left out (a slightly
  // stricter test).
  // The field's pairs i != j over cells of residuals (each its own up to
  // near.max_kernel_cells; point_cells.hpp): with W_c the sum of 1 / v over cell c,
  // sum_cd k_cd^2 W_c W_d less the diagonal's sum of 1 / v^2.
  const double l2 = near.correlation_length_mm * near.correlation_length_mm;
  double trace_z2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int b = 0; b < 2; ++b) {
      trace_z2 += 3.0 * (white[b] + field[b]) * (white[b] + field[b]) / (v[i][b] * v[i][b]);
    }
  }
  if (field[0] > 0.0 || field[1] > 0.0) {
    std::vector<Eigen::Vector3d> p(n);
    for (std::size_t i = 0; i < n; ++i) p[i] = residuals[i].p_transmitter_receiver_mm;
    const PointCells cells = GroupIntoCells(p, static_cast<std::size_t>(near.max_kernel_cells));
    std::vector<std::array<double, 2>> W(cells.centroid_mm.size(), {0.0, 0.0});
    std::array<double, 2> diagonal{0.0, 0.0};
    for (std::size_t i = 0; i < n; ++i) {
      for (int b = 0; b < 2; ++b) {
        W[cells.cell_of[i]][b] += 1.0 / v[i][b];
        diagonal[b] += 1.0 / (v[i][b] * v[i][b]);
      }
    }
    std::array<double, 2> pairs{0.0, 0.0};
    for (std::size_t c = 0; c < W.size(); ++c) {
      for (std::size_t d = 0; d < W.size(); ++d) {
        const double k =
            std::exp(-(cells.centroid_mm[c] - cells.centroid_mm[d]).squaredNorm() / (2.0 * l2));
        for (int b = 0; b < 2; ++b) pairs[b] += k * k * W[c][b] * W[d][b];
      }
    }
    for (int b = 0; b < 2; ++b) {
      trace_z2 += 3.0 * field[b] * field[b] * std::max(0.0, pairs[b] - diagonal[b]);
    }
  }
  if (stylus) {
    // White x stylus: 2 white tr(share) / v^2 per component; stylus x stylus: tr((C S)^2), S =
    // sum_i L_i^T V_i^-1 L_i.
    const Eigen::Index K = C.rows();
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(K, K);
    for (std::size_t i = 0; i < n; ++i) {
      for (int b = 0; b < 2; ++b) {
        const auto rows = residuals[i].stylus_jacobian.middleRows(3 * b, 3);
        trace_z2 += 2.0 * white[b] * share[i][b] / (v[i][b] * v[i][b]);
        S.noalias() += rows.transpose() * rows / v[i][b];
      }
    }
    const Eigen::MatrixXd CS = C * S;
    trace_z2 += (CS * CS).trace();
  }
  const double components = 6.0 * static_cast<double>(n);
  const double dof = components - 12.0;
  const double effective = components * components / trace_z2 * (dof / components);
  const int effective_dof = std::max(1, static_cast<int>(std::lround(effective)));
  // chi2 scaled to the effective dof keeps chi2 / dof (= chi2 / (6 n - 12)) as it is.
  return TestResiduals(chi2 / dof * effective_dof, effective_dof, options);
}

AcceptanceVerdict AcceptTrackerCalibration(const TrackerCalibration& calibration, int holdout_every,
                                           const NoiseModel& noise,
                                           const TrackerAcceptanceLimits& limits) {
  std::string why;
  if (!limits.IsValid(&why)) throw std::invalid_argument("tracker acceptance: " + why);
  AcceptanceVerdict verdict;
  verdict.checks.push_back(HeldOutCheck("heldout_position_rms_mm",
                                        calibration.heldout_after.position_rms_mm,
                                        calibration.fit_after.position_rms_mm,
                                        limits.max_position_rms_mm, calibration, holdout_every));
  const bool measured = holdout_every > 0 && calibration.heldout_unavailable.empty() &&
                        calibration.heldout_after.count > 0;
  if (measured) {  // else no held-out figure at all: the one reason says why
    verdict.checks.push_back(HeldOutCheck(
        "heldout_orientation_rms_deg", RadToDeg(calibration.heldout_after.orientation_rms_rad),
        RadToDeg(calibration.fit_after.orientation_rms_rad),
        RadToDeg(limits.max_orientation_rms_rad), calibration, holdout_every));
  }
  const std::string name = "registration_chi2_per_dof";
  if (calibration.registration.sample_residuals.size() < 3) {
    verdict.checks.push_back(
        {name, 0.0, 0.0, false, name + ": the registration has no residuals to test"});
    return verdict;
  }
  verdict.residual_test = TestRegistrationResiduals(calibration.registration, noise);
  for (auto& check : ResidualChecks(name, verdict.residual_test, /*tracker=*/true)) {
    verdict.checks.push_back(std::move(check));
  }
  return verdict;
}

}  // namespace colocate::calib
