#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "clients/lib/connection.hpp"
#include "idl/cli/args.hpp"
#include "storage/names.hpp"

// The options every client command of the DDS service shares (record, solve, profile, history,
// activate, rollback): where the server is and how long to wait for it.
namespace colocate::cli {

// --domain N, --timeout-s T, --profiles FILE, --partition NAME, --workbench ID.
std::vector<OptionSpec> ServiceOptionSpecs();
// The specs of a command followed by the service options.
std::vector<OptionSpec> WithServiceOptions(std::vector<OptionSpec> specs);

// The connection the options select (loopback unless --profiles or the environment's
// FASTRTPS_DEFAULT_PROFILES_FILE names a Fast DDS XML profile). UsageError for a domain
// outside 0..dds::MaxDomainId() (231).
client::ConnectionOptions ConnectionOptionsFrom(const Args& args, const std::string& name);
// --timeout-s (default 5 s); UsageError unless > 0 and at most one day.
std::chrono::milliseconds TimeoutFrom(const Args& args);
// --workbench (default bench-1).
// The workbench of every request (--workbench, default bench-1): a sample's, a solve's, and the
// one whose server is to answer an administration request (history, result, activate, rollback,
// and the reads of chain, rederive and report). Only that workbench's server answers.
std::string WorkbenchFrom(const Args& args);
// --kind as a measurement kind; UsageError naming the known kinds otherwise.
storage::MeasurementKind MeasurementKindFrom(const Args& args);
// A result id as the user typed it: UsageError "<what> must be a positive integer, got '...'".
std::int64_t ParseResultId(const std::string& text, const std::string& what);

}  // namespace colocate::cli
