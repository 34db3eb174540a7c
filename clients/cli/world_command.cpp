// `colocate world frame`: an application's local reference frame (paper section 4.4).
#include <iostream>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/world_frame.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/result_output.hpp"
#include "clients/io/json_file.hpp"
#include "clients/io/registration/registration_json.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

Eigen::Vector3d RequiredVector3(const Args& args, const std::string& name) {
  const std::vector<double> v = ParseNumberList(args.Required(name), 3, "--" + name);
  return {v[0], v[1], v[2]};
}

int Frame(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"origin", "x,y,z", "origin of the local frame in the parent frame, mm"},
      {"x-axis", "x,y,z", "direction of the local x axis (any length)"},
      {"y-axis", "x,y,z", "direction of the local y axis; made perpendicular to x"},
      {"left-handed", "", "z = -(x cross y) instead of x cross y"},
      {"parent", "NAME", "the frame the inputs are in (default screen)"},
      {"min-angle-deg", "DEG", "refuse axes closer to parallel than this (default 10)"},
      {"out", "WORLD.json", "result: origin, unit axes, 4x4 matrix local -> parent"},
      JsonResultOption(),
  };
  const Args args(argv, specs);
  if (args.help()) {
    std::cout << FormatHelp(
        "colocate world frame --origin x,y,z --x-axis x,y,z --y-axis x,y,z [--left-handed] "
        "--out WORLD.json",
        "Defines an application's local frame L from its origin, the directions of two\n"
        "axes and the handedness (Gram-Schmidt: x as given, y made perpendicular to x).",
        specs);
    return 0;
  }
  if (!args.positional().empty()) {
    throw UsageError("unexpected argument '" + args.positional().front() + "'");
  }
  const Eigen::Vector3d origin = RequiredVector3(args, "origin");
  const Eigen::Vector3d x_axis = RequiredVector3(args, "x-axis");
  const Eigen::Vector3d y_axis = RequiredVector3(args, "y-axis");
  const std::string out_path = args.Required("out");
  calib::WorldFrameOptions options;
  options.min_axis_angle_rad = calib::DegToRad(args.Number("min-angle-deg", 10.0));
  const calib::WorldFrame frame = calib::ComputeWorldFrame(
      origin, x_axis, y_axis,
      args.Has("left-handed") ? calib::Handedness::kLeft : calib::Handedness::kRight, options);
  const io::Json json = estimates::WorldFrameToJson(frame, args.Get("parent", "screen"));
  io::WriteJsonFile(out_path, json);
  PrintResult(args, json, frame.Report(), out_path);
  return 0;
}

}  // namespace

int RunWorldCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << "usage: colocate world frame [options]   (--help after the subcommand)\n\n"
                 "  frame  local frame from origin, two axis directions and handedness\n";
    if (args.empty()) throw UsageError("a subcommand is required");
    return 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "frame") return Frame(rest);
  throw UsageError("unknown subcommand '" + args[0] + "' (frame)");
}

}  // namespace colocate::cli
