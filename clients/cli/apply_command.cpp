// `colocate apply`: runs rows of raw readings (head receiver, PHANToM joints, tracked tool)
// through the whole calibration chain as the server publishes it, into the screen frame or an
// application's world frame: what a workbench application draws with.
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/tracker/tracker_files.hpp"
#include "clients/lib/apply.hpp"
#include "clients/lib/device_state_subscription.hpp"
#include "clients/lib/profile_subscription.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

const char* kUsage =
    "colocate apply --user U --app A --readings IN.csv --out OUT.csv [--frame screen|world]\n"
    "       [--tool NAME] [--refuse-stale] [--domain N] [--timeout-s T] [--profiles FILE]";

const std::vector<std::string> kOutputColumns = {
    "left_eye_x_mm", "left_eye_y_mm", "left_eye_z_mm", "right_eye_x_mm", "right_eye_y_mm",
    "right_eye_z_mm", "phantom_tip_x_mm", "phantom_tip_y_mm", "phantom_tip_z_mm", "tool_tip_x_mm",
    "tool_tip_y_mm", "tool_tip_z_mm", "head_in_table", "tool_in_table",
    // Appended after the columns, so that their positions stay as they were.
    "head_predicted_error_mm", "tool_predicted_error_mm"};

// Whether row `row` carries the input whose columns are `columns`: all present and non-empty.
// Some but not all filled is an error naming the line.
bool RowHas(const io::CsvTable& table, std::size_t row, const std::vector<std::string>& columns) {
  std::size_t filled = 0;
  for (const auto& c : columns) {
    if (table.HasColumn(c) && !table.Text(row, c).empty()) ++filled;
  }
  if (filled != 0 && filled != columns.size()) {
    throw std::runtime_error(table.Where(row) + ": " + std::to_string(filled) + " of the " +
                             std::to_string(columns.size()) + " columns " + columns.front() + ".." +
                             columns.back() + " are filled: give all or none");
  }
  return filled == columns.size();
}

std::string Cell(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", v);
  return text;
}

// A predicted error cell: empty when the table predicts none (no table, or a legacy one).
std::string ErrorCell(double predicted_error_mm) {
  return std::isfinite(predicted_error_mm) ? Cell(predicted_error_mm) : std::string();
}

void PutPoint(std::vector<std::string>& cells, std::size_t first,
              const std::optional<Eigen::Vector3d>& p) {
  if (!p) return;
  for (int a = 0; a < 3; ++a) cells[first + a] = Cell((*p)[a]);
}

// The tool whose hotspot the tool_* readings carry: --tool, or the profile's only hotspot.
const client::Hotspot& ToolOf(const client::Profile& profile, const Args& args) {
  if (args.Has("tool")) {
    const client::Hotspot* hotspot = profile.FindHotspot(args.Get("tool", ""));
    if (hotspot == nullptr) {
      throw std::invalid_argument("--tool: user '" + profile.user + "' has no hotspot for tool '" +
                                  args.Get("tool", "") + "'");
    }
    return *hotspot;
  }
  if (profile.hotspots.size() != 1) {
    throw std::invalid_argument("--tool: the readings have tool_* columns and the profile has " +
                                std::to_string(profile.hotspots.size()) +
                                " hotspots: name the tool");
  }
  return profile.hotspots.front();
}

int Apply(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"user", "U", "the user whose eyes and hotspots to use"},
      {"app", "A", "the application (its world frame; omit for the user's own profile)"},
      {"readings", "IN.csv", "rows of raw readings (head_*, psi1_rad..psi6_rad, tool_*)"},
      {"out", "OUT.csv", "where to write the chained positions (written atomically)"},
      {"frame", "screen|world", "the output frame (default screen; world: the application's)"},
      {"tool", "NAME", "the tool of the tool_* readings (default: the profile's only hotspot)"},
      {"refuse-stale", "",
       "exit 3 without writing when the user's profile holds a stale result (the device "
       "state's staleness: colocate chain)"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, kUsage,
          "For each row of IN.csv, from whichever readings it has, writes to OUT.csv:\n"
          "  head_x_mm..head_qz (the head receiver as the tracker reports it, transmitter frame)\n"
          "    -> left_eye_x_mm..right_eye_z_mm, head_in_table (1 inside the sampled regions\n"
          "       and their margin) and head_predicted_error_mm (the correction table's predicted\n"
          "       position error of the head receiver; empty without a table that predicts it)\n"
          "  psi1_rad..psi6_rad (the PHANToM's joint readings as the device reports them)\n"
          "    -> phantom_tip_x_mm..phantom_tip_z_mm\n"
          "  tool_x_mm..tool_qz (a tracked tool's receiver as the tracker reports it)\n"
          "    -> tool_tip_x_mm..tool_tip_z_mm, tool_in_table and tool_predicted_error_mm\n"
          "in the screen frame (mm; x right, y up, z toward the viewer) or the application's\n"
          "world frame. Every output column is always present; a row without an input leaves\n"
          "those cells empty; input columns are not echoed. The chain is the one the server\n"
          "publishes: the PHANToM table, the tracker registration and correction table, the\n"
          "screen registration (device state) and the user's eyes and hotspots (profile).\n"
          "Exit codes: 0 written, 1 an error (a missing stage is named), 3 --refuse-stale and a\n"
          "stale result.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string user = args.Required("user");
  const std::string app = args.Get("app", "");
  const std::string frame = args.Get("frame", "screen");
  if (frame != "screen" && frame != "world") {
    throw UsageError("--frame: expected screen or world, got '" + frame + "'");
  }
  const io::CsvTable table = io::CsvTable::ReadFile(args.Required("readings"));
  const std::string out_path = args.Required("out");

  const auto timeout = TimeoutFrom(args);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto left = [&] {
    return std::max(std::chrono::milliseconds(0),
                    std::chrono::duration_cast<std::chrono::milliseconds>(
                        deadline - std::chrono::steady_clock::now()));
  };
  client::Connection connection(ConnectionOptionsFrom(args, "apply"));
  client::ProfileSubscription profiles(connection, user, app, {}, WorkbenchFrom(args));
  client::DeviceStateSubscription devices(connection, WorkbenchFrom(args));
  if (!profiles.WaitForServer(timeout))
    throw client::NoServerError(connection.domain_id(), timeout);
  const auto profile = profiles.WaitFor(left());
  if (!profile) {
    std::cerr << "colocate apply: the server publishes no profile for user '" << user << "'\n";
    return 1;
  }
  const auto device = devices.WaitFor(left());
  if (!device) {
    std::cerr << "colocate apply: the server publishes no device state for workbench '"
              << WorkbenchFrom(args) << "'\n";
    return 1;
  }
  if (profile->HasStale()) {
    std::cerr << "colocate apply: " << (args.Has("refuse-stale") ? "" : "warning: ")
              << "the profile of user '" << user
              << "' holds a result computed with an upstream result that is no longer active "
                 "(colocate chain shows which; colocate rederive re-solves it)\n";
    if (args.Has("refuse-stale")) return 3;
  }
  if (frame == "world" && !profile->world_frame) {
    throw std::invalid_argument("--frame world: application '" + app +
                                "' has no world frame for user '" + user + "'");
  }
  auto to_frame = [&](const Eigen::Vector3d& p_screen) {
    return frame == "world" ? client::ScreenToLocal(*profile->world_frame, p_screen) : p_screen;
  };

  const std::vector<std::string> head = io::PoseColumnNames("head_"),
                                 tool = io::PoseColumnNames("tool_"),
                                 joints = io::JointColumnNames();
  // The tool is resolved at its first reading, once: a file whose tool cells are all empty needs
  // no hotspot, and a bad --tool is reported as such, not as a line's error.
  const client::Hotspot* tool_hotspot = nullptr;
  io::CsvWriter writer(kOutputColumns);
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    std::vector<std::string> cells(kOutputColumns.size());
    const bool has_tool = RowHas(table, r, tool);
    if (has_tool && tool_hotspot == nullptr) tool_hotspot = &ToolOf(*profile, args);
    try {
      if (RowHas(table, r, head)) {
        const client::ScreenEyes eyes =
            client::EyesInScreen(*profile, *device, io::ReadPoseColumns(table, r, "head_"));
        if (eyes.p_screen_left_eye) PutPoint(cells, 0, to_frame(*eyes.p_screen_left_eye));
        if (eyes.p_screen_right_eye) PutPoint(cells, 3, to_frame(*eyes.p_screen_right_eye));
        // (An eye the user has not calibrated leaves its cells empty.)
        cells[12] = eyes.in_table ? "1" : "0";
        cells[14] = ErrorCell(eyes.predicted_error_mm);
      }
      if (RowHas(table, r, joints)) {
        PutPoint(cells, 6,
                 to_frame(client::PhantomTipInScreen(*device, io::ReadJointColumns(table, r))));
      }
      if (has_tool) {
        const client::ScreenToolTip tip =
            client::ToolTipInScreen(*tool_hotspot, *device, io::ReadPoseColumns(table, r, "tool_"));
        PutPoint(cells, 9, to_frame(tip.p_screen_tip));
        cells[13] = tip.in_table ? "1" : "0";
        cells[15] = ErrorCell(tip.predicted_error_mm);
      }
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(table.Where(r) + ": " + e.what());
    }
    writer.AddTextRow(cells);
  }
  io::WriteFileAtomically(out_path, writer.ToString());
  std::cerr << "colocate apply: " << table.row_count() << " rows -> " << out_path << " (" << frame
            << " frame)\n";
  return 0;
}

}  // namespace

int RunApplyCommand(const std::vector<std::string>& args) { return Apply(args); }

}  // namespace colocate::cli
