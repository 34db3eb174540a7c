#include "clients/sim/registration/touch_simulator.hpp"

#include <stdexcept>

#include "clients/sim/registration/noise.hpp"

namespace colocate::sim {

TouchSimulation SimulateTouches(const TouchSimulationOptions& options) {
  if (options.num_touches < 1) throw std::invalid_argument("SimulateTouches: num_touches < 1");
  MeasurementNoise noise(options.seed);
  TouchSimulation sim;
  sim.p_receiver_hotspot = options.p_receiver_hotspot;
  const ResidualDistortionField distortion(options.residual_distortion_mm, noise);
  for (int i = 0; i < options.num_touches; ++i) {
    const double h = 0.5 * options.target_spread_mm;
    // (The order of these three draws is the compiler's: unchanged, so seeds keep their data.)
    const Eigen::Vector3d target(noise.Uniform(-h, h), noise.Uniform(-h, h),
                                 noise.Uniform(300.0 - h, 300.0 + h));
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = AxisAngle(noise.Gaussian3(1.0), noise.Uniform(0.0, calib::DegToRad(60.0)));
    // The hand is where the hotspot, slightly off target, lands on the point.
    X.translation() =
        target + noise.Gaussian3(options.target_noise_mm) - X.linear() * options.p_receiver_hotspot;
    calib::HotspotTouch touch;
    touch.X_tracker_receiver =
        noise.NoisyPose(X, options.position_noise_mm, options.orientation_noise_rad);
    if (!distortion.empty()) touch.X_tracker_receiver.translation() += distortion(X.translation());
    touch.p_tracker_target = target;
    sim.touches.push_back(touch);
  }
  return sim;
}

}  // namespace colocate::sim
