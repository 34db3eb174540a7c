#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

// Plain typed records of every measurement kind of the calibration stages, as the server hands
// them to storage. storage/ does not depend on calib/: these are values, not geometry types.
// Units: millimetres and radians; times are integer microseconds since the Unix epoch (UTC).
// Quaternions are w-first and must be unit within 1e-3 (they are stored verbatim, not
// normalised). A pose X_parent_child maps child coordinates into parent coordinates:
// p_mm is the child origin in the parent frame.
namespace colocate::storage {

// The pose of a child frame in a parent frame: position (mm) and rotation (unit quaternion,
// w-first).
struct PoseRecord {
  std::array<double, 3> p_mm{0.0, 0.0, 0.0};
  std::array<double, 4> q_wxyz{1.0, 0.0, 0.0, 0.0};
};

// PHANToM kinematic calibration (paper 4.2): the probe tip held on grid point q_mm of grid
// `grid` (1, 2, ...; in that grid's frame) with the six joint readings psi_rad (psi1..psi6).
struct PhantomGridSample {
  std::int64_t grid = 1;
  std::array<double, 3> q_mm{};
  std::array<double, 6> psi_rad{};
};

// Tracker calibration rigid link (paper 4.3): the stylus pose in the PHANToM frame and the
// receiver pose in the transmitter frame as the tracker reports it, taken at the same instant.
// Two forms: pre-composed (has_joints false: X_phantom_stylus from the calibrated kinematics,
// computed by the caller), or raw (has_joints true: the PHANToM's six joint readings psi_rad as
// the device reports them; the server computes X_phantom_stylus from the active PHANToM result
// and X_phantom_stylus here is ignored: the identity by convention, which idl/wire stores).
struct TrackerLinkSample {
  PoseRecord X_phantom_stylus;
  PoseRecord X_transmitter_receiver;
  bool has_joints = false;
  std::array<double, 6> psi_rad{};
};

// Hotspot by pivoting (paper 4.4): one receiver pose while the tip rests on a fixed point.
// Two forms: pre-corrected (raw false: used as given), or raw (raw true: the reading as the
// tracker reports it; the server corrects it with the active tracker result first).
struct PivotPose {
  PoseRecord X_transmitter_receiver;
  bool raw = false;
};

// Hotspot by touch (paper 4.4): a receiver pose while the hotspot touches the precisely known
// point p_touched_mm (same frame as the receiver pose's parent). Raw form (raw true): the
// reading as the tracker reports it, corrected by the server with the active tracker result,
// and the point either in the transmitter frame (p_touched_mm) or, with has_joints, as the
// PHANToM's joint readings psi_rad with its probe tip on the point (the server computes the tip
// with the active PHANToM result; p_touched_mm is then ignored). has_joints requires raw.
struct TouchPoint {
  PoseRecord X_transmitter_receiver;
  std::array<double, 3> p_touched_mm{};
  bool raw = false;
  bool has_joints = false;
  std::array<double, 6> psi_rad{};
};

enum class Eye { kLeft, kRight };

// View calibration (paper 4.4): the user aligned the tool tip p_tip_mm with the screen marker
// p_marker_mm for one eye while the head receiver had pose X_frame_head; all in one frame.
// Raw form (raw true): X_frame_head is the head receiver's reading as the tracker reports it
// (transmitter frame), p_marker_mm the marker on the screen surface (screen frame, z = 0) and
// psi_rad the PHANToM's joint readings with its probe tip on the line of sight (p_tip_mm is
// ignored). The server composes the active screen, tracker and PHANToM results.
struct EyeAlignment {
  Eye eye = Eye::kLeft;
  PoseRecord X_frame_head;
  std::array<double, 3> p_marker_mm{};
  std::array<double, 3> p_tip_mm{};
  bool raw = false;
  std::array<double, 6> psi_rad{};
};

// World calibration (paper 4.4): an origin and two axes in the screen frame. When
// axes_are_points the axes are touched points on each axis (mm), else direction vectors.
// Raw form (has_joints true): the three points touched with the PHANToM's probe, as its joint
// readings psi_origin_rad, psi_x_rad, psi_y_rad (axes_are_points must be true; the Cartesian
// fields are then ignored); the server computes them with the active PHANToM and screen results.
struct WorldPoints {
  std::array<double, 3> p_origin_mm{};
  std::array<double, 3> x_axis{};
  std::array<double, 3> y_axis{};
  bool axes_are_points = true;
  bool left_handed = false;
  bool has_joints = false;
  std::array<double, 6> psi_origin_rad{};
  std::array<double, 6> psi_x_rad{};
  std::array<double, 6> psi_y_rad{};
};

// Screen registration (paper 4.1): corner or marker `index` (0-based) touched at
// p_phantom_mm (PHANToM frame) whose known screen coordinates are p_screen_mm (x, y). Raw form
// (has_joints true): the PHANToM's joint readings psi_rad with its probe tip on the point; the
// server computes the tip with the active PHANToM result (p_phantom_mm is then ignored).
// screen_size_mm: the screen's width and height as measured when recording (`colocate record
// --width-mm/--height-mm`), which the solve publishes; {0, 0} when not given (the solve then
// takes its width_mm/height_mm options, or the touched points' extent).
struct ScreenPoint {
  std::int64_t index = 0;
  std::array<double, 3> p_phantom_mm{};
  std::array<double, 2> p_screen_mm{};
  bool has_joints = false;
  std::array<double, 6> psi_rad{};
  std::array<double, 2> screen_size_mm{};
};

// Projector linearisation (paper 4.1), one intersection of the projected grid with a transparent
// sheet of precise grid lines lying on the screen: p_ideal_mm is where the projector was told to
// draw it (the sheet's intersection, screen frame x, y) and p_measured_mm where it appeared
// (screen frame). The stage fits the map measured -> ideal, through which an application
// pre-distorts what it draws.
struct ProjectorGridPoint {
  std::array<double, 2> p_measured_mm{};
  std::array<double, 2> p_ideal_mm{};
};

// One measurement of any kind. The alternative's index is the MeasurementKind.
using Measurement = std::variant<PhantomGridSample, TrackerLinkSample, PivotPose, TouchPoint,
                                 EyeAlignment, WorldPoints, ScreenPoint, ProjectorGridPoint>;

// The kind of a measurement session; names as on the command line (`phantom-grid`, ...).
enum class MeasurementKind {
  kPhantomGrid,
  kTrackerLink,
  kPivot,
  kTouch,
  kEyeAlignment,
  kWorld,
  kScreen,
  kProjectorGrid
};
constexpr int kMeasurementKindCount = 8;

inline MeasurementKind KindOf(const Measurement& m) {
  return static_cast<MeasurementKind>(m.index());
}

// One measurement as recorded: (session_id, seq) is its identity, so a retransmitted sample is
// stored once. seq >= 0 is the per-session sequence number the client assigned; recorded_us is
// when the client took the sample.
struct Sample {
  std::int64_t session_id = 0;
  std::int64_t seq = 0;
  std::int64_t recorded_us = 0;
  Measurement data;
};

// What happened to one sample of a batch. kStored and kDuplicate (an identical retransmission)
// both mean the sample is durable and may be acknowledged; kConflict means a sample with the same
// (session, seq) but different contents is already stored: nothing was written for it and
// `message` names the first differing field.
struct SampleOutcome {
  enum class Status { kStored, kDuplicate, kConflict };
  Status status = Status::kStored;
  std::string message;
};

// The result of RecordBatch: one outcome per input sample, in input order, and the counts.
struct BatchReport {
  std::vector<SampleOutcome> outcomes;
  std::size_t stored = 0;
  std::size_t duplicates = 0;
  std::size_t conflicts = 0;
};

}  // namespace colocate::storage
