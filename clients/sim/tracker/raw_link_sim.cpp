#include "clients/sim/tracker/raw_link_sim.hpp"

#include <random>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"

namespace colocate::sim {

RawLinkSimulation SimulateRawLink(const PhantomSimulator& phantom,
                                  const PhantomSimulatorOptions& phantom_options,
                                  const RawLinkSimOptions& options) {
  if (options.samples < 1) throw std::invalid_argument("raw link simulation: samples must be >= 1");
  if (options.position_noise_mm < 0.0 || options.orientation_noise_rad < 0.0) {
    throw std::invalid_argument("raw link simulation: noise must be >= 0");
  }
  RawLinkSimulation sim;
  sim.truth = MakeTrackerTruth(options.seed);
  sim.truth.X_phantom_transmitter.translation() = options.p_phantom_transmitter_mm;
  const Eigen::Isometry3d X_transmitter_phantom = sim.truth.X_phantom_transmitter.inverse();
  const TrackerDistortionField field(options.distortion);
  const calib::DhhParameters& truth = phantom.data().truth;
  std::mt19937 rng(options.sample_seed == 0 ? options.seed * 104729u + 3u : options.sample_seed);
  std::uniform_real_distribution<double> along_x(
      0.0, (phantom_options.bench_columns - 1) * phantom_options.spacing_mm),
      along_y(0.0, (phantom_options.bench_rows - 1) * phantom_options.spacing_mm),
      height(0.0, options.max_height_mm);
  for (int tries = 0;
       static_cast<int>(sim.samples.size()) < options.samples && tries < 50 * options.samples;
       ++tries) {
    const auto psi = phantom.Reach(Eigen::Vector3d(along_x(rng), along_y(rng), height(rng)),
                                   Eigen::Vector3d::UnitZ(), rng);
    if (!psi) continue;
    SimulatedRawLinkSample s;
    s.psi_rad = phantom.DeviceReadings(*psi);
    s.X_phantom_stylus_true = TrueFramePose(truth, *psi, 7);
    s.X_transmitter_receiver_true =
        X_transmitter_phantom * s.X_phantom_stylus_true * sim.truth.X_stylus_receiver;
    const Eigen::Isometry3d distorted = field.Distort(s.X_transmitter_receiver_true);
    s.X_transmitter_receiver_measured.linear() =
        calib::ExpRotation(GaussianVector(rng, options.orientation_noise_rad)) * distorted.linear();
    s.X_transmitter_receiver_measured.translation() =
        distorted.translation() + GaussianVector(rng, options.position_noise_mm);
    sim.samples.push_back(s);
  }
  if (static_cast<int>(sim.samples.size()) < options.samples) {
    throw std::invalid_argument("raw link simulation: the arm reached only " +
                                std::to_string(sim.samples.size()) + " of " +
                                std::to_string(options.samples) + " sample positions");
  }
  return sim;
}

}  // namespace colocate::sim
