// `colocate world frame`: an application's local reference frame (paper section 4.4).
#include <cmath>
#include <iostream>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/acceptance.hpp"
#include "calib/registration/residual_tests.hpp"
#include "calib/registration/world_frame.hpp"
#include "clients/cli/acceptance_output.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/result_output.hpp"
#include "clients/io/json_file.hpp"
#include "clients/io/registration/registration_json.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

Eigen::Vector3d ParseVector3(const std::string& text, const std::string& name) {
  const std::vector<double> v = ParseNumberList(text, 3, "--" + name);
  return {v[0], v[1], v[2]};
}

// The definitions given: --origin, --x-axis and --y-axis each once, or each the same number of
// times (repeated touches of one frame, combined as the server combines repeated samples).
std::vector<calib::WorldFrameDefinition> DefinitionsFrom(const Args& args) {
  for (const char* name : {"origin", "x-axis", "y-axis"}) args.Required(name);
  const std::vector<std::string> origins = args.All("origin");
  const std::vector<std::string> xs = args.All("x-axis");
  const std::vector<std::string> ys = args.All("y-axis");
  if (xs.size() != origins.size() || ys.size() != origins.size()) {
    throw UsageError("--origin, --x-axis and --y-axis must be given the same number of times (" +
                     std::to_string(origins.size()) + ", " + std::to_string(xs.size()) + ", " +
                     std::to_string(ys.size()) + ")");
  }
  std::vector<calib::WorldFrameDefinition> definitions;
  for (std::size_t i = 0; i < origins.size(); ++i) {
    definitions.push_back({ParseVector3(origins[i], "origin"), ParseVector3(xs[i], "x-axis"),
                           ParseVector3(ys[i], "y-axis")});
  }
  return definitions;
}

int Frame(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = {
      {"origin", "x,y,z",
       "origin of the local frame in the parent frame, mm (repeat with --x-axis and --y-axis "
       "for repeated definitions of one frame)",
       true},
      {"x-axis", "x,y,z", "direction of the local x axis (any length)", true},
      {"y-axis", "x,y,z", "direction of the local y axis; made perpendicular to x", true},
      {"left-handed", "", "z = -(x cross y) instead of x cross y"},
      {"parent", "NAME", "the frame the inputs are in (default screen)"},
      {"min-angle-deg", "DEG", "refuse axes closer to parallel than this (default 10)"},
      {"axis-points", "",
       "--x-axis and --y-axis are touched points on the axes, not directions (then they carry "
       "the touch noise too)"},
      {"phantom-tip-mm", "MM",
       "declared error of the calibrated PHANToM tip on a target, per axis (default 0.6)"},
      {"marker-mm", "MM", "declared error of a touched point's mark, per axis (default 0.3)"},
      {"max-point-stddev-mm", "MM",
       "accepted when the predicted error over the workspace (origin and 150 mm along each "
       "axis, 3D RMS) is at most this (default 3.0)"},
      {"out", "WORLD.json", "result: origin, unit axes, 4x4 matrix local -> parent"},
      JsonResultOption(),
  };
  const Args args(argv, specs);
  if (args.help()) {
    std::cout << FormatHelp(
        "colocate world frame --origin x,y,z --x-axis x,y,z --y-axis x,y,z [--left-handed] "
        "--out WORLD.json",
        "Defines an application's local frame L from its origin, the directions of two\n"
        "axes and the handedness (Gram-Schmidt: x as given, y made perpendicular to x).\n"
        "Repeated definitions (--origin, --x-axis, --y-axis each given N times) are combined\n"
        "as the server combines repeated samples: the mean origin, the sum of the unit axis\n"
        "directions. Accepted as the server would (calib/registration/acceptance.hpp):\n"
        "repeated origins' spread consistent with the declared touch noise (chi-square;\n"
        "--phantom-tip-mm, --marker-mm), the predicted error over the workspace at most\n"
        "--max-point-stddev-mm, y at most 10 deg from perpendicular to x as given and the\n"
        "origin within 1500 mm of the parent's; WORLD.json says\n"
        "\"lifecycle\": \"active\" or \"candidate\". Exit 0 active, 3 written as a candidate\n"
        "(reasons on stderr), 1 bad input, 2 usage.",
        specs);
    return 0;
  }
  if (!args.positional().empty()) {
    throw UsageError("unexpected argument '" + args.positional().front() + "'");
  }
  const std::vector<calib::WorldFrameDefinition> definitions = DefinitionsFrom(args);
  const std::string out_path = args.Required("out");
  calib::WorldFrameOptions options;
  options.min_axis_angle_rad = calib::DegToRad(args.Number("min-angle-deg", 10.0));
  calib::RegistrationAcceptanceLimits limits;
  limits.max_world_point_stddev_mm =
      args.Number("max-point-stddev-mm", limits.max_world_point_stddev_mm);
  if (!(limits.max_world_point_stddev_mm > 0.0)) {
    throw UsageError("--max-point-stddev-mm: must be a positive number of mm");
  }
  const calib::NoiseModel noise = TouchNoiseFromArgs(args);
  const bool axis_points = args.Has("axis-points");
  std::vector<calib::WorldFrameDefinition> given = definitions;
  if (axis_points) {
    for (auto& d : given) {
      d.x_direction_parent -= d.p_parent_origin;
      d.y_direction_parent -= d.p_parent_origin;
    }
  }
  // One definition is used as given (the axes' lengths do not matter to ComputeWorldFrame).
  const calib::CombinedWorldDefinition combined =
      given.size() == 1 ? calib::CombinedWorldDefinition{given.front(), 0.0, 1}
                        : calib::CombineWorldDefinitions(given);
  const calib::Handedness handedness =
      args.Has("left-handed") ? calib::Handedness::kLeft : calib::Handedness::kRight;
  const calib::WorldFrame frame = calib::ComputeWorldFrame(
      combined.definition.p_parent_origin, combined.definition.x_direction_parent,
      combined.definition.y_direction_parent, handedness, options);
  const Eigen::Matrix<double, 6, 6> covariance = calib::WorldFrameCovariance(
      given, axis_points, std::sqrt(calib::TouchedScreenPointVariance(noise)), handedness);
  io::Json json = estimates::WorldFrameToJson(frame, args.Get("parent", "screen"));
  json["sample_count"] = combined.count;
  json["origin_rms_mm"] = combined.origin_rms_mm;
  const calib::AcceptanceVerdict verdict =
      calib::AcceptWorldFrame(combined, frame, covariance, noise, limits);
  MarkLifecycle(json, verdict);
  io::WriteJsonFile(out_path, json);
  std::string report = frame.Report();
  if (combined.count > 1) {
    report += "  " + std::to_string(combined.count) + " definitions, origins " +
              calib::FormatAcceptanceFigure(combined.origin_rms_mm) + " mm RMS from their mean\n";
  }
  PrintResult(args, json, report, out_path);
  return ExitCodeFor(verdict);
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
