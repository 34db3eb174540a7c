#include "clients/sim/workbench/workbench_files.hpp"

#include <filesystem>

#include "clients/io/csv_table.hpp"
#include "clients/io/json_file.hpp"
#include "clients/io/phantom/phantom_files.hpp"
#include "clients/io/registration/registration_csv.hpp"
#include "clients/io/tracker/tracker_files.hpp"
#include "idl/estimates/phantom_estimates.hpp"

namespace colocate::sim {
namespace {

template <typename... Parts>
std::vector<std::string> Columns(const Parts&... parts) {
  std::vector<std::string> out;
  for (const std::vector<std::string>& part : {parts...}) {
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}

void AppendPose(std::vector<double>& row, const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  for (const double v : {X.translation().x(), X.translation().y(), X.translation().z(), q.w(),
                         q.x(), q.y(), q.z()}) {
    row.push_back(v);
  }
}

void AppendPoint(std::vector<double>& row, const Eigen::Vector3d& p) {
  row.insert(row.end(), {p.x(), p.y(), p.z()});
}

void AppendJoints(std::vector<double>& row, const calib::JointAngles& psi) {
  row.insert(row.end(), psi.begin(), psi.end());
}

}  // namespace

estimates::Json WorkbenchTruthToJson(const SimulatedWorkbench& wb,
                                     const WorkbenchSimOptions& options) {
  calib::PhantomModel true_model = wb.phantom.data().model;
  true_model.table = wb.phantom.data().truth;
  const TrackerDistortionParams& d = wb.truth.distortion;
  estimates::Json users = estimates::Json::array();
  for (const auto& user : wb.users) {
    users.push_back({{"name", user.name},
                     {"p_head_left_eye_mm", estimates::Vector3ToJson(user.p_head_left_eye)},
                     {"p_head_right_eye_mm", estimates::Vector3ToJson(user.p_head_right_eye)},
                     {"p_glove_hotspot_mm",
                      estimates::Vector3ToJson(user.glove_options.p_receiver_hotspot_mm)}});
  }
  estimates::Json applications = estimates::Json::array();
  for (const auto& app : wb.applications) {
    applications.push_back(
        {{"name", app.name}, {"X_screen_world", estimates::PoseToJson(app.X_screen_world)}});
  }
  return {
      {"version", 1},
      {"kind", "simulated_workbench"},
      {"seed", options.seed},
      {"phantom_true_model", estimates::PhantomModelToJson(true_model)},
      {"X_phantom_transmitter", estimates::PoseToJson(wb.truth.X_phantom_transmitter)},
      {"X_stylus_receiver", estimates::PoseToJson(wb.link.truth.X_stylus_receiver)},
      {"X_phantom_screen", estimates::PoseToJson(wb.truth.X_phantom_screen)},
      {"X_screen_phantom", estimates::PoseToJson(wb.truth.X_phantom_screen.inverse())},
      {"tracker_distortion",
       {{"far_position_mm", d.far_position_mm},
        {"far_orientation_deg", calib::RadToDeg(d.far_orientation_rad)},
        {"reference_distance_mm", d.reference_distance_mm},
        {"metal_center_transmitter_mm", estimates::Vector3ToJson(d.metal_center_mm)},
        {"metal_radius_mm", d.metal_radius_mm},
        {"metal_position_error_mm", estimates::Vector3ToJson(d.metal_position_error_mm)},
        {"metal_rotation_error_rad", estimates::Vector3ToJson(d.metal_rotation_error_rad)}}},
      {"tracker_noise",
       {{"position_mm", wb.truth.position_noise_mm},
        {"orientation_deg", calib::RadToDeg(wb.truth.orientation_noise_rad)}}},
      {"stylus_tool",
       {{"p_receiver_tip_mm", estimates::Vector3ToJson(wb.pivot_options.p_receiver_tip_mm)},
        {"p_phantom_pivot_mm", estimates::Vector3ToJson(wb.pivot_options.p_phantom_pivot_mm)}}},
      {"users", users},
      {"applications", applications},
      {"projector_distortion",
       {{"model",
         "appears = q (1 + k |q|^2), q = K(ideal): keystone K (projective, 3x3 on [x, y, 1]), "
         "radial k; screen frame, mm"},
        {"keystone", estimates::MatrixToJson(wb.projector.distortion.keystone)},
        {"radial_k_per_mm2", wb.projector.distortion.radial_k_per_mm2},
        {"reading_noise_mm", wb.projector_options.reading_noise_mm}}},
  };
}

void WriteWorkbenchFiles(const SimulatedWorkbench& wb, const WorkbenchSimOptions& options,
                         const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::filesystem::path base(dir);
  auto path = [&](const std::string& name) { return (base / name).string(); };

  io::WriteGridFile(path("PROJECTOR.csv"), wb.projector.grid);
  io::WriteGridSamples(path("GRIDS.csv"), wb.phantom.data().samples);
  io::WriteJsonFile(path("MODEL.json"), estimates::PhantomModelToJson(wb.phantom.data().model));

  io::CsvWriter screen(Columns(std::vector<std::string>{"sx_mm", "sy_mm"}, io::JointColumnNames()));
  for (const auto& t : wb.screen) {
    std::vector<double> row = {t.p_screen_mm.x(), t.p_screen_mm.y()};
    AppendJoints(row, t.psi_rad);
    screen.AddRow(row);
  }
  screen.WriteFile(path("SCREEN.csv"));

  io::CsvWriter link(Columns(io::JointColumnNames(), io::PoseColumnNames("tracker_")));
  for (const auto& s : wb.link.samples) {
    std::vector<double> row;
    AppendJoints(row, s.psi_rad);
    AppendPose(row, s.X_transmitter_receiver_measured);
    link.AddRow(row);
  }
  link.WriteFile(path("LINK.csv"));

  io::CsvWriter pivot(io::PoseColumnNames("tracker_"));
  for (const auto& X : wb.pivot.X_transmitter_receiver_measured) {
    std::vector<double> row;
    AppendPose(row, X);
    pivot.AddRow(row);
  }
  pivot.WriteFile(path("PIVOT.csv"));

  for (std::size_t k = 0; k < wb.users.size(); ++k) {
    const SimulatedEyeUser& user = wb.users[k];
    for (const auto* eye : {&user.left, &user.right}) {
      io::CsvWriter align(Columns(io::PoseColumnNames("head_"),
                                  std::vector<std::string>{"marker_x_mm", "marker_y_mm"},
                                  io::JointColumnNames()));
      for (const auto& a : *eye) {
        std::vector<double> row;
        AppendPose(row, a.X_transmitter_head_measured);
        row.insert(row.end(), {a.p_screen_marker_mm.x(), a.p_screen_marker_mm.y()});
        AppendJoints(row, a.psi_rad);
        align.AddRow(row);
      }
      align.WriteFile(
          path("ALIGN-" + user.name + (eye == &user.left ? "-left" : "-right") + ".csv"));
    }
    io::CsvWriter glove(Columns(io::PoseColumnNames("tracker_"), io::JointColumnNames()));
    for (const auto& t : user.glove) {
      std::vector<double> row;
      AppendPose(row, t.X_transmitter_receiver_measured);
      AppendJoints(row, t.psi_rad);
      glove.AddRow(row);
    }
    glove.WriteFile(path("TOUCH-" + user.name + ".csv"));
    io::CsvWriter readings(Columns(io::PoseColumnNames("head_"), io::JointColumnNames()));
    io::CsvWriter truth({"left_eye_x_mm", "left_eye_y_mm", "left_eye_z_mm", "right_eye_x_mm",
                         "right_eye_y_mm", "right_eye_z_mm", "tip_x_mm", "tip_y_mm", "tip_z_mm"});
    for (const auto& r : wb.readings[k]) {
      std::vector<double> row;
      AppendPose(row, r.X_transmitter_head_measured);
      AppendJoints(row, r.psi_rad);
      readings.AddRow(row);
      std::vector<double> truth_row;
      AppendPoint(truth_row, r.p_screen_left_eye);
      AppendPoint(truth_row, r.p_screen_right_eye);
      AppendPoint(truth_row, r.p_screen_tip);
      truth.AddRow(truth_row);
    }
    readings.WriteFile(path("READINGS-" + user.name + ".csv"));
    truth.WriteFile(path("READINGS-" + user.name + "-TRUTH.csv"));
  }
  for (const auto& app : wb.applications) {
    io::CsvWriter world(Columns(io::JointColumnNames("origin_"), io::JointColumnNames("x_"),
                                io::JointColumnNames("y_")));
    std::vector<double> row;
    AppendJoints(row, app.touches.psi_origin_rad);
    AppendJoints(row, app.touches.psi_x_rad);
    AppendJoints(row, app.touches.psi_y_rad);
    world.AddRow(row);
    world.WriteFile(path("WORLD-" + app.name + ".csv"));
  }
  io::WriteJsonFile(path("TRUTH.json"), WorkbenchTruthToJson(wb, options));
  io::WriteJsonFile(path("VIEWING.json"), ViewingGeometryToJson(wb, options));
}

estimates::Json ViewingGeometryToJson(const SimulatedWorkbench& wb,
                                      const WorkbenchSimOptions& options) {
  Eigen::Vector3d p_head_eyes_mm = Eigen::Vector3d::Zero();
  for (const SimulatedEyeUser& user : wb.users) {
    p_head_eyes_mm += 0.5 * (user.p_head_left_eye + user.p_head_right_eye);
  }
  if (!wb.users.empty()) p_head_eyes_mm /= static_cast<double>(wb.users.size());
  const HeldOutViewing& v = options.held_out;
  auto array = [](const Eigen::Vector3d& p) { return estimates::Json{p.x(), p.y(), p.z()}; };
  return estimates::Json{{"p_screen_head_mm", array(v.p_screen_head_receiver_mm + p_head_eyes_mm)},
                         {"head_half_extent_mm", array(v.head_half_extent_mm)},
                         {"head_tilt_deg", v.head_tilt_deg},
                         {"p_screen_tip_mm", array(v.p_screen_tip_mm)},
                         {"tip_half_extent_mm", array(v.tip_half_extent_mm)}};
}

}  // namespace colocate::sim
