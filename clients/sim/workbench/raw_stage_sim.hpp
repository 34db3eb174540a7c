#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/forward_kinematics.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

// The hotspot and view stages as a workbench produces them: tracker readings as the tracker
// reports them (distorted, noisy, transmitter frame) and the PHANToM's joint readings; nothing is
// pre-composed into one frame. The truth comes from the simulated devices' true parameters (the
// PHANToM's true table via PhantomSimulator::Reach and sim::TrueFramePose, the simulator's own
// forward model; the tracker's distortion field), never from the calibration under test.
namespace colocate::sim {

// One consistent workbench the stages share: the devices' true placement.
struct RawWorkbenchTruth {
  Eigen::Isometry3d X_phantom_transmitter = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_phantom_screen = Eigen::Isometry3d::Identity();
  TrackerDistortionParams distortion;
  // Fastrak noise: RMS of the 3D position error and of the rotation angle.
  double position_noise_mm = 0.8;
  double orientation_noise_rad = calib::DegToRad(0.15);
};

// The screen of the simulated bench: centred on the bench grid (grid-1 frame, the PHANToM
// frame), its surface the grid plane, x along the grid's columns, turned by yaw_rad about z.
Eigen::Isometry3d BenchScreenPose(const PhantomSimulatorOptions& phantom_options,
                                  double yaw_rad = calib::DegToRad(1.5));

// A raw reading of a receiver truly at X_transmitter_receiver: distorted, then noise.
Eigen::Isometry3d RawReading(const RawWorkbenchTruth& truth,
                             const Eigen::Isometry3d& X_transmitter_receiver, std::mt19937& rng);

// Screen registration: the PHANToM's probe tip touches markers_x by markers_y markers over the
// marker area (screen frame, centred), within touch_noise_mm (RMS, 3D) of each.
struct RawScreenSimOptions {
  std::uint32_t seed = 1;
  double marker_area_width_mm = 600.0;
  double marker_area_height_mm = 400.0;
  int markers_x = 4;
  int markers_y = 3;
  double touch_noise_mm = 0.5;
};
struct RawScreenTouch {
  Eigen::Vector2d p_screen_mm = Eigen::Vector2d::Zero();
  calib::JointAngles psi_rad{};  // as the device reports them
};
// Throws std::invalid_argument when the arm cannot reach a marker.
std::vector<RawScreenTouch> SimulateRawScreen(const PhantomSimulator& phantom,
                                              const RawWorkbenchTruth& truth,
                                              const RawScreenSimOptions& options = {});

// Pivot calibration of a tool receiver: the tool tip rests in a divot at p_phantom_pivot_mm while
// the tool turns about it (up to max_tilt_rad from the vertical, any heading).
struct RawPivotSimOptions {
  std::uint32_t seed = 1;
  int poses = 40;
  Eigen::Vector3d p_receiver_tip_mm = Eigen::Vector3d(1.5, -2.0, 148.0);
  Eigen::Vector3d p_phantom_pivot_mm = Eigen::Vector3d(444.5, 254.0, 60.0);
  double max_tilt_rad = calib::DegToRad(35.0);
};
struct RawPivotSimulation {
  std::vector<Eigen::Isometry3d> X_transmitter_receiver_measured;
  std::vector<Eigen::Isometry3d> X_transmitter_receiver_true;
};
RawPivotSimulation SimulateRawPivot(const RawWorkbenchTruth& truth,
                                    const RawPivotSimOptions& options = {});

// View calibration of one eye: the user holds the PHANToM's probe tip on the line of sight from
// the eye through a physical marker on the screen (markers_x by markers_y over the marker area,
// screen frame) while the head receiver is read. alignment_noise_mm is how far (RMS, 3D) the
// tip is from that line.
struct RawViewSimOptions {
  std::uint32_t seed = 1;
  int alignments = 12;
  Eigen::Vector3d p_head_eye_mm = Eigen::Vector3d(-31.6, -42.0, 24.0);
  double marker_area_width_mm = 400.0;
  double marker_area_height_mm = 300.0;
  int markers_x = 3;
  int markers_y = 3;
  // When not empty: alignment i is made on marker_sequence[i % size] (screen frame, mm), as a
  // guided procedure names them, instead of a random grid marker. Default empty.
  std::vector<Eigen::Vector2d> marker_sequence;
  Eigen::Vector3d p_screen_head_mm = Eigen::Vector3d(0.0, -150.0, 620.0);
  double head_position_jitter_mm = 60.0;                    // uniform +- per axis
  double head_rotation_jitter_rad = calib::DegToRad(10.0);  // uniform +- about each axis
  // The tip is held this fraction of the way from the marker to the eye (the arm reaches about
  // 300 mm above the bench).
  double min_tip_fraction = 0.2;
  double max_tip_fraction = 0.45;
  double alignment_noise_mm = 0.5;
};
struct RawViewAlignment {
  Eigen::Isometry3d X_transmitter_head_measured = Eigen::Isometry3d::Identity();
  Eigen::Vector2d p_screen_marker_mm = Eigen::Vector2d::Zero();
  calib::JointAngles psi_rad{};  // as the device reports them (the model's joint3 convention)
  // Truth.
  Eigen::Isometry3d X_screen_head_true = Eigen::Isometry3d::Identity();
  Eigen::Vector3d p_screen_tip_true = Eigen::Vector3d::Zero();
};
// Throws std::invalid_argument for no alignments or markers, or when the arm cannot reach
// enough of the lines of sight.
std::vector<RawViewAlignment> SimulateRawView(const PhantomSimulator& phantom,
                                              const RawWorkbenchTruth& truth,
                                              const RawViewSimOptions& options = {});

// Touch calibration of a hand-worn receiver (the pinch glove, paper 4.4): the user touches the
// PHANToM's probe tip with the glove's hotspot at `touches` places above the screen, the hand
// turned differently each time; each touch is the probe's joint readings and the glove
// receiver's raw reading. touch_noise_mm (RMS, 3D) is how far the hotspot is from the tip.
struct RawTouchSimOptions {
  std::uint32_t seed = 1;
  int touches = 12;
  Eigen::Vector3d p_receiver_hotspot_mm = Eigen::Vector3d(4.0, -62.0, -18.0);
  double max_rotation_rad = calib::DegToRad(40.0);  // the hand's turn about each axis, +-
  double touch_noise_mm = 0.5;
};
struct RawTouch {
  Eigen::Isometry3d X_transmitter_receiver_measured = Eigen::Isometry3d::Identity();
  calib::JointAngles psi_rad{};                                   // as the device reports them
  Eigen::Vector3d p_screen_point_true = Eigen::Vector3d::Zero();  // the probe tip (truth)
};
// Throws std::invalid_argument for no touches or when the arm cannot reach enough points.
std::vector<RawTouch> SimulateRawTouch(const PhantomSimulator& phantom,
                                       const RawWorkbenchTruth& truth,
                                       const RawTouchSimOptions& options = {});

// World calibration of an application (paper 4.4): the PHANToM's probe touches the application
// frame's origin and a point on each of its x and y axes (axis_length_mm along them), all on the
// screen surface, within touch_noise_mm (RMS, 3D).
struct RawWorldSimOptions {
  std::uint32_t seed = 1;
  Eigen::Isometry3d X_screen_world = Eigen::Isometry3d::Identity();  // truth; z along the normal
  double axis_length_mm = 150.0;
  double touch_noise_mm = 0.5;
};
struct RawWorldTouches {
  calib::JointAngles psi_origin_rad{};  // as the device reports them
  calib::JointAngles psi_x_rad{};
  calib::JointAngles psi_y_rad{};
};
// Throws std::invalid_argument when the arm cannot reach one of the points.
RawWorldTouches SimulateRawWorld(const PhantomSimulator& phantom, const RawWorkbenchTruth& truth,
                                 const RawWorldSimOptions& options = {});

}  // namespace colocate::sim
