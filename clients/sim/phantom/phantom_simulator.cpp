#include "clients/sim/phantom/phantom_simulator.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/base_pose.hpp"
#include "calib/phantom/forward_kinematics.hpp"

namespace colocate::sim {

// Written from the DHH convention as the paper states it, one homogeneous transform per row
// multiplied in order, and independent of calib's analytic chain.
Eigen::Isometry3d TrueFramePose(const calib::DhhParameters& table, const calib::JointAngles& psi,
                                int frame) {
  using calib::DhhEntry;
  if (frame < 0 || frame >= calib::kDhhRowCount) {
    throw std::invalid_argument("TrueFramePose: frame must be 0.." +
                                std::to_string(calib::kDhhRowCount - 1) + ", is " +
                                std::to_string(frame));
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int row = 0; row <= frame; ++row) {
    const double joint = (row >= 1 && row <= 6) ? psi[row - 1] : 0.0;
    const auto at = [&](DhhEntry entry) { return table[calib::DhhIndex(row, entry)]; };
    X = X * Eigen::AngleAxisd(at(DhhEntry::kGamma) + joint, Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(at(DhhEntry::kA), 0.0, at(DhhEntry::kD)) *
        Eigen::AngleAxisd(at(DhhEntry::kAlpha), Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(at(DhhEntry::kBeta), Eigen::Vector3d::UnitY());
  }
  return X;
}

namespace {

using calib::DegToRad;
using calib::DhhEntry;
using calib::DhhIndex;

using calib::DhhParameters;
using calib::JointAngles;

// Scene, in the PHANToM base frame P_0 (z up along joint axis 1, x towards the user).
constexpr double kLinkMm = 457.2;

// Joint limits (table convention, rad) and the largest angle between the probe and the inward
// surface normal that a person holding the probe on a grid point uses.
const double kPsiMin[6] = {DegToRad(-75),  DegToRad(-30), DegToRad(-40),
                           DegToRad(-150), DegToRad(-80), DegToRad(-150)};
const double kPsiMax[6] = {DegToRad(75),  DegToRad(100), DegToRad(82),
                           DegToRad(150), DegToRad(80),  DegToRad(150)};
const double kMaxApproachRad = DegToRad(60.0);

Eigen::Isometry3d BaseFromGrid1(const PhantomSimulatorOptions& options) {
  const double tilt = DegToRad(options.bench_tilt_deg);
  const Eigen::Vector3d n(std::sin(tilt), 0.0, std::cos(tilt));
  const Eigen::Vector3d x(0.0, 1.0, 0.0);
  const Eigen::Vector3d y = n.cross(x);
  const Eigen::Vector3d center(options.bench_center_x_mm, 0.0, options.bench_center_z_mm);
  Eigen::Isometry3d X_base_grid1 = Eigen::Isometry3d::Identity();
  X_base_grid1.linear().col(0) = x;
  X_base_grid1.linear().col(1) = y;
  X_base_grid1.linear().col(2) = n;
  X_base_grid1.translation() = center - 0.5 * (options.bench_columns - 1) * options.spacing_mm * x -
                               0.5 * (options.bench_rows - 1) * options.spacing_mm * y;
  return X_base_grid1;
}

// Writes X_grid1_base into rows 0 and 1 of `table` (row 1's d and gamma get the shifts).
void SetBase(const Eigen::Isometry3d& X_grid1_base, DhhParameters& table) {
  const calib::BaseRowDecomposition base = calib::DecomposeBasePose(X_grid1_base);
  calib::SetRow(table, 0, base.row0);
  table[DhhIndex(1, DhhEntry::kD)] += base.d_shift_mm;
  table[DhhIndex(1, DhhEntry::kGamma)] += base.gamma_shift_rad;
}

Eigen::Vector3d NominalWristInArmPlane(double psi2, double psi3) {
  // Radial and vertical wrist position of the nominal arm (shoulder at the origin).
  return {kLinkMm * (std::cos(psi2) + std::sin(psi2 + psi3)),
          kLinkMm * (-std::sin(psi2) + std::cos(psi2 + psi3)), 0.0};
}

bool WithinLimits(const JointAngles& psi) {
  for (int j = 0; j < 6; ++j) {
    if (psi[j] < kPsiMin[j] || psi[j] > kPsiMax[j]) return false;
  }
  return true;
}

Eigen::Vector3d TrueTip(const DhhParameters& table, const JointAngles& psi) {
  return TrueFramePose(table, psi, 7).translation();
}

}  // namespace

calib::PhantomModel SceneNominalModel(const PhantomSimulatorOptions& options) {
  calib::PhantomModel model;
  model.table = calib::Phantom30LNominalJointRows();
  model.table[DhhIndex(7, DhhEntry::kD)] = options.probe_length_mm;
  model.table[DhhIndex(7, DhhEntry::kA)] = options.probe_offset_mm;
  SetBase(BaseFromGrid1(options).inverse(), model.table);
  model.full_estimate = calib::PhantomFullEstimateMask();
  return model;
}

PhantomSimulator::PhantomSimulator(const PhantomSimulatorOptions& options) : options_(options) {
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> unit(0.0, 1.0);

  // Truth: the nominal rows with the device's errors and the exact scene base.
  DhhParameters truth = calib::Phantom30LNominalJointRows();
  truth[DhhIndex(7, DhhEntry::kD)] = options.probe_length_mm + options.probe_error_mm * unit(rng);
  truth[DhhIndex(7, DhhEntry::kA)] = options.probe_offset_mm + options.probe_error_mm * unit(rng);
  truth[DhhIndex(7, DhhEntry::kGamma)] = DegToRad(2.0) * unit(rng);
  for (int j = 1; j <= 6; ++j) {
    truth[DhhIndex(j, DhhEntry::kGamma)] += DegToRad(options.encoder_offset_deg) * unit(rng);
    truth[DhhIndex(j, DhhEntry::kAlpha)] += DegToRad(options.angle_error_deg) * unit(rng);
    if (j <= 5) {
      truth[DhhIndex(j, DhhEntry::kA)] += options.length_error_mm * unit(rng);
      if (j != 2) truth[DhhIndex(j, DhhEntry::kD)] += options.length_error_mm * unit(rng);
    }
  }
  truth[DhhIndex(2, DhhEntry::kBeta)] += DegToRad(options.angle_error_deg) * unit(rng);
  const Eigen::Isometry3d X_grid1_base = BaseFromGrid1(options).inverse();
  SetBase(X_grid1_base, truth);
  data_.truth = truth;

  // The model: nominal rows, the probe as designed, and the base as measured by hand.
  data_.model = calib::PhantomModel{};
  data_.model.table = calib::Phantom30LNominalJointRows();
  data_.model.table[DhhIndex(7, DhhEntry::kD)] = options.probe_length_mm;
  data_.model.table[DhhIndex(7, DhhEntry::kA)] = options.probe_offset_mm;
  Eigen::Isometry3d X_guess = X_grid1_base;
  const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
  X_guess.rotate(Eigen::AngleAxisd(DegToRad(options.base_error_deg) * unit(rng), axis));
  X_guess.translation() +=
      options.base_error_mm * Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) / std::sqrt(3.0);
  SetBase(X_guess, data_.model.table);
  data_.model.joint3 = options.joint3;
  data_.model.full_estimate = calib::PhantomFullEstimateMask();

  // Grids: grid 1 on the bench; grid 2 standing on it, facing the user.
  data_.true_grid_poses[1] = Eigen::Isometry3d::Identity();
  if (options.second_grid) {
    Eigen::Isometry3d X_grid1_grid2 = Eigen::Isometry3d::Identity();
    X_grid1_grid2.translation() = Eigen::Vector3d(
        3.5 * options.spacing_mm - 0.5 * (options.second_columns - 1) * options.spacing_mm,
        2.0 * options.spacing_mm + 80.0, 0.0);
    X_grid1_grid2.rotate(
        Eigen::AngleAxisd(DegToRad(options.second_grid_angle_deg), Eigen::Vector3d::UnitX()));
    data_.true_grid_poses[2] = X_grid1_grid2;
  }

  std::normal_distribution<double> noise_magnitude(options.noise_mean_mm, options.noise_sd_mm);
  auto add_grid = [&](int grid, int columns, int rows, double y0_mm) {
    const Eigen::Isometry3d& X_grid1_grid = data_.true_grid_poses.at(grid);
    const Eigen::Vector3d n_grid1 = X_grid1_grid.linear().col(2);
    for (int j = 0; j < rows; ++j) {
      for (int i = 0; i < columns; ++i) {
        const Eigen::Vector3d p_grid(i * options.spacing_mm, y0_mm + j * options.spacing_mm, 0.0);
        const Eigen::Vector3d direction =
            Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
        const Eigen::Vector3d p_true =
            X_grid1_grid * p_grid + std::abs(noise_magnitude(rng)) * direction;
        const auto psi = Reach(p_true, n_grid1, rng);
        if (!psi) {
          ++data_.unreachable_points;
          continue;
        }
        calib::GridSample sample;
        sample.grid = grid;
        sample.p_grid = p_grid;
        sample.psi_rad = DeviceReadings(*psi);
        data_.samples.push_back(sample);
      }
    }
  };
  add_grid(1, options.bench_columns, options.bench_rows, 0.0);
  if (options.second_grid) add_grid(2, options.second_columns, options.second_rows, 30.0);
}

JointAngles PhantomSimulator::DeviceReadings(JointAngles table_angles) const {
  // The device's absolute third encoder reads psi3 + psi2.
  if (data_.model.joint3 == calib::Joint3Convention::kAbsolute) table_angles[2] += table_angles[1];
  return table_angles;
}

std::optional<JointAngles> PhantomSimulator::Reach(const Eigen::Vector3d& p_grid1,
                                                   const Eigen::Vector3d& n_grid1,
                                                   std::mt19937& rng) const {
  const DhhParameters& truth = data_.truth;
  const Eigen::Isometry3d X_base_grid1 =
      TrueFramePose(truth, JointAngles{}, 0).inverse();  // frame 0 at psi = 0 is the base
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int attempt = 0; attempt < 100; ++attempt) {
    JointAngles psi{};
    for (int j = 3; j < 6; ++j) psi[j] = kPsiMin[j] + (kPsiMax[j] - kPsiMin[j]) * u01(rng);
    // Initial guess: the nominal arm's wrist at the target lifted along the normal by the probe.
    const Eigen::Vector3d w_base = X_base_grid1 * (p_grid1 + options_.probe_length_mm * n_grid1);
    psi[0] = std::atan2(w_base.y(), w_base.x());
    const Eigen::Vector2d w_plane(std::hypot(w_base.x(), w_base.y()), w_base.z());
    double best = std::numeric_limits<double>::infinity();
    for (double psi2 = kPsiMin[1]; psi2 <= kPsiMax[1]; psi2 += DegToRad(5)) {
      for (double psi3 = kPsiMin[2]; psi3 <= kPsiMax[2]; psi3 += DegToRad(5)) {
        const double error = (NominalWristInArmPlane(psi2, psi3).head<2>() - w_plane).norm();
        if (error < best) {
          best = error;
          psi[1] = psi2;
          psi[2] = psi3;
        }
      }
    }
    // Newton on the true table for psi_1..psi_3 (a joint reading enters like its gamma).
    bool converged = false;
    for (int iteration = 0; iteration < 50 && !converged; ++iteration) {
      const Eigen::Vector3d tip = TrueTip(truth, psi);
      const Eigen::Vector3d error = p_grid1 - tip;
      converged = error.norm() < 1e-9;
      // Joint j turns about the z axis of frame j-1 (through its origin) of the simulator's own
      // model: the tip moves by z x (tip - o).
      Eigen::Matrix3d J_arm;
      for (int j = 0; j < 3; ++j) {
        const Eigen::Isometry3d X_joint = TrueFramePose(truth, psi, j);
        J_arm.col(j) = X_joint.linear().col(2).cross(tip - X_joint.translation());
      }
      const Eigen::Vector3d step = J_arm.fullPivLu().solve(error);
      if (!step.allFinite()) break;
      for (int j = 0; j < 3; ++j) psi[j] += std::clamp(step(j), -0.2, 0.2);
    }
    if (!converged || !WithinLimits(psi)) continue;
    const Eigen::Vector3d wrist = TrueFramePose(truth, psi, 6).translation();
    const Eigen::Vector3d probe = (p_grid1 - wrist).normalized();
    if (std::acos(std::clamp(probe.dot(-n_grid1), -1.0, 1.0)) > kMaxApproachRad) continue;
    return psi;
  }
  return std::nullopt;
}

std::vector<calib::GridSample> SimulatedPhantomData::TableConventionSamples() const {
  std::vector<calib::GridSample> out = samples;
  for (auto& s : out) s.psi_rad = calib::ToTableJointAngles(s.psi_rad, model.joint3);
  return out;
}

std::vector<double> PhantomSimulator::TruthDistances(const DhhParameters& table, int count,
                                                     std::uint32_t seed) const {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> along_x(
      0.0, (options_.bench_columns - 1) * options_.spacing_mm),
      along_y(0.0, (options_.bench_rows - 1) * options_.spacing_mm), height(0.0, 250.0);
  std::vector<double> distances;
  for (int tries = 0; static_cast<int>(distances.size()) < count && tries < 50 * count; ++tries) {
    const Eigen::Vector3d p(along_x(rng), along_y(rng), height(rng));  // grid-1 frame
    const auto psi = Reach(p, Eigen::Vector3d::UnitZ(), rng);
    if (!psi) continue;
    distances.push_back((calib::TipPosition(table, *psi) - p).norm());
  }
  return distances;
}

}  // namespace colocate::sim
