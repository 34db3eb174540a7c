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
#define COLOCATE_LINK_COLUMNS COLOCATE_POSE_COLUMNS("stylus") ", " COLOCATE_POSE_COLUMNS("tracker")
#define COLOCATE_PIVOT_COLUMNS COLOCATE_POSE_COLUMNS("receiver")
#define COLOCATE_TOUCH_COLUMNS \
  COLOCATE_POSE_COLUMNS("receiver") ", touched_x_mm, touched_y_mm, touched_z_mm"
#define COLOCATE_EYE_COLUMNS \
  "eye, " COLOCATE_POSE_COLUMNS("head") ", marker_x_mm, marker_y_mm, marker_z_mm, " \
                                        "tip_x_mm, tip_y_mm, tip_z_mm"
#define COLOCATE_WORLD_COLUMNS                                                                \
  "axes_are_points, left_handed, origin_x_mm, origin_y_mm, origin_z_mm, x_axis_x, x_axis_y, " \
  "x_axis_z, y_axis_x, y_axis_y, y_axis_z"
#define COLOCATE_SCREEN_COLUMNS \
  "point_index, phantom_x_mm, phantom_y_mm, phantom_z_mm, screen_x_mm, screen_y_mm"

#define COLOCATE_TABLE_SQL(table, columns, placeholders)                                        \
  "INSERT INTO " table " (session_id, seq, recorded_us, " columns ") VALUES (" placeholders     \
  ") ON CONFLICT DO NOTHING",                                                                   \
      "SELECT recorded_us, " columns " FROM " table " WHERE session_id = ?1 AND seq = ?2",      \
      "SELECT seq, recorded_us, " columns " FROM " table " WHERE session_id = ?1 ORDER BY seq", \
      "SELECT count(*), max(seq) FROM " table " WHERE session_id = ?1"

std::vector<const char*> PoseColumns(const char* const (&names)[7]) {
  return {std::begin(names), std::end(names)};
}

const char* const kStylus[7] = {"stylus_x_mm", "stylus_y_mm", "stylus_z_mm", "stylus_qw",
                                "stylus_qx",   "stylus_qy",   "stylus_qz"};
const char* const kTracker[7] = {"tracker_x_mm", "tracker_y_mm", "tracker_z_mm", "tracker_qw",
                                 "tracker_qx",   "tracker_qy",   "tracker_qz"};
const char* const kReceiver[7] = {"receiver_x_mm", "receiver_y_mm", "receiver_z_mm", "receiver_qw",
                                  "receiver_qx",   "receiver_qy",   "receiver_qz"};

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
                          "?,?,?, ?,?,?,?,?,?,?, ?,?,?,?,?,?,?"),
       {},
       {},
       Concat(PoseColumns(kStylus), PoseColumns(kTracker))},
      {"pivot_poses",
       COLOCATE_TABLE_SQL("pivot_poses", COLOCATE_PIVOT_COLUMNS, "?,?,?, ?,?,?,?,?,?,?"),
       {},
       {},
       PoseColumns(kReceiver)},
      {"touch_points",
       COLOCATE_TABLE_SQL("touch_points", COLOCATE_TOUCH_COLUMNS, "?,?,?, ?,?,?,?,?,?,?, ?,?,?"),
       {},
       {},
       Concat(PoseColumns(kReceiver), {"touched_x_mm", "touched_y_mm", "touched_z_mm"})},
      {"eye_alignments",
       COLOCATE_TABLE_SQL("eye_alignments", COLOCATE_EYE_COLUMNS,
                          "?,?,?, ?, ?,?,?,?,?,?,?, ?,?,?, ?,?,?"),
       {},
       {"eye"},
       {"head_x_mm", "head_y_mm", "head_z_mm", "head_qw", "head_qx", "head_qy", "head_qz",
        "marker_x_mm", "marker_y_mm", "marker_z_mm", "tip_x_mm", "tip_y_mm", "tip_z_mm"}},
      {"world_points",
       COLOCATE_TABLE_SQL("world_points", COLOCATE_WORLD_COLUMNS,
                          "?,?,?, ?,?, ?,?,?, ?,?,?, ?,?,?"),
       {"axes_are_points", "left_handed"},
       {},
       {"origin_x_mm", "origin_y_mm", "origin_z_mm", "x_axis_x", "x_axis_y", "x_axis_z", "y_axis_x",
        "y_axis_y", "y_axis_z"}},
      {"screen_points",
       COLOCATE_TABLE_SQL("screen_points", COLOCATE_SCREEN_COLUMNS, "?,?,?, ?, ?,?,?, ?,?"),
       {"point_index"},
       {},
       {"phantom_x_mm", "phantom_y_mm", "phantom_z_mm", "screen_x_mm", "screen_y_mm"}},
  };
  return tables;
}

template <std::size_t N>
void Append(std::vector<double>& out, const std::array<double, N>& values) {
  out.insert(out.end(), values.begin(), values.end());
}

void Append(std::vector<double>& out, const PoseRecord& pose) {
  Append(out, pose.p_mm);
  Append(out, pose.q_wxyz);
}

// Reads values from a row in the order they were appended.
struct RealCursor {
  const std::vector<double>& reals;
  std::size_t next = 0;
  template <std::size_t N>
  void Take(std::array<double, N>& out) {
    for (auto& v : out) v = reals.at(next++);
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
      row.ints = {s.grid};
      Append(row.reals, s.q_mm);
      Append(row.reals, s.psi_rad);
    }
    void operator()(const TrackerLinkSample& s) const {
      Append(row.reals, s.X_phantom_stylus);
      Append(row.reals, s.X_transmitter_receiver);
    }
    void operator()(const PivotPose& s) const { Append(row.reals, s.X_transmitter_receiver); }
    void operator()(const TouchPoint& s) const {
      Append(row.reals, s.X_transmitter_receiver);
      Append(row.reals, s.p_touched_mm);
    }
    void operator()(const EyeAlignment& s) const {
      row.texts = {ToString(s.eye)};
      Append(row.reals, s.X_frame_head);
      Append(row.reals, s.p_marker_mm);
      Append(row.reals, s.p_tip_mm);
    }
    void operator()(const WorldPoints& s) const {
      row.ints = {s.axes_are_points ? 1 : 0, s.left_handed ? 1 : 0};
      Append(row.reals, s.p_origin_mm);
      Append(row.reals, s.x_axis);
      Append(row.reals, s.y_axis);
    }
    void operator()(const ScreenPoint& s) const {
      row.ints = {s.index};
      Append(row.reals, s.p_phantom_mm);
      Append(row.reals, s.p_screen_mm);
    }
  };
  row.reals.reserve(16);
  std::visit(Visitor{row}, m);
  return row;
}

Measurement FromRow(MeasurementKind kind, const MeasurementRow& row) {
  RealCursor r{row.reals};
  switch (kind) {
    case MeasurementKind::kPhantomGrid: {
      PhantomGridSample s;
      s.grid = row.ints.at(0);
      r.Take(s.q_mm);
      r.Take(s.psi_rad);
      return s;
    }
    case MeasurementKind::kTrackerLink: {
      TrackerLinkSample s;
      r.Take(s.X_phantom_stylus);
      r.Take(s.X_transmitter_receiver);
      return s;
    }
    case MeasurementKind::kPivot: {
      PivotPose s;
      r.Take(s.X_transmitter_receiver);
      return s;
    }
    case MeasurementKind::kTouch: {
      TouchPoint s;
      r.Take(s.X_transmitter_receiver);
      r.Take(s.p_touched_mm);
      return s;
    }
    case MeasurementKind::kEyeAlignment: {
      EyeAlignment s;
      s.eye = ParseEye(row.texts.at(0), "eye_alignments.eye");
      r.Take(s.X_frame_head);
      r.Take(s.p_marker_mm);
      r.Take(s.p_tip_mm);
      return s;
    }
    case MeasurementKind::kWorld: {
      WorldPoints s;
      s.axes_are_points = row.ints.at(0) != 0;
      s.left_handed = row.ints.at(1) != 0;
      r.Take(s.p_origin_mm);
      r.Take(s.x_axis);
      r.Take(s.y_axis);
      return s;
    }
    case MeasurementKind::kScreen: {
      ScreenPoint s;
      s.index = row.ints.at(0);
      r.Take(s.p_phantom_mm);
      r.Take(s.p_screen_mm);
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
  for (const auto v : row.ints) statement.Bind(index++, v);
  for (const auto& v : row.texts) statement.Bind(index++, std::string_view(v));
  for (const auto v : row.reals) statement.Bind(index++, v);
}

MeasurementRow ReadRow(const Statement& statement, MeasurementKind kind, int first) {
  const MeasurementTable& table = TableOf(kind);
  MeasurementRow row;
  int column = first;
  for (std::size_t i = 0; i < table.int_columns.size(); ++i) {
    row.ints.push_back(statement.Int(column++));
  }
  for (std::size_t i = 0; i < table.text_columns.size(); ++i) {
    row.texts.push_back(statement.Text(column++));
  }
  for (std::size_t i = 0; i < table.real_columns.size(); ++i) {
    row.reals.push_back(statement.Real(column++));
  }
  return row;
}

std::string DescribeDifference(MeasurementKind kind, const MeasurementRow& stored,
                               const MeasurementRow& received) {
  const MeasurementTable& table = TableOf(kind);
  std::ostringstream out;
  out.precision(17);
  for (std::size_t i = 0; i < stored.ints.size(); ++i) {
    if (stored.ints[i] != received.ints.at(i)) {
      out << table.int_columns[i] << ": stored " << stored.ints[i] << ", received "
          << received.ints[i];
      return out.str();
    }
  }
  for (std::size_t i = 0; i < stored.texts.size(); ++i) {
    if (stored.texts[i] != received.texts.at(i)) {
      out << table.text_columns[i] << ": stored '" << stored.texts[i] << "', received '"
          << received.texts[i] << "'";
      return out.str();
    }
  }
  for (std::size_t i = 0; i < stored.reals.size(); ++i) {
    if (stored.reals[i] != received.reals.at(i)) {
      out << table.real_columns[i] << ": stored " << stored.reals[i] << ", received "
          << received.reals[i];
      return out.str();
    }
  }
  return "no difference";
}

}  // namespace colocate::storage::detail
