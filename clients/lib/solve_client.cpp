#include "clients/lib/solve_client.hpp"

#include <sstream>

#include "clients/lib/status_names.hpp"
#include "idl/wire/wire.hpp"

namespace colocate::client {

std::string SolveOutcome::ToString() const {
  std::ostringstream out;
  if (!ok()) {
    out << "refused (" << StatusName(status) << "): " << message << "\n";
    return out.str();
  }
  out << "result " << result_id << " " << LifecycleName(lifecycle);
  if (!lifecycle_reason.empty()) out << ": " << lifecycle_reason;
  out << "\n";
  if (!message.empty()) out << "  " << message << "\n";
  for (const auto& [name, value] : metrics) out << "  " << name << " = " << value << "\n";
  for (const auto& w : warnings) out << "  warning: " << w << "\n";
  out << "  solved in " << static_cast<double>(solve_duration_us) / 1000.0 << " ms\n";
  return out.str();
}

SolveClient::SolveClient(Connection& connection)
    : connection_(connection), solve_(connection.participant(), connection.client_id()) {}

SolveOutcome SolveClient::Solve(const SolveSpec& spec, std::chrono::milliseconds timeout) {
  if (spec.sessions.empty() || spec.sessions.size() > wire::kMaxSolveSessions) {
    throw std::invalid_argument("sessions: 1.." + std::to_string(wire::kMaxSolveSessions) +
                                " sessions are needed, got " +
                                std::to_string(spec.sessions.size()));
  }
  for (std::size_t i = 0; i < spec.sessions.size(); ++i) {
    wire::CheckName(spec.sessions[i], "sessions[" + std::to_string(i) + "]");
  }
  wire::CheckName(spec.workbench, "workbench");
  wire::CheckName(spec.user, "user", /*allow_empty=*/true);
  wire::CheckName(spec.application, "application", /*allow_empty=*/true);
  wire::CheckText(spec.model_json, "model_json", wire::kMaxJsonChars);
  wire::CheckText(spec.options_json, "options_json", wire::kMaxJsonChars);
  SolveRequest request;
  request.kind(wire::ToWire(spec.kind));
  request.sessions(spec.sessions);
  request.workbench(spec.workbench);
  request.user(spec.user);
  request.application(spec.application);
  request.mode(spec.mode);
  request.model_json(spec.model_json);
  request.options_json(spec.options_json);
  request.requested_by(spec.requested_by.empty() ? connection_.client_id() : spec.requested_by);

  const auto deadline = std::chrono::steady_clock::now() + timeout;
  if (!solve_.WaitForServer(timeout)) throw NoServerError(connection_.domain_id(), timeout);
  const auto id = solve_.Send(std::move(request));
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      deadline - std::chrono::steady_clock::now());
  const auto reply = solve_.Wait(id, std::max(left, std::chrono::milliseconds(0)));
  if (!reply) {
    throw RequestTimeoutError("the Colocate server on domain " +
                              std::to_string(connection_.domain_id()) + " serving workbench '" +
                              spec.workbench + "' did not answer the solve within " +
                              FormatSeconds(timeout) +
                              " s (a server of another workbench does not answer: is the "
                              "workbench right?)");
  }
  SolveOutcome out;
  out.status = reply->status();
  out.message = reply->message();
  out.result_id = reply->result_id();
  out.lifecycle = reply->lifecycle();
  out.lifecycle_reason = reply->lifecycle_reason();
  for (const auto& m : reply->metrics()) out.metrics.emplace_back(m.name(), m.value());
  out.warnings = reply->warnings();
  out.estimate_json = reply->estimate_json();
  out.solve_duration_us = reply->solve_duration_us();
  return out;
}

}  // namespace colocate::client
