#pragma once

#include <string>

#include "idl/colocate.h"
#include "server/solve/solve.hpp"

// The outside bytes of a solve: a SolveRequest as it reaches the server, checked into a job.
// Apart from the server's DDS (server/core) so a fuzz target can call it
// (tests/fuzz/wire_messages_fuzz.cpp); the options text is parsed later, by each kind's solve
// (solve_support.hpp JobOptions).
namespace colocate::server {

// The job of `request` for the server of `workbench`. Throws wire::WireError naming the field:
// an unknown kind or mode, no session or more than wire::kMaxSolveSessions, a bad name (sessions,
// workbench, user, application, requested_by), another server's workbench, model_json or
// options_json longer than wire::kMaxJsonChars or not valid UTF-8.
SolveJob DecodeSolveRequest(const SolveRequest& request, const std::string& workbench);

}  // namespace colocate::server
