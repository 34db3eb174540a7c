#include "clients/cli/record_samples.hpp"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <random>
#include <stdexcept>

#include "clients/io/csv_table.hpp"
#include "clients/io/phantom/phantom_files.hpp"
#include "clients/io/pose_record.hpp"
#include "clients/io/registration/registration_csv.hpp"
#include "clients/io/tracker/tracker_files.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "clients/sim/registration/touch_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::cli {
namespace {

using storage::MeasurementKind;

storage::Measurement FromGrid(const calib::GridSample& s) {
  storage::PhantomGridSample out;
  out.grid = s.grid;
  out.q_mm = io::ToArray3(s.p_grid);
  for (std::size_t i = 0; i < 6; ++i) out.psi_rad[i] = s.psi_rad[i];
  return out;
}

storage::Measurement FromLink(const calib::LinkSample& s) {
  return storage::TrackerLinkSample{io::ToPoseRecord(s.X_phantom_stylus),
                                    io::ToPoseRecord(s.X_transmitter_receiver_measured)};
}

storage::Measurement FromTouch(const calib::HotspotTouch& t) {
  return storage::TouchPoint{io::ToPoseRecord(t.X_tracker_receiver),
                             io::ToArray3(t.p_tracker_target)};
}

storage::Measurement FromAlignment(const calib::EyeAlignment& a, storage::Eye eye) {
  return storage::EyeAlignment{eye, io::ToPoseRecord(a.X_world_receiver),
                               io::ToArray3(a.p_world_marker), io::ToArray3(a.p_world_tip)};
}

storage::Measurement FromScreen(const calib::ScreenTouch& t, std::size_t index) {
  return storage::ScreenPoint{static_cast<std::int64_t>(index),
                              io::ToArray3(t.p_phantom),
                              {t.p_screen_mm.x(), t.p_screen_mm.y()}};
}

storage::Measurement FromGridPoint(const calib::GridCorrespondence& g) {
  return storage::ProjectorGridPoint{{g.measured_mm.x(), g.measured_mm.y()},
                                     {g.ideal_mm.x(), g.ideal_mm.y()}};
}

// Screen points carry the screen's size when it was given at recording: the solve publishes it.
void SetScreenSize(std::vector<storage::Measurement>& data, const RecordInput& input) {
  if (!input.screen_width_mm || !input.screen_height_mm) return;
  for (auto& m : data) {
    if (auto* point = std::get_if<storage::ScreenPoint>(&m)) {
      point->screen_size_mm = {*input.screen_width_mm, *input.screen_height_mm};
    }
  }
}

storage::Eye RequireEye(const RecordInput& input) {
  if (!input.eye) throw std::invalid_argument("--eye left|right is required for eye-alignment");
  return *input.eye;
}

// The optional left_handed column: 0 or 1 (absent: 0).
bool LeftHandedAt(const io::CsvTable& table, std::size_t r) {
  if (!table.HasColumn("left_handed")) return false;
  const long handed = table.Integer(r, "left_handed");
  if (handed != 0 && handed != 1) {
    throw std::runtime_error(table.Where(r) + ": column left_handed: expected 0 or 1, got " +
                             std::to_string(handed));
  }
  return handed == 1;
}

// Rows that name a corner are placed on the screen by the screen size given at record.
void RequireScreenSizeForCorners(const io::CsvTable& table, const std::string& path,
                                 const RecordInput& input) {
  bool names_corner = false;
  if (table.HasColumn("corner")) {
    for (std::size_t r = 0; r < table.row_count(); ++r) {
      names_corner = names_corner || !table.Text(r, "corner").empty();
    }
  }
  if (names_corner && !(input.screen_width_mm && input.screen_height_mm)) {
    throw std::invalid_argument(path +
                                ": rows name corners: --width-mm and --height-mm are required");
  }
}

// Raw forms: the receiver as the tracker reports it (tracker_* for pivot and touch, head_* for
// eye alignments) and points as the PHANToM's joint readings (psi1_rad..psi6_rad). The server
// chains them through the active upstream results. Where a file has both raw and Cartesian
// columns the raw ones are used, and the choice is printed. Returns nothing for a file without
// the raw columns.
std::optional<std::vector<storage::Measurement>> ReadRawForm(MeasurementKind kind,
                                                             const io::CsvTable& table,
                                                             const std::string& path,
                                                             const RecordInput& input) {
  auto say = [&](const std::string& form, const char* cartesian_column) {
    std::cerr << path << ": " << storage::ToString(kind) << " in raw form (" << form
              << "): the server chains it through the active upstream results"
              << (table.HasColumn(cartesian_column) ? "; the Cartesian columns are ignored" : "")
              << "\n";
  };
  std::vector<storage::Measurement> data;
  switch (kind) {
    case MeasurementKind::kTrackerLink:
      if (!io::HasJointColumns(table)) return std::nullopt;
      say("psi1_rad..psi6_rad with tracker_*: X_phantom_stylus from the active PHANToM",
          "stylus_x_mm");
      for (const auto& s : io::ReadRawLinkSamples(table)) {
        storage::TrackerLinkSample m;
        m.X_transmitter_receiver = io::ToPoseRecord(s.X_transmitter_receiver_measured);
        m.has_joints = true;
        m.psi_rad = s.psi_rad;
        data.push_back(m);
      }
      return data;
    case MeasurementKind::kPivot:
      if (!io::HasPoseColumns(table, "tracker_")) return std::nullopt;
      say("tracker_* readings", "px_mm");
      for (std::size_t r = 0; r < table.row_count(); ++r) {
        data.push_back(
            storage::PivotPose{io::ToPoseRecord(io::ReadPoseColumns(table, r, "tracker_")), true});
      }
      return data;
    case MeasurementKind::kTouch: {
      if (!io::HasPoseColumns(table, "tracker_")) return std::nullopt;
      const bool joints = io::HasJointColumns(table);
      if (!joints) table.RequireColumns({"tx_mm", "ty_mm", "tz_mm"});
      say(joints ? "tracker_* readings, points as psi*_rad joint readings"
                 : "tracker_* readings, points tx_mm..tz_mm in the transmitter frame",
          "px_mm");
      for (std::size_t r = 0; r < table.row_count(); ++r) {
        storage::TouchPoint m;
        m.X_transmitter_receiver = io::ToPoseRecord(io::ReadPoseColumns(table, r, "tracker_"));
        m.raw = true;
        m.has_joints = joints;
        if (joints) {
          m.psi_rad = io::ReadJointColumns(table, r);
        } else {
          m.p_touched_mm = io::ToArray3(io::PointAt(table, r, "t"));
        }
        data.push_back(m);
      }
      return data;
    }
    case MeasurementKind::kEyeAlignment: {
      if (!io::HasPoseColumns(table, "head_")) return std::nullopt;
      const storage::Eye eye = RequireEye(input);
      table.RequireColumns({"marker_x_mm", "marker_y_mm", "psi1_rad", "psi2_rad", "psi3_rad",
                            "psi4_rad", "psi5_rad", "psi6_rad"});
      say("head_* readings, marker_x_mm,marker_y_mm on the screen, psi*_rad", "px_mm");
      for (std::size_t r = 0; r < table.row_count(); ++r) {
        storage::EyeAlignment m;
        m.eye = eye;
        m.raw = true;
        m.X_frame_head = io::ToPoseRecord(io::ReadPoseColumns(table, r, "head_"));
        m.p_marker_mm = {table.Number(r, "marker_x_mm"), table.Number(r, "marker_y_mm"), 0.0};
        m.psi_rad = io::ReadJointColumns(table, r);
        data.push_back(m);
      }
      return data;
    }
    case MeasurementKind::kScreen: {
      if (!io::HasJointColumns(table)) return std::nullopt;
      say("psi*_rad joint readings with the probe tip on each point", "px_mm");
      for (std::size_t r = 0; r < table.row_count(); ++r) {
        storage::ScreenPoint m;
        m.index = static_cast<std::int64_t>(r);
        const Eigen::Vector2d p_screen = io::ScreenPositionAt(
            table, r, input.screen_width_mm.value_or(0.0), input.screen_height_mm.value_or(0.0));
        m.p_screen_mm = {p_screen.x(), p_screen.y()};
        m.has_joints = true;
        m.psi_rad = io::ReadJointColumns(table, r);
        data.push_back(m);
      }
      return data;
    }
    default:
      return std::nullopt;
  }
}

// The raw form: origin_psi1_rad.., x_psi1_rad.., y_psi1_rad.. (the origin and a point on each
// axis touched with the probe), optional left_handed 0|1.
std::vector<storage::Measurement> ReadRawWorld(const io::CsvTable& table) {
  for (const char* prefix : {"origin_", "x_", "y_"}) {
    if (!io::HasJointColumns(table, prefix)) {
      throw std::runtime_error(table.source() + ": raw world points need " + prefix + "psi1_rad.." +
                               prefix + "psi6_rad");
    }
  }
  std::vector<storage::Measurement> out;
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    storage::WorldPoints w;
    w.has_joints = true;
    w.axes_are_points = true;
    w.psi_origin_rad = io::ReadJointColumns(table, r, "origin_");
    w.psi_x_rad = io::ReadJointColumns(table, r, "x_");
    w.psi_y_rad = io::ReadJointColumns(table, r, "y_");
    w.left_handed = LeftHandedAt(table, r);
    out.push_back(w);
  }
  return out;
}

std::vector<storage::Measurement> ReadWorld(const io::CsvTable& table) {
  if (table.HasColumn("origin_psi1_rad")) return ReadRawWorld(table);
  table.RequireColumns({"ox_mm", "oy_mm", "oz_mm"});
  const bool points = table.HasColumn("xx_mm");
  if (points) {
    table.RequireColumns({"xx_mm", "xy_mm", "xz_mm", "yx_mm", "yy_mm", "yz_mm"});
  } else {
    table.RequireColumns({"xdx", "xdy", "xdz", "ydx", "ydy", "ydz"});
  }
  std::vector<storage::Measurement> out;
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    storage::WorldPoints w;
    w.p_origin_mm = {table.Number(r, "ox_mm"), table.Number(r, "oy_mm"), table.Number(r, "oz_mm")};
    const char* x[3] = {points ? "xx_mm" : "xdx", points ? "xy_mm" : "xdy",
                        points ? "xz_mm" : "xdz"};
    const char* y[3] = {points ? "yx_mm" : "ydx", points ? "yy_mm" : "ydy",
                        points ? "yz_mm" : "ydz"};
    for (int i = 0; i < 3; ++i) {
      w.x_axis[static_cast<std::size_t>(i)] = table.Number(r, x[i]);
      w.y_axis[static_cast<std::size_t>(i)] = table.Number(r, y[i]);
    }
    w.axes_are_points = points;
    w.left_handed = LeftHandedAt(table, r);
    out.push_back(w);
  }
  return out;
}

std::vector<wire::WireSample> Number(std::vector<storage::Measurement> data,
                                     const std::vector<std::int64_t>& recorded_us) {
  std::vector<wire::WireSample> out;
  out.reserve(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    out.push_back({static_cast<std::int64_t>(i), recorded_us[i], std::move(data[i])});
  }
  return out;
}

std::int64_t ModificationTimeUs(const std::string& path) {
  if (path == "-") {  // standard input: taken now
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw std::runtime_error(path + ": cannot stat the file");
  return static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000 + st.st_mtim.tv_nsec / 1000;
}

}  // namespace

std::vector<wire::WireSample> ReadRecordSamples(MeasurementKind kind, const std::string& path,
                                                const RecordInput& input) {
  const io::CsvTable table = io::CsvTable::ReadFile(path);
  if (table.row_count() == 0) throw std::runtime_error(path + ": no data rows");
  std::vector<storage::Measurement> data;
  if (kind == MeasurementKind::kScreen) RequireScreenSizeForCorners(table, path, input);
  if (auto raw_form = ReadRawForm(kind, table, path, input)) {
    data = std::move(*raw_form);
  } else {
    switch (kind) {
      case MeasurementKind::kPhantomGrid:
        for (const auto& s : io::ReadGridSamples(path)) data.push_back(FromGrid(s));
        break;
      case MeasurementKind::kTrackerLink:
        for (const auto& s : io::ReadLinkSamples(table)) data.push_back(FromLink(s));
        break;
      case MeasurementKind::kPivot:
        for (const auto& X : io::ReadPoses(table))
          data.push_back(storage::PivotPose{io::ToPoseRecord(X)});
        break;
      case MeasurementKind::kTouch:
        for (const auto& t : io::ReadTouches(table)) data.push_back(FromTouch(t));
        break;
      case MeasurementKind::kEyeAlignment: {
        const storage::Eye eye = RequireEye(input);
        for (const auto& a : io::ReadAlignments(table)) data.push_back(FromAlignment(a, eye));
        break;
      }
      case MeasurementKind::kWorld:
        data = ReadWorld(table);
        break;
      case MeasurementKind::kScreen: {
        const auto touches = io::ReadCorners(table, input.screen_width_mm.value_or(0.0),
                                             input.screen_height_mm.value_or(0.0));
        for (std::size_t i = 0; i < touches.size(); ++i) data.push_back(FromScreen(touches[i], i));
        break;
      }
      case MeasurementKind::kProjectorGrid:
        for (const auto& g : io::ReadGrid(table)) data.push_back(FromGridPoint(g));
        break;
    }
  }
  SetScreenSize(data, input);
  std::vector<std::int64_t> recorded(data.size(), 0);
  if (table.HasColumn("recorded_us")) {
    for (std::size_t r = 0; r < data.size(); ++r) recorded[r] = table.Integer(r, "recorded_us");
  } else {
    const std::int64_t mtime = ModificationTimeUs(path);
    for (auto& t : recorded) t = mtime;
  }
  return Number(std::move(data), recorded);
}

std::vector<wire::WireSample> SimulateRecordSamples(MeasurementKind kind, std::uint32_t seed,
                                                    const RecordInput& input) {
  std::vector<storage::Measurement> data;
  switch (kind) {
    case MeasurementKind::kPhantomGrid: {
      sim::PhantomSimulatorOptions options;
      options.seed = seed;
      const sim::PhantomSimulator simulator(options);
      for (const auto& s : simulator.data().samples) data.push_back(FromGrid(s));
      if (!input.simulated_model_path.empty()) {
        io::WriteJsonFile(input.simulated_model_path,
                          estimates::PhantomModelToJson(simulator.data().model));
      }
      break;
    }
    case MeasurementKind::kTrackerLink: {
      sim::TrackerSimOptions options;
      options.seed = seed;
      for (const auto& s : sim::SimulateTracker(options).samples)
        data.push_back(FromLink(s.sample));
      break;
    }
    case MeasurementKind::kPivot: {
      sim::PivotSimulationOptions options;
      options.seed = seed;
      const sim::PivotSimulation simulation = sim::SimulatePivoting(options);
      for (const auto& X : simulation.X_tracker_receiver) {
        data.push_back(storage::PivotPose{io::ToPoseRecord(X)});
      }
      break;
    }
    case MeasurementKind::kTouch: {
      sim::TouchSimulationOptions options;
      options.seed = seed;
      const sim::TouchSimulation simulation = sim::SimulateTouches(options);
      for (const auto& t : simulation.touches) data.push_back(FromTouch(t));
      break;
    }
    case MeasurementKind::kEyeAlignment: {
      const storage::Eye eye = RequireEye(input);
      sim::ViewSimulationOptions options;
      options.seed = seed;
      options.eye = eye == storage::Eye::kLeft ? sim::EyeSide::kLeft : sim::EyeSide::kRight;
      const sim::ViewSimulation simulation = sim::SimulateViewCalibration(options);
      for (const auto& a : simulation.alignments) {
        data.push_back(FromAlignment(a, eye));
      }
      break;
    }
    case MeasurementKind::kWorld: {
      // No simulator of its own: an application frame turned by a seeded angle on the screen,
      // its origin and one touched point per axis with the PHANToM's 0.5 mm per axis.
      std::mt19937 rng(seed);
      std::normal_distribution<double> noise(0.0, 0.5);
      const double angle = std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
      const Eigen::Vector3d origin(120.0, -80.0, 0.0);
      const Eigen::Vector3d x(std::cos(angle), std::sin(angle), 0.0);
      const Eigen::Vector3d y(-std::sin(angle), std::cos(angle), 0.0);
      auto noisy = [&](const Eigen::Vector3d& p) {
        return io::ToArray3(p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
      };
      storage::WorldPoints w;
      w.p_origin_mm = noisy(origin);
      w.x_axis = noisy(origin + 300.0 * x);
      w.y_axis = noisy(origin + 200.0 * y);
      w.axes_are_points = true;
      data.push_back(w);
      break;
    }
    case MeasurementKind::kScreen: {
      sim::ScreenSimulationOptions options;
      options.seed = seed;
      if (input.screen_width_mm) options.width_mm = *input.screen_width_mm;
      if (input.screen_height_mm) options.height_mm = *input.screen_height_mm;
      const auto simulation = sim::SimulateScreenTouches(options);
      for (std::size_t i = 0; i < simulation.touches.size(); ++i) {
        data.push_back(FromScreen(simulation.touches[i], i));
      }
      break;
    }
    case MeasurementKind::kProjectorGrid: {
      sim::ProjectorGridOptions options;
      options.seed = seed;
      if (input.screen_width_mm) options.width_mm = *input.screen_width_mm;
      if (input.screen_height_mm) options.height_mm = *input.screen_height_mm;
      for (const auto& g : sim::SimulateProjectorGrid(options).grid) {
        data.push_back(FromGridPoint(g));
      }
      break;
    }
  }
  SetScreenSize(data, input);
  std::vector<std::int64_t> recorded(data.size());
  for (std::size_t i = 0; i < recorded.size(); ++i) recorded[i] = static_cast<std::int64_t>(i);
  return Number(std::move(data), recorded);
}

}  // namespace colocate::cli
