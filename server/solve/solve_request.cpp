// A SolveRequest as the server's job: every field checked before anything is read or solved.
#include "server/solve/solve_request.hpp"

#include <optional>

#include "idl/wire/wire.hpp"

namespace colocate::server {
namespace {

std::optional<std::string> OptionalName(const std::string& value, const std::string& field) {
  wire::CheckName(value, field, /*allow_empty=*/true);
  if (value.empty()) return std::nullopt;
  return value;
}

}  // namespace

SolveJob DecodeSolveRequest(const SolveRequest& request, const std::string& workbench) {
  SolveJob job;
  job.kind = wire::FromWire(request.kind(), "kind");
  if (request.sessions().empty()) throw wire::WireError("sessions", "at least one session");
  if (request.sessions().size() > wire::kMaxSolveSessions) {
    throw wire::WireError("sessions", std::to_string(request.sessions().size()) +
                                          " sessions, at most " +
                                          std::to_string(wire::kMaxSolveSessions));
  }
  for (std::size_t i = 0; i < request.sessions().size(); ++i) {
    wire::CheckName(request.sessions()[i], "sessions[" + std::to_string(i) + "]");
    job.sessions.push_back(request.sessions()[i]);
  }
  // Required: with two workbenches on one domain, a solve naming none would run on both.
  wire::CheckName(request.workbench(), "workbench");
  job.workbench = request.workbench();
  if (job.workbench != workbench) {
    throw wire::WireError("workbench", "this server serves workbench '" + workbench + "', not '" +
                                           job.workbench + "'");
  }
  job.user = OptionalName(request.user(), "user");
  job.application = OptionalName(request.application(), "application");
  switch (request.mode()) {
    case CALIBRATION_MODE_OFFSETS:
      job.mode = "offsets";
      break;
    case CALIBRATION_MODE_FULL:
      job.mode = "full";
      break;
    default:
      throw wire::WireError("mode", "unknown value " + std::to_string(request.mode()));
  }
  wire::CheckText(request.model_json(), "model_json", wire::kMaxJsonChars);
  wire::CheckText(request.options_json(), "options_json", wire::kMaxJsonChars);
  job.model_json = request.model_json();
  job.options_json = request.options_json();
  wire::CheckName(request.requested_by(), "requested_by", /*allow_empty=*/true);
  job.requested_by = request.requested_by().empty() ? request.client_id() : request.requested_by();
  return job;
}

}  // namespace colocate::server
