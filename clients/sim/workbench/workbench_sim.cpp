#include "clients/sim/workbench/workbench_sim.hpp"

#include <random>
#include <stdexcept>

namespace colocate::sim {

TrackerDistortionParams WorkbenchSimOptions::WeakFarFieldDistortion() {
  TrackerDistortionParams params;
  params.far_position_mm = 5.0;
  params.far_orientation_rad = calib::DegToRad(0.5);
  return params;
}

namespace {

PhantomSimulatorOptions PhantomOptions(std::uint32_t seed) {
  PhantomSimulatorOptions options;
  options.seed = seed;
  return options;
}

// Users' eyes: a typical head receiver mount with per-user variation (mm).
SimulatedEyeUser MakeUser(const std::string& name, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SimulatedEyeUser user;
  user.name = name;
  const double half_separation = 31.0 + 2.5 * u(rng);
  const Eigen::Vector3d middle(3.0 * u(rng), -42.0 + 4.0 * u(rng), 24.0 + 4.0 * u(rng));
  user.p_head_left_eye = middle - Eigen::Vector3d(half_separation, 0.0, 0.0);
  user.p_head_right_eye = middle + Eigen::Vector3d(half_separation, 0.0, 0.0);
  return user;
}

}  // namespace

SimulatedWorkbench SimulateWorkbench(const WorkbenchSimOptions& options) {
  if (options.users.empty()) throw std::invalid_argument("workbench simulation: no users");
  SimulatedWorkbench wb{PhantomOptions(options.seed),
                        PhantomSimulator(PhantomOptions(options.seed)),
                        {},
                        {},
                        {},
                        {},
                        {},
                        {},
                        {},
                        {},
                        {},
                        {},
                        {}};
  wb.link_options.seed = options.seed;
  wb.link_options.samples = 4000;
  wb.link_options.distortion = options.distortion;
  wb.link = SimulateRawLink(wb.phantom, wb.phantom_options, wb.link_options);
  wb.truth.X_phantom_transmitter = wb.link.truth.X_phantom_transmitter;
  wb.truth.X_phantom_screen = BenchScreenPose(wb.phantom_options);
  wb.truth.distortion = options.distortion;
  wb.truth.position_noise_mm = wb.link_options.position_noise_mm;
  wb.truth.orientation_noise_rad = wb.link_options.orientation_noise_rad;

  wb.projector_options.seed = options.seed;
  wb.projector = SimulateProjectorGrid(wb.projector_options);

  RawScreenSimOptions screen_options;
  screen_options.seed = options.seed;
  wb.screen = SimulateRawScreen(wb.phantom, wb.truth, screen_options);

  // The stylus divot under the metal object, inside the region the link samples cover.
  wb.pivot_options.seed = options.seed;
  wb.pivot_options.p_phantom_pivot_mm =
      wb.truth.X_phantom_transmitter *
      (options.distortion.metal_center_mm - Eigen::Vector3d(0.0, 0.0, 215.0));
  wb.pivot = SimulateRawPivot(wb.truth, wb.pivot_options);

  std::mt19937 rng(options.seed * 2654435761u + 17u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Isometry3d X_transmitter_screen =
      wb.truth.X_phantom_transmitter.inverse() * wb.truth.X_phantom_screen;
  for (std::size_t k = 0; k < options.users.size(); ++k) {
    SimulatedEyeUser user = MakeUser(options.users[k], rng);
    RawViewSimOptions view;
    view.seed = options.seed * 100u + static_cast<std::uint32_t>(2 * k);
    view.p_head_eye_mm = user.p_head_left_eye;
    user.left = SimulateRawView(wb.phantom, wb.truth, view);
    view.seed += 1;
    view.p_head_eye_mm = user.p_head_right_eye;
    user.right = SimulateRawView(wb.phantom, wb.truth, view);
    // Each user's glove sits a little differently on the hand.
    user.glove_options.seed = options.seed * 100u + 50u + static_cast<std::uint32_t>(k);
    std::mt19937 glove_rng(user.glove_options.seed);  // apart: the other draws stay as they were
    user.glove_options.p_receiver_hotspot_mm +=
        Eigen::Vector3d(3.0 * u(glove_rng), 4.0 * u(glove_rng), 3.0 * u(glove_rng));
    user.glove = SimulateRawTouch(wb.phantom, wb.truth, user.glove_options);

    std::vector<HeldOutReading> readings;
    for (int tries = 0; static_cast<int>(readings.size()) < options.readings_per_user &&
                        tries < 20 * options.readings_per_user;
         ++tries) {
      // A tip in the workspace in front of the user, the head where users sit.
      // (The order the three draws of one Vector3d constructor are made in is the compiler's,
      // as it always was here; GCC's gives the figures the READMEs quote.)
      const HeldOutViewing& v = options.held_out;
      const Eigen::Vector3d p_screen_tip =
          v.p_screen_tip_mm +
          Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(v.tip_half_extent_mm);
      const auto psi = wb.phantom.Reach(wb.truth.X_phantom_screen * p_screen_tip,
                                        wb.truth.X_phantom_screen.linear().col(2), rng);
      if (!psi) continue;
      HeldOutReading r;
      r.psi_rad = wb.phantom.DeviceReadings(*psi);
      Eigen::Isometry3d X_screen_head = Eigen::Isometry3d::Identity();
      X_screen_head.linear() =
          (Eigen::AngleAxisd(calib::DegToRad(v.head_tilt_deg) * u(rng), Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(calib::DegToRad(v.head_tilt_deg) * u(rng), Eigen::Vector3d::UnitY()))
              .matrix();
      X_screen_head.translation() =
          v.p_screen_head_receiver_mm +
          Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(v.head_half_extent_mm);
      r.X_transmitter_head_measured =
          RawReading(wb.truth, X_transmitter_screen * X_screen_head, rng);
      r.X_screen_head = X_screen_head;
      r.p_screen_left_eye = X_screen_head * user.p_head_left_eye;
      r.p_screen_right_eye = X_screen_head * user.p_head_right_eye;
      r.p_screen_tip = p_screen_tip;
      readings.push_back(r);
    }
    if (static_cast<int>(readings.size()) < options.readings_per_user) {
      throw std::invalid_argument("workbench simulation: the arm reached only " +
                                  std::to_string(readings.size()) + " held-out tip positions");
    }
    wb.users.push_back(std::move(user));
    wb.readings.push_back(std::move(readings));
  }
  for (std::size_t a = 0; a < options.applications.size(); ++a) {
    SimulatedApplication app;
    app.name = options.applications[a];
    app.X_screen_world.linear() =
        Eigen::AngleAxisd(calib::DegToRad(30.0) * static_cast<double>(a), Eigen::Vector3d::UnitZ())
            .matrix();
    app.X_screen_world.translation() = Eigen::Vector3d(200.0 * static_cast<double>(a), 0.0, 0.0);
    RawWorldSimOptions world;
    world.seed = options.seed * 100u + 80u + static_cast<std::uint32_t>(a);
    world.X_screen_world = app.X_screen_world;
    app.touches = SimulateRawWorld(wb.phantom, wb.truth, world);
    wb.applications.push_back(std::move(app));
  }
  return wb;
}

}  // namespace colocate::sim
