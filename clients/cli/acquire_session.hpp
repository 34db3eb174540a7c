#pragma once

// What every kind of `colocate acquire` does around its loop, whichever device drives it: the
// session it records into, the Recorder's settings, and the end (the solve's event, the
// --no-solve note, the exit code).
#include <chrono>
#include <cstdint>
#include <string>

#include "clients/cli/acquire_sources.hpp"
#include "clients/lib/recorder.hpp"
#include "clients/lib/solve_client.hpp"
#include "idl/cli/args.hpp"
#include "storage/measurements.hpp"

namespace colocate::cli {

// The session named by --session (--device, default `default_device`; --user, --app and
// --workbench as given), recorded by client "colocate-acquire".
client::RecordSession AcquireSession(const Args& args, storage::MeasurementKind kind,
                                     const std::string& default_device);

// One sample per batch (each durable before the next is taken), acks awaited at most 5 s.
client::RecorderOptions AcquireRecorderOptions(std::chrono::milliseconds timeout);

// How long a device may stay silent before it counts as lost (--device-timeout-s, default
// 3 s). Throws UsageError unless positive.
std::chrono::milliseconds DeviceSilenceFrom(const Args& args);

// The "solved" event (and its line) of `outcome`, after `samples` samples.
void EmitSolved(Events& events, const std::string& solve_kind, const client::SolveOutcome& outcome,
                std::int64_t samples);

// The "device-error" event and the resume hint of an acquisition that stopped: on `stop_error`
// (a device or the server lost) or, with none, because `short_reason` (not enough samples).
// Says nothing when neither applies.
void EmitStopped(Events& events, const std::string& stop_error, bool enough,
                 const std::string& short_reason, const client::RecordSession& session,
                 std::int64_t samples);

// The "end" event of a --no-solve run: how many samples are durable and how to solve them.
void EmitUnsolvedEnd(Events& events, const std::string& solve_kind,
                     const client::RecordSession& session, std::int64_t samples);

// As `colocate solve`: 0 active, 3 kept as a candidate, 1 refused (the reason on stderr).
int AcquireExitCode(const client::SolveOutcome& outcome);

}  // namespace colocate::cli
