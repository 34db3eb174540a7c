#include "storage/measurement_rows.hpp"

#include <sstream>

#include "storage/names.hpp"

namespace colocate::storage::detail {
namespace {

// Column lists, shared by the constant SQL below and the column-name vectors.
#define COLOCATE_POSE_COLUMNS(p) \
  p "_x_mm, " p "_y_mm, " p "_z_mm, " p "_qw, " p "_qx, " p "_qy, " p "_qz"
#define COLOCATE_PHANTOM_COLUMNS \
  "grid, q_x_mm, q_y_mm, q_z_mm, psi1_rad, psi2_rad, psi3_rad, psi4_rad, psi5_rad, psi6_rad"
#define COLOCATE_LINK_COLUMNS                                                \
  "has_joints, " COLOCATE_POSE_COLUMNS("stylus") ", " COLOCATE_POSE_COLUMNS( \
      "tracker") ", psi1_rad, psi2_rad, psi3_rad, psi4_rad, psi5_rad, psi6_rad"
#define COLOCATE_PSI_COLUMNS "psi1_rad, psi2_rad, psi3_rad, psi4_rad, psi5_rad, psi6_rad"
#define COLOCATE_PIVOT_COLUMNS "raw, " COLOCATE_POSE_COLUMNS("receiver")
#define COLOCATE_TOUCH_COLUMNS \
  "raw, has_joints, " COLOCATE_POSE_COLUMNS("receiver") ", touched_x_mm, touched_y_mm, " \
                                                        "touched_z_mm, " COLOCATE_PSI_COLUMNS
#define COLOCATE_EYE_COLUMNS \
  "raw, eye, " COLOCATE_POSE_COLUMNS("head") ", marker_x_mm, marker_y_mm, marker_z_mm, " \
                                             "tip_x_mm, tip_y_mm, tip_z_mm, " COLOCATE_PSI_COLUMNS
#define COLOCATE_PSI_OF(p) \
  p "_psi1_rad, " p "_psi2_rad, " p "_psi3_rad, " p "_psi4_rad, " p "_psi5_rad, " p "_psi6_rad"
#define COLOCATE_WORLD_COLUMNS                                                                  \
  "axes_are_points, left_handed, has_joints, origin_x_mm, origin_y_mm, origin_z_mm, x_axis_x, " \
  "x_axis_y, x_axis_z, y_axis_x, y_axis_y, y_axis_z, " COLOCATE_PSI_OF(                         \
      "origin") ", " COLOCATE_PSI_OF("x") ", " COLOCATE_PSI_OF("y")
#define COLOCATE_SCREEN_COLUMNS                                                      \
  "point_index, has_joints, phantom_x_mm, phantom_y_mm, phantom_z_mm, screen_x_mm, " \
  "screen_y_mm, " COLOCATE_PSI_COLUMNS ", screen_width_mm, screen_height_mm"

#define COLOCATE_PROJECTOR_COLUMNS "measured_x_mm, measured_y_mm, ideal_x_mm, ideal_y_mm"

#define COLOCATE_TABLE_SQL(table, columns, placeholders)                                        \
  "INSERT INTO " table " (session_id, seq, recorded_us, " columns ") VALUES (" placeholders     \
  ") ON CONFLICT DO NOTHING",                                                                   \
      "SELECT recorded_us, " columns " FROM " table " WHERE session_id = ?1 AND seq = ?2",      \
      "SELECT seq, recorded_us, " columns " FROM " table " WHERE session_id = ?1 ORDER BY seq", \
      "SELECT count(*), max(seq) FROM " table " WHERE session_id = ?1",                         \
      "SELECT max(seq) FROM " table " WHERE session_id = ?1"

std::vector<const char*> PoseColumns(const char* const (&names)[7]) {
  return {std::begin(names), std::end(names)};
}

const char* const kStylus[7] = {"stylus_x_mm", "stylus_y_mm", "stylus_z_mm", "stylus_qw",
                                "stylus_qx",   "stylus_qy",   "stylus_qz"};
const char* const kTracker[7] = {"tracker_x_mm", "tracker_y_mm", "tracker_z_mm", "tracker_qw",
                                 "tracker_qx",   "tracker_qy",   "tracker_qz"};
const char* const kReceiver[7] = {"receiver_x_mm", "receiver_y_mm", "receiver_z_mm", "receiver_qw",
                                  "receiver_qx",   "receiver_qy",   "receiver_qz"};

const std::vector<const char*> kPsi = {"psi1_rad", "psi2_rad", "psi3_rad",
                                       "psi4_rad", "psi5_rad", "psi6_rad"};

const std::vector<const char*> kOriginPsi = {"origin_psi1_rad", "origin_psi2_rad",
                                             "origin_psi3_rad", "origin_psi4_rad",
                                             "origin_psi5_rad", "origin_psi6_rad"};
const std::vector<const char*> kXPsi = {"x_psi1_rad", "x_psi2_rad", "x_psi3_rad",
                                        "x_psi4_rad", "x_psi5_rad", "x_psi6_rad"};
const std::vector<const char*> kYPsi = {"y_psi1_rad", "y_psi2_rad", "y_psi3_rad",
                                        "y_psi4_rad", "y_psi5_rad", "y_psi6_rad"};

std::vector<const char*> Concat(std::vector<const char*> a, const std::vector<const char*>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const std::vector<MeasurementTable>& Tables() {
  static const std::vector<MeasurementTable> tables = {
      {"phantom_grid_samples",
       COLOCATE_TABLE_SQL("phantom_grid_samples", COLOCATE_PHANTOM_COLUMNS,
                          "?,?,?, ?, ?,?,?, ?,?,?,?,?,?"),
       {"grid"},
       {},
       {"q_x_mm", "q_y_mm", "q_z_mm", "psi1_rad", "psi2_rad", "psi3_rad", "psi4_rad", "psi5_rad",
        "psi6_rad"}},
      {"tracker_link_samples",
       COLOCATE_TABLE_SQL("tracker_link_samples", COLOCATE_LINK_COLUMNS,
                          "?,?,?, ?, ?,?,?,?,?,?,?, ?,?,?,?,?,?,?, ?,?,?,?,?,?"),
       {"has_joints"},
       {},
       Concat(Concat(PoseColumns(kStylus), PoseColumns(kTracker)), kPsi)},
      {"pivot_poses",
       COLOCATE_TABLE_SQL("pivot_poses", COLOCATE_PIVOT_COLUMNS, "?,?,?, ?, ?,?,?,?,?,?,?"),
       {"raw"},
       {},
       PoseColumns(kReceiver)},
      {"touch_points",
       COLOCATE_TABLE_SQL("touch_points", COLOCATE_TOUCH_COLUMNS,
                          "?,?,?, ?,?, ?,?,?,?,?,?,?, ?,?,?, ?,?,?,?,?,?"),
       {"raw", "has_joints"},
       {},
       Concat(Concat(PoseColumns(kReceiver), {"touched_x_mm", "touched_y_mm", "touched_z_mm"}),
              kPsi)},
      {"eye_alignments",
       COLOCATE_TABLE_SQL("eye_alignments", COLOCATE_EYE_COLUMNS,
                          "?,?,?, ?, ?, ?,?,?,?,?,?,?, ?,?,?, ?,?,?, ?,?,?,?,?,?"),
       {"raw"},
       {"eye"},
       Concat({"head_x_mm", "head_y_mm", "head_z_mm", "head_qw", "head_qx", "head_qy", "head_qz",
               "marker_x_mm", "marker_y_mm", "marker_z_mm", "tip_x_mm", "tip_y_mm", "tip_z_mm"},
              kPsi)},
      {"world_points",
       COLOCATE_TABLE_SQL(
           "world_points", COLOCATE_WORLD_COLUMNS,
           "?,?,?, ?,?,?, ?,?,?, ?,?,?, ?,?,?, ?,?,?,?,?,?, ?,?,?,?,?,?, ?,?,?,?,?,?"),
       {"axes_are_points", "left_handed", "has_joints"},
       {},
       Concat(Concat(Concat({"origin_x_mm", "origin_y_mm", "origin_z_mm", "x_axis_x", "x_axis_y",
                             "x_axis_z", "y_axis_x", "y_axis_y", "y_axis_z"},
                            kOriginPsi),
                     kXPsi),
              kYPsi)},
      {"screen_points",
       COLOCATE_TABLE_SQL("screen_points", COLOCATE_SCREEN_COLUMNS,
                          "?,?,?, ?,?, ?,?,?, ?,?, ?,?,?,?,?,?, ?,?"),
       {"point_index", "has_joints"},
       {},
       Concat(Concat({"phantom_x_mm", "phantom_y_mm", "phantom_z_mm", "screen_x_mm", "screen_y_mm"},
                     kPsi),
              {"screen_width_mm", "screen_height_mm"})},
      {"projector_grid_points",
       COLOCATE_TABLE_SQL("projector_grid_points", COLOCATE_PROJECTOR_COLUMNS, "?,?,?, ?,?,?,?"),
       {},
       {},
       {"measured_x_mm", "measured_y_mm", "ideal_x_mm", "ideal_y_mm"}},
  };
  return tables;
}

template <std::size_t N>
void Append(MeasurementRow& row, const std::array<double, N>& values) {
  for (const double v : values) row.AddReal(v);
}

void Append(MeasurementRow& row, const PoseRecord& pose) {
  Append(row, pose.p_mm);
  Append(row, pose.q_wxyz);
}

// Reads values from a row in the order they were appended.
struct RealCursor {
  const MeasurementRow& row;
  std::size_t next = 0;
  template <std::size_t N>
  void Take(std::array<double, N>& out) {
    for (auto& v : out) {
      if (next >= row.real_count) throw std::out_of_range("measurement row: too few reals");
      v = row.reals[next++];
    }
  }
  void Take(PoseRecord& pose) {
    Take(pose.p_mm);
    Take(pose.q_wxyz);
  }
};

}  // namespace

const MeasurementTable& TableOf(MeasurementKind kind) {
  return Tables().at(static_cast<std::size_t>(kind));
}

MeasurementRow ToRow(const Measurement& m) {
  MeasurementRow row;
  struct Visitor {
    MeasurementRow& row;
    void operator()(const PhantomGridSample& s) const {
      row.AddInt(s.grid);
      Append(row, s.q_mm);
      Append(row, s.psi_rad);
    }
    void operator()(const TrackerLinkSample& s) const {
      row.AddInt(s.has_joints ? 1 : 0);
      Append(row, s.X_phantom_stylus);
      Append(row, s.X_transmitter_receiver);
      Append(row, s.psi_rad);
    }
    void operator()(const PivotPose& s) const {
      row.AddInt(s.raw ? 1 : 0);
      Append(row, s.X_transmitter_receiver);
    }
    void operator()(const TouchPoint& s) const {
      row.AddInt(s.raw ? 1 : 0);
      row.AddInt(s.has_joints ? 1 : 0);
      Append(row, s.X_transmitter_receiver);
      Append(row, s.p_touched_mm);
      Append(row, s.psi_rad);
    }
    void operator()(const EyeAlignment& s) const {
      row.AddInt(s.raw ? 1 : 0);
      row.SetText(ToString(s.eye));
      Append(row, s.X_frame_head);
      Append(row, s.p_marker_mm);
      Append(row, s.p_tip_mm);
      Append(row, s.psi_rad);
    }
    void operator()(const WorldPoints& s) const {
      row.AddInt(s.axes_are_points ? 1 : 0);
      row.AddInt(s.left_handed ? 1 : 0);
      row.AddInt(s.has_joints ? 1 : 0);
      Append(row, s.p_origin_mm);
      Append(row, s.x_axis);
      Append(row, s.y_axis);
      Append(row, s.psi_origin_rad);
      Append(row, s.psi_x_rad);
      Append(row, s.psi_y_rad);
    }
    void operator()(const ScreenPoint& s) const {
      row.AddInt(s.index);
      row.AddInt(s.has_joints ? 1 : 0);
      Append(row, s.p_phantom_mm);
      Append(row, s.p_screen_mm);
      Append(row, s.psi_rad);
      Append(row, s.screen_size_mm);
    }
    void operator()(const ProjectorGridPoint& s) const {
      Append(row, s.p_measured_mm);
      Append(row, s.p_ideal_mm);
    }
  };
  std::visit(Visitor{row}, m);
  return row;
}

Measurement FromRow(MeasurementKind kind, const MeasurementRow& row) {
  RealCursor r{row};
  switch (kind) {
    case MeasurementKind::kPhantomGrid: {
      PhantomGridSample s;
      s.grid = row.ints[0];
      r.Take(s.q_mm);
      r.Take(s.psi_rad);
      return s;
    }
    case MeasurementKind::kTrackerLink: {
      TrackerLinkSample s;
      s.has_joints = row.ints[0] != 0;
      r.Take(s.X_phantom_stylus);
      r.Take(s.X_transmitter_receiver);
      r.Take(s.psi_rad);
      return s;
    }
    case MeasurementKind::kPivot: {
      PivotPose s;
      s.raw = row.ints[0] != 0;
      r.Take(s.X_transmitter_receiver);
      return s;
    }
    case MeasurementKind::kTouch: {
      TouchPoint s;
      s.raw = row.ints[0] != 0;
      s.has_joints = row.ints[1] != 0;
      r.Take(s.X_transmitter_receiver);
      r.Take(s.p_touched_mm);
      r.Take(s.psi_rad);
      return s;
    }
    case MeasurementKind::kEyeAlignment: {
      EyeAlignment s;
      s.raw = row.ints[0] != 0;
      s.eye = ParseEye(row.text, "eye_alignments.eye");
      r.Take(s.X_frame_head);
      r.Take(s.p_marker_mm);
      r.Take(s.p_tip_mm);
      r.Take(s.psi_rad);
      return s;
    }
    case MeasurementKind::kWorld: {
      WorldPoints s;
      s.axes_are_points = row.ints[0] != 0;
      s.left_handed = row.ints[1] != 0;
      s.has_joints = row.ints[2] != 0;
      r.Take(s.p_origin_mm);
      r.Take(s.x_axis);
      r.Take(s.y_axis);
      r.Take(s.psi_origin_rad);
      r.Take(s.psi_x_rad);
      r.Take(s.psi_y_rad);
      return s;
    }
    case MeasurementKind::kScreen: {
      ScreenPoint s;
      s.index = row.ints[0];
      s.has_joints = row.ints[1] != 0;
      r.Take(s.p_phantom_mm);
      r.Take(s.p_screen_mm);
      r.Take(s.psi_rad);
      r.Take(s.screen_size_mm);
      return s;
    }
    case MeasurementKind::kProjectorGrid: {
      ProjectorGridPoint s;
      r.Take(s.p_measured_mm);
      r.Take(s.p_ideal_mm);
      return s;
    }
  }
  throw std::invalid_argument("unknown measurement kind");
}

void BindRow(Statement& statement, const Sample& sample, const MeasurementRow& row) {
  int index = 1;
  statement.Bind(index++, sample.session_id);
  statement.Bind(index++, sample.seq);
  statement.Bind(index++, sample.recorded_us);
  for (std::size_t i = 0; i < row.int_count; ++i) statement.Bind(index++, row.ints[i]);
  if (row.has_text) statement.Bind(index++, std::string_view(row.text));
  for (std::size_t i = 0; i < row.real_count; ++i) statement.Bind(index++, row.reals[i]);
}

MeasurementRow ReadRow(const Statement& statement, MeasurementKind kind, int first) {
  const MeasurementTable& table = TableOf(kind);
  MeasurementRow row;
  int column = first;
  for (std::size_t i = 0; i < table.int_columns.size(); ++i) row.AddInt(statement.Int(column++));
  if (!table.text_columns.empty()) row.SetText(statement.Text(column++));
  for (std::size_t i = 0; i < table.real_columns.size(); ++i) {
    row.AddReal(statement.Real(column++));
  }
  return row;
}

std::string DescribeDifference(MeasurementKind kind, const MeasurementRow& stored,
                               const MeasurementRow& received) {
  const MeasurementTable& table = TableOf(kind);
  std::ostringstream out;
  out.precision(17);
  for (std::size_t i = 0; i < stored.int_count; ++i) {
    if (stored.ints[i] != received.ints[i]) {
      out << table.int_columns[i] << ": stored " << stored.ints[i] << ", received "
          << received.ints[i];
      return out.str();
    }
  }
  if (stored.text != received.text) {
    out << table.text_columns.at(0) << ": stored '" << stored.text << "', received '"
        << received.text << "'";
    return out.str();
  }
  for (std::size_t i = 0; i < stored.real_count; ++i) {
    if (stored.reals[i] != received.reals[i]) {
      out << table.real_columns[i] << ": stored " << stored.reals[i] << ", received "
          << received.reals[i];
      return out.str();
    }
  }
  return "no difference";
}

}  // namespace colocate::storage::detail
