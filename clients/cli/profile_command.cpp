// `colocate profile get`: fetches a user's calibration profile for an application from the
// Colocate server's published state, as a workbench application receives it.
#include <iostream>
#include <nlohmann/json.hpp>

#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/lib/profile_subscription.hpp"
#include "clients/lib/status_names.hpp"
#include "idl/cli/args.hpp"

namespace colocate::cli {
namespace {

const char* kGetUsage =
    "colocate profile get --user U --app A [--json] [--domain N] [--timeout-s T]\n"
    "       [--profiles FILE]";

nlohmann::json Vector3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json ProfileToJson(const client::Profile& p) {
  auto eye = [](const std::optional<client::EyeOffset>& e) -> nlohmann::json {
    if (!e) return nullptr;
    return {{"p_receiver_eye_mm", Vector3(e->p_receiver_eye)},
            {"stddev_mm", Vector3(e->stddev_mm)},
            {"result_id", e->result_id}};
  };
  nlohmann::json out = {{"user", p.user},
                        {"application", p.application},
                        {"workbench", p.workbench},
                        {"left_eye", eye(p.left_eye)},
                        {"right_eye", eye(p.right_eye)},
                        {"revision", p.revision},
                        {"updated_us", p.updated_us}};
  if (p.X_receiver_head) {
    const Eigen::Quaterniond q(p.X_receiver_head->linear());
    out["X_receiver_head"] = {{"p_mm", Vector3(p.X_receiver_head->translation())},
                              {"q_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
  } else {
    out["X_receiver_head"] = nullptr;
  }
  out["eye_separation_mm"] = p.eye_separation_mm ? nlohmann::json(*p.eye_separation_mm) : nullptr;
  nlohmann::json hotspots = nlohmann::json::array();
  for (const auto& h : p.hotspots) {
    hotspots.push_back({{"tool", h.tool},
                        {"method", client::ResultKindName(h.method)},
                        {"p_receiver_tip_mm", Vector3(h.p_receiver_tip)},
                        {"stddev_mm", Vector3(h.stddev_mm)},
                        {"result_id", h.result_id}});
  }
  out["hotspots"] = hotspots;
  if (p.world_frame) {
    const Eigen::Matrix3d R = p.world_frame->X_screen_local.linear();
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({R(r, 0), R(r, 1), R(r, 2)});
    out["world_frame"] = {
        {"p_screen_origin_mm", Vector3(p.world_frame->X_screen_local.translation())},
        {"R_screen_local", rows},
        {"left_handed", p.world_frame->left_handed},
        {"result_id", p.world_frame->result_id}};
  } else {
    out["world_frame"] = nullptr;
  }
  nlohmann::json results = nlohmann::json::array();
  for (const auto& r : p.results) {
    results.push_back({{"kind", client::ResultKindName(r.kind)},
                       {"eye", r.eye ? nlohmann::json(client::EyeName(*r.eye)) : nullptr},
                       {"source", client::ScopeName(r.source)},
                       {"result_id", r.result_id},
                       {"created_us", r.created_us}});
  }
  out["results"] = results;
  if (p.predicted_colocation) {
    const client::PredictedColocation& c = *p.predicted_colocation;
    out["predicted_colocation"] = {{"rms_mm", c.rms_mm},
                                   {"p95_mm", c.p95_mm},
                                   {"phantom_mm", c.phantom_mm},
                                   {"screen_mm", c.screen_mm},
                                   {"tracker_mm", c.tracker_mm},
                                   {"eyes_mm", c.eyes_mm},
                                   {"projector_mm", c.projector_mm}};
  } else {
    out["predicted_colocation"] = nullptr;
    out["predicted_colocation_missing"] = p.predicted_colocation_missing;
  }
  return out;
}

int Get(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"user", "U", "the user"},
      {"app", "A", "the application (omit for the user's application-independent profile)"},
      {"json", "", "print the profile as JSON"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(
          args, kGetUsage,
          "Prints a user's profile for an application as the server publishes it: eye offsets\n"
          "(head receiver frame), head frame and eye separation, hotspots, the application's\n"
          "world frame (screen frame) and which stored result fills each slot. An application\n"
          "without results of its own for this user gets the user's application-independent\n"
          "profile (\"application\": \"\"). Without --workbench it reads whichever workbench's\n"
          "server publishes on the domain and partition; two (they publish the same keys): an\n"
          "error naming both, so name one. Exit code 1 when no profile exists.",
          specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const std::string user = args.Required("user");
  const std::string app = args.Get("app", "");
  const auto timeout = TimeoutFrom(args);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  client::Connection connection(ConnectionOptionsFrom(args, "profile"));
  // Without --workbench: whichever one workbench's server publishes (two: an error naming them).
  client::ProfileSubscription subscription(connection, user, app, {},
                                           args.Has("workbench") ? WorkbenchFrom(args) : "");
  if (!subscription.WaitForServer(timeout)) {
    throw client::NoServerError(connection.domain_id(), timeout);
  }
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      deadline - std::chrono::steady_clock::now());
  const auto profile = subscription.WaitFor(std::max(left, std::chrono::milliseconds(0)));
  if (!profile) {
    std::cerr << "colocate profile get: the server on domain " << connection.domain_id()
              << " publishes no profile for user '" << user << "'"
              << (app.empty() ? ""
                              : " (application '" + app + "', nor an application-independent one)")
              << (args.Has("workbench") ? " on workbench '" + WorkbenchFrom(args) + "'" : "")
              << (subscription.rejected_messages() > 0
                      ? "; a malformed one was refused: " + subscription.last_error()
                  : subscription.last_error().empty()
                      ? std::string()
                      : "; " + subscription.last_error() + " (--workbench)")
              << "\n";
    return 1;
  }
  if (args.Has("json")) {
    std::cout << ProfileToJson(*profile).dump(2) << "\n";
  } else {
    std::cout << profile->ToString();
  }
  return 0;
}

}  // namespace

int RunProfileCommand(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << "usage: colocate profile get [options]   (--help after the subcommand)\n\n"
                 "  get  a user's profile for an application, from the server over DDS\n";
    if (args.empty()) throw UsageError("a subcommand is required");
    return 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "get") return Get(rest);
  throw UsageError("unknown subcommand '" + args[0] + "' (get)");
}

}  // namespace colocate::cli
