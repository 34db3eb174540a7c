#include "clients/sim/workbench/raw_stage_sim.hpp"

#include <random>
#include <stdexcept>
#include <string>

namespace colocate::sim {

Eigen::Isometry3d BenchScreenPose(const PhantomSimulatorOptions& phantom_options, double yaw_rad) {
  Eigen::Isometry3d X_phantom_screen = Eigen::Isometry3d::Identity();
  X_phantom_screen.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  X_phantom_screen.translation() =
      Eigen::Vector3d((phantom_options.bench_columns - 1) * phantom_options.spacing_mm / 2.0,
                      (phantom_options.bench_rows - 1) * phantom_options.spacing_mm / 2.0, 0.0);
  return X_phantom_screen;
}

Eigen::Isometry3d RawReading(const RawWorkbenchTruth& truth,
                             const Eigen::Isometry3d& X_transmitter_receiver, std::mt19937& rng) {
  const Eigen::Isometry3d distorted =
      TrackerDistortionField(truth.distortion).Distort(X_transmitter_receiver);
  Eigen::Isometry3d measured = Eigen::Isometry3d::Identity();
  measured.linear() =
      calib::ExpRotation(GaussianVector(rng, truth.orientation_noise_rad)) * distorted.linear();
  measured.translation() = distorted.translation() + GaussianVector(rng, truth.position_noise_mm);
  return measured;
}

namespace {

double GridCoordinate(int index, int count, double extent) {
  return count == 1 ? 0.0 : -extent / 2.0 + extent * index / (count - 1);
}

}  // namespace

std::vector<RawScreenTouch> SimulateRawScreen(const PhantomSimulator& phantom,
                                              const RawWorkbenchTruth& truth,
                                              const RawScreenSimOptions& options) {
  if (options.markers_x < 1 || options.markers_y < 1) {
    throw std::invalid_argument("raw screen simulation: markers must be >= 1");
  }
  std::mt19937 rng(options.seed * 3571u + 7u);
  std::vector<RawScreenTouch> out;
  for (int iy = 0; iy < options.markers_y; ++iy) {
    for (int ix = 0; ix < options.markers_x; ++ix) {
      RawScreenTouch t;
      t.p_screen_mm =
          Eigen::Vector2d(GridCoordinate(ix, options.markers_x, options.marker_area_width_mm),
                          GridCoordinate(iy, options.markers_y, options.marker_area_height_mm));
      const Eigen::Vector3d p_screen_tip =
          Eigen::Vector3d(t.p_screen_mm.x(), t.p_screen_mm.y(), 0) +
          GaussianVector(rng, options.touch_noise_mm);
      const auto psi = phantom.Reach(truth.X_phantom_screen * p_screen_tip,
                                     truth.X_phantom_screen.linear().col(2), rng);
      if (!psi) {
        throw std::invalid_argument("raw screen simulation: the arm cannot reach the marker at (" +
                                    std::to_string(t.p_screen_mm.x()) + ", " +
                                    std::to_string(t.p_screen_mm.y()) + ") mm");
      }
      t.psi_rad = phantom.DeviceReadings(*psi);
      out.push_back(t);
    }
  }
  return out;
}

RawPivotSimulation SimulateRawPivot(const RawWorkbenchTruth& truth,
                                    const RawPivotSimOptions& options) {
  if (options.poses < 1) throw std::invalid_argument("raw pivot simulation: poses must be >= 1");
  std::mt19937 rng(options.seed * 7919u + 11u);
  std::uniform_real_distribution<double> heading(-3.14159265358979323846, 3.14159265358979323846),
      tilt(0.0, options.max_tilt_rad), spin(-3.14159265358979323846, 3.14159265358979323846);
  const Eigen::Isometry3d X_transmitter_phantom = truth.X_phantom_transmitter.inverse();
  RawPivotSimulation sim;
  for (int i = 0; i < options.poses; ++i) {
    // The receiver above the divot: its z axis points away from the tip, tilted and turned.
    const Eigen::Matrix3d R_phantom_receiver =
        (Eigen::AngleAxisd(heading(rng), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(spin(rng), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitX()))
            .matrix();
    Eigen::Isometry3d X_phantom_receiver = Eigen::Isometry3d::Identity();
    X_phantom_receiver.linear() = R_phantom_receiver;
    X_phantom_receiver.translation() =
        options.p_phantom_pivot_mm - R_phantom_receiver * options.p_receiver_tip_mm;
    const Eigen::Isometry3d X_transmitter_receiver = X_transmitter_phantom * X_phantom_receiver;
    sim.X_transmitter_receiver_true.push_back(X_transmitter_receiver);
    sim.X_transmitter_receiver_measured.push_back(RawReading(truth, X_transmitter_receiver, rng));
  }
  return sim;
}

std::vector<RawViewAlignment> SimulateRawView(const PhantomSimulator& phantom,
                                              const RawWorkbenchTruth& truth,
                                              const RawViewSimOptions& options) {
  if (options.alignments < 1 || options.markers_x < 1 || options.markers_y < 1) {
    throw std::invalid_argument("raw view simulation: alignments and markers must be >= 1");
  }
  std::mt19937 rng(options.seed * 6151u + 5u);
  std::uniform_real_distribution<double> u(-1.0, 1.0),
      fraction(options.min_tip_fraction, options.max_tip_fraction);
  std::uniform_int_distribution<int> marker_x(0, options.markers_x - 1),
      marker_y(0, options.markers_y - 1);
  const Eigen::Isometry3d X_transmitter_screen =
      truth.X_phantom_transmitter.inverse() * truth.X_phantom_screen;
  std::vector<RawViewAlignment> out;
  for (int tries = 0;
       static_cast<int>(out.size()) < options.alignments && tries < 100 * options.alignments;
       ++tries) {
    RawViewAlignment a;
    a.p_screen_marker_mm = Eigen::Vector2d(
        GridCoordinate(marker_x(rng), options.markers_x, options.marker_area_width_mm),
        GridCoordinate(marker_y(rng), options.markers_y, options.marker_area_height_mm));
    if (!options.marker_sequence.empty()) {
      a.p_screen_marker_mm = options.marker_sequence[out.size() % options.marker_sequence.size()];
    }
    const double jitter = options.head_rotation_jitter_rad;
    a.X_screen_head_true.linear() = (Eigen::AngleAxisd(jitter * u(rng), Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(jitter * u(rng), Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(jitter * u(rng), Eigen::Vector3d::UnitZ()))
                                        .matrix();
    a.X_screen_head_true.translation() =
        options.p_screen_head_mm +
        options.head_position_jitter_mm * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d p_screen_eye = a.X_screen_head_true * options.p_head_eye_mm;
    const Eigen::Vector3d p_screen_marker(a.p_screen_marker_mm.x(), a.p_screen_marker_mm.y(), 0.0);
    a.p_screen_tip_true = p_screen_marker + fraction(rng) * (p_screen_eye - p_screen_marker) +
                          GaussianVector(rng, options.alignment_noise_mm);
    // The probe points down at the screen (its tip, not its shaft, is what is aligned).
    const auto psi = phantom.Reach(truth.X_phantom_screen * a.p_screen_tip_true,
                                   truth.X_phantom_screen.linear().col(2), rng);
    if (!psi) continue;
    a.psi_rad = phantom.DeviceReadings(*psi);
    a.X_transmitter_head_measured =
        RawReading(truth, X_transmitter_screen * a.X_screen_head_true, rng);
    out.push_back(a);
  }
  if (static_cast<int>(out.size()) < options.alignments) {
    throw std::invalid_argument("raw view simulation: the arm reached only " +
                                std::to_string(out.size()) + " of " +
                                std::to_string(options.alignments) + " lines of sight");
  }
  return out;
}

std::vector<RawTouch> SimulateRawTouch(const PhantomSimulator& phantom,
                                       const RawWorkbenchTruth& truth,
                                       const RawTouchSimOptions& options) {
  if (options.touches < 1)
    throw std::invalid_argument("raw touch simulation: touches must be >= 1");
  std::mt19937 rng(options.seed * 4253u + 19u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Isometry3d X_transmitter_phantom = truth.X_phantom_transmitter.inverse();
  std::vector<RawTouch> out;
  for (int tries = 0;
       static_cast<int>(out.size()) < options.touches && tries < 100 * options.touches; ++tries) {
    RawTouch t;
    t.p_screen_point_true = Eigen::Vector3d(150.0 * u(rng), 100.0 * u(rng), 100.0 + 50.0 * u(rng));
    const Eigen::Vector3d p_phantom_tip = truth.X_phantom_screen * t.p_screen_point_true;
    const auto psi = phantom.Reach(p_phantom_tip, truth.X_phantom_screen.linear().col(2), rng);
    if (!psi) continue;
    t.psi_rad = phantom.DeviceReadings(*psi);
    // The hand over the screen (receiver z up, the palm toward the screen), turned; the hotspot
    // on the tip within the touch noise.
    const double a = options.max_rotation_rad;
    Eigen::Isometry3d X_phantom_receiver = Eigen::Isometry3d::Identity();
    X_phantom_receiver.linear() = truth.X_phantom_screen.linear() *
                                  (Eigen::AngleAxisd(a * u(rng), Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(a * u(rng), Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(3.0 * a * u(rng), Eigen::Vector3d::UnitZ()))
                                      .matrix();
    const Eigen::Vector3d p_phantom_hotspot =
        p_phantom_tip + GaussianVector(rng, options.touch_noise_mm);
    X_phantom_receiver.translation() =
        p_phantom_hotspot - X_phantom_receiver.linear() * options.p_receiver_hotspot_mm;
    t.X_transmitter_receiver_measured =
        RawReading(truth, X_transmitter_phantom * X_phantom_receiver, rng);
    out.push_back(t);
  }
  if (static_cast<int>(out.size()) < options.touches) {
    throw std::invalid_argument("raw touch simulation: the arm reached only " +
                                std::to_string(out.size()) + " of " +
                                std::to_string(options.touches) + " touch points");
  }
  return out;
}

RawWorldTouches SimulateRawWorld(const PhantomSimulator& phantom, const RawWorkbenchTruth& truth,
                                 const RawWorldSimOptions& options) {
  std::mt19937 rng(options.seed * 5003u + 23u);
  auto touch = [&](const Eigen::Vector3d& p_world, const char* which) {
    const Eigen::Vector3d p_screen =
        options.X_screen_world * p_world + GaussianVector(rng, options.touch_noise_mm);
    const auto psi = phantom.Reach(truth.X_phantom_screen * p_screen,
                                   truth.X_phantom_screen.linear().col(2), rng);
    if (!psi) {
      throw std::invalid_argument(std::string("raw world simulation: the arm cannot reach the ") +
                                  which + " point");
    }
    return phantom.DeviceReadings(*psi);
  };
  RawWorldTouches out;
  out.psi_origin_rad = touch(Eigen::Vector3d::Zero(), "origin");
  out.psi_x_rad = touch(Eigen::Vector3d(options.axis_length_mm, 0.0, 0.0), "x axis");
  out.psi_y_rad = touch(Eigen::Vector3d(0.0, options.axis_length_mm, 0.0), "y axis");
  return out;
}

}  // namespace colocate::sim
