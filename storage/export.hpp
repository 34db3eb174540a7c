#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "storage/reader.hpp"
#include "storage/results.hpp"

// JSON views of stored data, for `colocate db export` and administrators' tools. Every time is
// given twice: integer microseconds since the Unix epoch (`*_us`) and ISO-8601 UTC text
// (`*_utc`).
namespace colocate::storage {

// "2026-12-15T00:12:38.123456Z" for a time in microseconds since the Unix epoch.
std::string FormatUtc(std::int64_t time_us);

Json ResultToJson(const ResultRecord& result);
Json SessionToJson(const SessionInfo& session);
Json ProfileToJson(const Profile& profile);
Json AuditToJson(const AuditEntry& entry);

// What to export: unset fields mean every user / every application.
struct ExportFilter {
  std::optional<std::string> user;
  std::optional<std::string> application;
};

// Profiles and history in one consistent snapshot: the registry (workbenches' devices, users,
// applications), the active profile of each selected user for each selected application and
// application-independently, every result of the selected users and applications with their
// audit entries, and their measurement sessions with sample counts (not the samples). An
// unknown user in the filter is an error; an unknown application gives its fallback profiles.
Json ExportJson(Reader& reader, const ExportFilter& filter);

}  // namespace colocate::storage
