// `colocate projector warp`: the projector's linearisation (paper 4.1) exported as a warp grid,
// for a renderer or a projector's own warping engine that takes node positions rather than the
// correction's formula. From the server's published device state, or offline from the file
// `colocate screen linearize` writes.
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/json_file.hpp"
#include "clients/lib/apply.hpp"
#include "clients/lib/device_state_subscription.hpp"
#include "idl/cli/args.hpp"
#include "idl/estimates/registration_estimates.hpp"

namespace colocate::cli {
namespace {

const char* kWarpUsage =
    "colocate projector warp --out WARP.csv [--correction LINEARIZATION.json]\n"
    "       [--columns N] [--rows M] [--width-mm W --height-mm H] [--width-px W --height-px H]\n"
    "       [--domain N] [--timeout-s T] [--profiles FILE]";

const char* kWarpDescription =
    "Writes the projector's linearisation as a warp grid: for columns x rows nodes spread\n"
    "evenly over the screen (corners included), where each node is meant to appear and where\n"
    "to draw it so that it does. WARP.csv (one row per node, rows bottom to top, columns left\n"
    "to right within a row):\n"
    "  column,row          the node's indices, 0-based (column left to right, row bottom up)\n"
    "  ix_mm,iy_mm         where it is meant to appear (screen frame: centre, x right, y up)\n"
    "  cx_mm,cy_mm         where to draw it (the correction applied)\n"
    "  u_px,v_px           with --width-px/--height-px: cx,cy in pixels of an image filling\n"
    "                      the screen (origin at its upper left corner, v down)\n"
    "Between nodes a renderer interpolates (bilinearly); the correction is smooth (projective\n"
    "map and a low-degree polynomial), so 33 x 25 nodes over a 1.2 m screen are within a few\n"
    "hundredths of a millimetre of it. The correction is the active projector result the\n"
    "server publishes, or --correction (a `colocate screen linearize` file, offline). The\n"
    "screen size is --width-mm/--height-mm, else the published screen registration's.";

int PositiveCount(const Args& args, const std::string& name, long fallback) {
  const long value = args.Integer(name, fallback);
  if (value < 2 || value > 10000) throw UsageError("--" + name + ": expected 2..10000");
  return static_cast<int>(value);
}

std::string Cell(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", v);
  return text;
}

// The device calibration the grid is computed from: the correction and the screen's size.
client::DeviceCalibration WarpSource(const Args& args) {
  client::DeviceCalibration device;
  if (const auto file = args.Optional("correction")) {
    device.workbench = "(offline)";
    client::ProjectorCalibration projector;
    projector.correction = estimates::ProjectorCorrectionFromJson(io::ReadJsonFile(*file), *file);
    device.projector = projector;
  } else {
    const auto timeout = TimeoutFrom(args);
    client::Connection connection(ConnectionOptionsFrom(args, "projector"));
    client::DeviceStateSubscription devices(connection, WorkbenchFrom(args));
    const auto published = devices.WaitFor(timeout);
    if (!published) {
      throw std::runtime_error("the server publishes no device state for workbench '" +
                               WorkbenchFrom(args) + "'");
    }
    device = *published;
    if (!device.projector) {
      throw std::runtime_error("workbench '" + device.workbench +
                               "' has no projector linearisation: colocate record --kind "
                               "projector-grid, then colocate solve --kind projector");
    }
  }
  if (const auto size = OptionalPositivePair(args, "width-mm", "height-mm")) {
    client::ScreenCalibration screen;
    screen.width_mm = size->first;
    screen.height_mm = size->second;
    if (device.screen) screen.X_screen_phantom = device.screen->X_screen_phantom;
    device.screen = screen;
  }
  if (!device.screen) {
    throw UsageError(
        "the screen's size is unknown: give --width-mm and --height-mm" +
        std::string(args.Has("correction") ? "" : " (the workbench has no screen registration)"));
  }
  return device;
}

int Warp(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"out", "WARP.csv", "where to write the grid (written atomically)"},
      {"correction", "LINEARIZATION.json",
       "offline: the correction `colocate screen linearize` wrote (default: the server's)"},
      {"columns", "N", "nodes across, 2..10000 (default 33)"},
      {"rows", "M", "nodes up, 2..10000 (default 25)"},
      {"width-mm", "W", "the screen's width (default: the published screen registration's)"},
      {"height-mm", "H", "the screen's height"},
      {"width-px", "W", "the image's width in pixels: adds u_px,v_px"},
      {"height-px", "H", "the image's height in pixels"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args, kWarpUsage, kWarpDescription, specs)) return 0;
  RequireNoPositional(args);
  const std::string out_path = args.Required("out");
  const int columns = PositiveCount(args, "columns", 33);
  const int rows = PositiveCount(args, "rows", 25);
  const bool has_px = args.Has("width-px") || args.Has("height-px");
  if (has_px && !(args.Has("width-px") && args.Has("height-px"))) {
    throw UsageError("--width-px and --height-px go together");
  }
  const long width_px = args.Integer("width-px", 0), height_px = args.Integer("height-px", 0);
  if (has_px && (width_px < 1 || height_px < 1 || width_px > 1'000'000 || height_px > 1'000'000)) {
    throw UsageError("--width-px and --height-px: expected 1..1000000 pixels");
  }
  const client::DeviceCalibration device = WarpSource(args);

  std::vector<std::string> header = {"column", "row", "ix_mm", "iy_mm", "cx_mm", "cy_mm"};
  if (has_px) header.insert(header.end(), {"u_px", "v_px"});
  io::CsvWriter writer(header);
  const double width_mm = device.screen->width_mm, height_mm = device.screen->height_mm;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < columns; ++i) {
      const Eigen::Vector2d intended((static_cast<double>(i) / (columns - 1) - 0.5) * width_mm,
                                     (static_cast<double>(j) / (rows - 1) - 0.5) * height_mm);
      const Eigen::Vector2d commanded =
          client::PredistortForProjector(device, intended).p_screen_commanded_mm;
      std::vector<std::string> cells = {std::to_string(i),   std::to_string(j),
                                        Cell(intended.x()),  Cell(intended.y()),
                                        Cell(commanded.x()), Cell(commanded.y())};
      if (has_px) {
        const Eigen::Vector2d px = client::ScreenToPixel(
            device, commanded, static_cast<int>(width_px), static_cast<int>(height_px));
        cells.push_back(Cell(px.x()));
        cells.push_back(Cell(px.y()));
      }
      writer.AddTextRow(cells);
    }
  }
  writer.WriteFile(out_path);
  std::cout << "wrote " << out_path << ": " << columns << " x " << rows << " nodes over "
            << width_mm << " x " << height_mm << " mm"
            << (device.projector->result_id != 0
                    ? " (projector result " + std::to_string(device.projector->result_id) + ")"
                    : std::string())
            << "\n";
  return 0;
}

}  // namespace

int RunProjectorCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << "usage: colocate projector warp [options]   (--help after the subcommand)\n\n"
                 "  warp  the projector's linearisation as a grid of node positions (CSV)\n";
    if (args.empty()) throw UsageError("a subcommand is required");
    return 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "warp") return Warp(rest);
  throw UsageError("unknown subcommand '" + args[0] + "' (warp)");
}

}  // namespace colocate::cli
