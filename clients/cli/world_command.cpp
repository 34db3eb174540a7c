// `colocate world frame`: an application's local reference frame (paper section 4.4).
#include <iostream>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/acceptance.hpp"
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
      {"max-origin-rms-mm", "MM",
       "accepted when repeated origins lie within this RMS distance of their mean (default "
       "2.0)"},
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
        "directions. Accepted as the server would: the origins' RMS distance from their mean\n"
        "at most --max-origin-rms-mm (one definition is taken as given); WORLD.json says\n"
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
  limits.max_world_origin_rms_mm = args.Number("max-origin-rms-mm", limits.max_world_origin_rms_mm);
  if (!(limits.max_world_origin_rms_mm > 0.0)) {
    throw UsageError("--max-origin-rms-mm: must be a positive number of mm");
  }
  // One definition is used as given (the axes' lengths do not matter to ComputeWorldFrame).
  const calib::CombinedWorldDefinition combined =
      definitions.size() == 1 ? calib::CombinedWorldDefinition{definitions.front(), 0.0, 1}
                              : calib::CombineWorldDefinitions(definitions);
  const calib::WorldFrame frame = calib::ComputeWorldFrame(
      combined.definition.p_parent_origin, combined.definition.x_direction_parent,
      combined.definition.y_direction_parent,
      args.Has("left-handed") ? calib::Handedness::kLeft : calib::Handedness::kRight, options);
  io::Json json = estimates::WorldFrameToJson(frame, args.Get("parent", "screen"));
  json["sample_count"] = combined.count;
  json["origin_rms_mm"] = combined.origin_rms_mm;
  const calib::AcceptanceVerdict verdict = calib::AcceptWorldFrame(combined, limits);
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
