#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"

// One simulated workbench and everything its calibration records, from one truth: the PHANToM
// (its true table), the tracker (transmitter placement, stylus link, distortion), the screen's
// placement, a stylus tool and the users' eyes. Every stage's readings are raw (joint readings,
// tracker reports); nothing is pre-composed with the truth or with any calibration.
namespace colocate::sim {

// Where the held-out frames put the head receiver and the PHANToM tip (truth, screen frame, the
// screen z = 0): uniform within the half extents of the centres, the head turned up to
// head_tilt_deg about x and y; a tip the arm cannot reach is drawn again.
struct HeldOutViewing {
  Eigen::Vector3d p_screen_head_receiver_mm{0.0, -150.0, 620.0};
  Eigen::Vector3d head_half_extent_mm{60.0, 60.0, 60.0};
  double head_tilt_deg = 10.0;
  Eigen::Vector3d p_screen_tip_mm{0.0, 0.0, 130.0};
  Eigen::Vector3d tip_half_extent_mm{200.0, 140.0, 100.0};
};

struct WorkbenchSimOptions {
  std::uint32_t seed = 1;
  std::vector<std::string> users = {"alice", "bob"};
  // Applications whose world frames are touched: the first at the screen's centre with its axes,
  // each next one 200 mm further right and turned 30 degrees more about the screen normal.
  std::vector<std::string> applications = {"molecule-viewer", "surgery-trainer"};
  // Held-out readings per user for the colocation error: random true tips in the workspace,
  // random true head poses.
  int readings_per_user = 1000;
  HeldOutViewing held_out;
  // The tracker's distortion. The far field is weak by default: the correction table covers only
  // where the arm carries the receiver (the interaction region), not head level, so head
  // readings pass through it uncorrected (see clients/sim/workbench/README.md).
  TrackerDistortionParams distortion = WeakFarFieldDistortion();
  static TrackerDistortionParams WeakFarFieldDistortion();
};

struct SimulatedEyeUser {
  std::string name;
  Eigen::Vector3d p_head_left_eye = Eigen::Vector3d::Zero();  // truth, head receiver frame
  Eigen::Vector3d p_head_right_eye = Eigen::Vector3d::Zero();
  std::vector<RawViewAlignment> left, right;  // the view calibration's alignments
  RawTouchSimOptions glove_options;           // includes the glove's true hotspot
  std::vector<RawTouch> glove;                // the pinch glove's touches (touch calibration)
};

struct SimulatedApplication {
  std::string name;
  Eigen::Isometry3d X_screen_world = Eigen::Isometry3d::Identity();  // truth
  RawWorldTouches touches;
};

// One held-out application frame: the raw readings and the truth they come from.
struct HeldOutReading {
  Eigen::Isometry3d X_transmitter_head_measured = Eigen::Isometry3d::Identity();
  calib::JointAngles psi_rad{};  // as the device reports them
  // Truth, screen frame.
  Eigen::Isometry3d X_screen_head = Eigen::Isometry3d::Identity();  // the head receiver
  Eigen::Vector3d p_screen_left_eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_screen_right_eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_screen_tip = Eigen::Vector3d::Zero();
};

struct SimulatedWorkbench {
  PhantomSimulatorOptions phantom_options;
  PhantomSimulator phantom;
  RawLinkSimOptions link_options;
  RawLinkSimulation link;  // includes X_phantom_transmitter and X_stylus_receiver
  RawWorkbenchTruth truth;
  std::vector<RawScreenTouch> screen;
  RawPivotSimOptions pivot_options;  // includes the tool's true tip offset
  RawPivotSimulation pivot;
  std::vector<SimulatedEyeUser> users;
  std::vector<std::vector<HeldOutReading>> readings;  // per user, in users' order
  // The projector: its true distortion (keystone and radial bend; where an image meant for a
  // screen point appears) and the linearisation grid read against the sheet.
  ProjectorGridOptions projector_options;
  ProjectorGridSimulation projector;
  std::vector<SimulatedApplication> applications;  // in options.applications' order
};

// Deterministic for a given seed. Throws std::invalid_argument when a stage cannot be simulated
// (the arm cannot reach its points) or for no users.
SimulatedWorkbench SimulateWorkbench(const WorkbenchSimOptions& options = {});

}  // namespace colocate::sim
