// `colocate state`: the device state a workbench's server publishes (PHANToM table, tracker
// registration and correction table, screen registration, projector linearisation), as an
// application receives it.
#include <iostream>
#include <nlohmann/json.hpp>

#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/lib/device_state_subscription.hpp"
#include "idl/cli/args.hpp"
#include "idl/estimates/estimate_json.hpp"

namespace colocate::cli {
namespace {

const char* kUsage =
    "colocate state [--json] [--workbench ID] [--domain N] [--timeout-s T] [--profiles FILE]";

nlohmann::json StateToJson(const client::DeviceCalibration& d) {
  nlohmann::json out = {
      {"workbench", d.workbench}, {"revision", d.revision}, {"updated_us", d.updated_us}};
  out["phantom"] = d.phantom
                       ? nlohmann::json{{"result_id", d.phantom_result_id},
                                        {"joint3_absolute",
                                         d.phantom->joint3 == calib::Joint3Convention::kAbsolute}}
                       : nlohmann::json(nullptr);
  out["tracker_registration"] =
      d.tracker_registration
          ? nlohmann::json{{"result_id", d.tracker_registration->result_id},
                           {"X_phantom_transmitter",
                            estimates::PoseToJson(d.tracker_registration->X_phantom_transmitter)},
                           {"X_stylus_receiver",
                            estimates::PoseToJson(d.tracker_registration->X_stylus_receiver)}}
          : nlohmann::json(nullptr);
  if (d.tracker_correction) {
    const calib::GridGeometry& g = d.tracker_correction->grid();
    out["tracker_correction"] = {{"result_id", d.tracker_correction_result_id},
                                 {"dims", {g.dims[0], g.dims[1], g.dims[2]}},
                                 {"spacing_mm", g.spacing_mm},
                                 {"continuous", d.tracker_correction->trust().continuous},
                                 {"margin_mm", d.tracker_correction->trust().margin_mm}};
  } else {
    out["tracker_correction"] = nullptr;
  }
  out["screen"] =
      d.screen
          ? nlohmann::json{{"result_id", d.screen->result_id},
                           {"X_screen_phantom", estimates::PoseToJson(d.screen->X_screen_phantom)},
                           {"width_mm", d.screen->width_mm},
                           {"height_mm", d.screen->height_mm}}
          : nlohmann::json(nullptr);
  out["projector"] =
      d.projector ? nlohmann::json{{"result_id", d.projector->result_id},
                                   {"polynomial_degree", d.projector->correction.polynomial_degree},
                                   {"leave_one_out_rms_mm", d.projector->rms_mm}}
                  : nlohmann::json(nullptr);
  return out;
}

}  // namespace

int RunStateCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"json", "", "print the device state as JSON"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, kUsage,
          "Prints the device state the workbench's server publishes, as an application\n"
          "receives and checks it: which result fills each device stage (PHANToM table,\n"
          "tracker registration and correction table, screen registration and size,\n"
          "projector linearisation). Exit code 1 when the server publishes none.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "state"));
  client::DeviceStateSubscription subscription(connection, WorkbenchFrom(args));
  const auto state = subscription.WaitFor(timeout);
  if (!state) {
    std::cerr << "colocate state: no device state for workbench '" << WorkbenchFrom(args)
              << "' on domain " << connection.domain_id() << " within the timeout"
              << (subscription.rejected_messages() > 0
                      ? "; a malformed one was refused: " + subscription.last_error()
                      : std::string())
              << "\n";
    return 1;
  }
  if (args.Has("json")) {
    std::cout << StateToJson(*state).dump(2) << "\n";
  } else {
    std::cout << state->ToString();
  }
  return 0;
}

}  // namespace colocate::cli
