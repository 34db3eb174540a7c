#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <vector>

#include "calib/phantom/grid_sample.hpp"
#include "calib/phantom/phantom_model.hpp"

namespace colocate::sim {

// Options of the simulated PHANToM 3.0L grid calibration. Defaults follow the paper: an 8 x 5
// grid at 5 inch (127 mm) on the bench surface, a second grid of 20 points nearly perpendicular
// to it, random probe orientations, and an apparatus accurate to 0.5 +- 0.5 mm.
struct PhantomSimulatorOptions {
  std::uint32_t seed = 1;
  // True table = nominal + these errors (standard deviations).
  double encoder_offset_deg = 3.0;  // gamma1..gamma6: the manual encoder reset
  double length_error_mm = 1.0;     // d and a of rows 1..5
  double angle_error_deg = 1.0;     // alpha of rows 1..6 and beta2 (z4/z5 not at a right angle)
  double probe_error_mm = 1.0;      // d7 and a7 of the probe
  // The probe as designed: length along the stylus axis (d7) and offset from it (a7), mm.
  double probe_length_mm = 90.0;
  double probe_offset_mm = 25.0;
  // How far the model file's base row (a rough hand measurement) is from the true base.
  double base_error_mm = 10.0;
  double base_error_deg = 2.0;
  // Probe placement error on a grid point: a random direction, magnitude |N(mean, sd)|.
  double noise_mean_mm = 0.5;
  double noise_sd_mm = 0.5;
  // Grids. The bench grid is bench_columns x bench_rows at spacing; the second grid (when
  // enabled) second_columns x second_rows, standing at second_grid_angle_deg to the bench.
  int bench_columns = 8;
  int bench_rows = 5;
  int second_columns = 5;
  int second_rows = 4;
  double spacing_mm = 127.0;
  bool second_grid = true;
  double second_grid_angle_deg = 88.0;
  // Tilt of the bench surface (its normal leans towards the user) against joint axis 1. At 40
  // degrees the bench grid alone gives a condition number near 200 and both grids near 130
  // (seed 1), the paper's pattern; near 0 the table's row 0 degenerates (d0 ~ d1).
  double bench_tilt_deg = 40.0;
  // Centre of the bench grid in the PHANToM base frame (x towards the user, z up), mm.
  double bench_center_x_mm = 520.0;
  double bench_center_z_mm = -380.0;
  // How the simulated device reports joint 3 (the model file says the same).
  calib::Joint3Convention joint3 = calib::Joint3Convention::kRelative;
};

// The simulated arm's own forward model: X_grid1_frame of frame `frame` (0..7; 0 the base row,
// 7 the probe tip) for joint angles psi in the table convention (psi3 relative). One homogeneous
// transform per row, Rot_z(gamma + psi) Trans_z(d) Trans_x(a) Rot_x(alpha) Rot_y(beta), as the
// paper states the DHH convention, and independent of calib's analytic chain, which is under
// test: a convention error there cannot hide in a simulated truth (issue 13).
Eigen::Isometry3d TrueFramePose(const calib::DhhParameters& table, const calib::JointAngles& psi,
                                int frame);

// A simulated data set with its truth.
struct SimulatedPhantomData {
  calib::PhantomModel model;     // what the user starts from (nominal rows, rough base)
  calib::DhhParameters truth{};  // the device's real table
  std::map<int, Eigen::Isometry3d> true_grid_poses;  // X_grid1_grid
  // Samples with joint readings as the device reports them (joint3 convention of the model).
  std::vector<calib::GridSample> samples;
  int unreachable_points = 0;  // grid points the arm could not reach

  // The samples with joint angles in the table convention (psi3 relative), as
  // CalibratePhantom takes them.
  std::vector<calib::GridSample> TableConventionSamples() const;
};

// A virtual PHANToM 3.0L hanging over a tilted workbench.
class PhantomSimulator {
 public:
  explicit PhantomSimulator(const PhantomSimulatorOptions& options);

  const SimulatedPhantomData& data() const { return data_; }

  // Joint angles (table convention) that put the true tip at p_grid1 with random wrist readings,
  // respecting joint limits and a probe pointing into the grid surface with normal n_grid1, or
  // nothing when unreachable.
  std::optional<calib::JointAngles> Reach(const Eigen::Vector3d& p_grid1,
                                          const Eigen::Vector3d& n_grid1, std::mt19937& rng) const;
  // Joint angles in the table convention as this device reports them (its joint-3 convention:
  // absolute devices report psi3 + psi2).
  calib::JointAngles DeviceReadings(calib::JointAngles table_angles) const;

  // Noise-free accuracy check: the distances between the tips that `table` predicts and the true
  // tips, over `count` random reachable configurations with the tip in the region the grids span
  // (bench area, 0..250 mm above it). Seeded, so repeatable.
  std::vector<double> TruthDistances(const calib::DhhParameters& table, int count,
                                     std::uint32_t seed) const;

 private:
  PhantomSimulatorOptions options_;
  SimulatedPhantomData data_;
};

// The simulated scene's nominal model (Table 2 joint rows, the scene's base and probe rows as
// a user would measure them by hand), without errors.
calib::PhantomModel SceneNominalModel(const PhantomSimulatorOptions& options = {});

}  // namespace colocate::sim
