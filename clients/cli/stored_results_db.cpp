// Stored results read from the database file (the one place besides the `db` commands where
// the command line opens the store: read-only, through storage::Reader).
#include <algorithm>
#include <set>
#include <sstream>
#include <stdexcept>

#include "clients/cli/stored_results.hpp"
#include "storage/export.hpp"
#include "storage/names.hpp"
#include "storage/reader.hpp"

namespace colocate::cli {
namespace {

storage::Reader OpenReader(const std::string& path) {
  try {
    return storage::Reader(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read the database " + path + ": " + e.what());
  }
}

}  // namespace

StoredResults ReadStoredResultsFromDb(const std::string& path, int limit) {
  storage::Reader reader = OpenReader(path);
  StoredResults out;
  reader.BeginSnapshot();
  storage::HistoryFilter filter;
  std::set<std::int64_t> ids;
  while (static_cast<int>(out.results.size()) < limit) {
    filter.limit = std::min(limit - static_cast<int>(out.results.size()), 10000);
    storage::HistoryPage page = reader.History(filter);
    for (auto& record : page.results) {  // records whole: estimate and uncertainty included
      ids.insert(record.id);
      out.results.push_back(std::move(record));
    }
    if (!page.next_before_id || page.results.empty()) break;
    filter.before_id = page.next_before_id;
  }
  for (auto& entry : reader.AuditLog(std::nullopt, 1000000)) {
    if (ids.count(entry.result_id)) out.audit.push_back(std::move(entry));
  }
  reader.EndSnapshot();
  return out;
}

std::optional<wire::FullResult> ReadResultFromDb(const std::string& path, std::int64_t id) {
  storage::Reader reader = OpenReader(path);
  reader.BeginSnapshot();
  std::optional<storage::ResultRecord> record = reader.GetResult(id);
  std::optional<wire::FullResult> out;
  if (record) {
    out = wire::FullResult{std::move(*record), reader.AuditLog(id)};
  }
  reader.EndSnapshot();
  return out;
}

nlohmann::json StoredResultToJson(const wire::FullResult& result) {
  nlohmann::json out = storage::ResultToJson(result.record);
  out["audit"] = nlohmann::json::array();
  for (const auto& entry : result.audit) out["audit"].push_back(storage::AuditToJson(entry));
  return out;
}

std::string StoredResultText(const wire::FullResult& result) {
  const storage::ResultRecord& r = result.record;
  std::ostringstream out;
  out << storage::ToString(r.slot.kind) << " result " << r.id << ": "
      << storage::ToString(r.slot.scope);
  if (!r.slot.device.empty()) out << " " << r.slot.workbench << "/" << r.slot.device;
  if (!r.slot.user.empty()) out << " user " << r.slot.user;
  if (!r.slot.application.empty()) out << " application " << r.slot.application;
  if (r.slot.eye) out << " (" << storage::ToString(*r.slot.eye) << " eye)";
  out << "\n  lifecycle: " << storage::ToString(r.status) << (r.stale ? ", stale" : "")
      << (r.status_reason.empty() ? "" : " (" + r.status_reason + ")") << "\n"
      << "  created: " << storage::FormatUtc(r.created_us) << " by " << r.requested_by << "\n"
      << "  samples: " << r.sample_count << " from";
  for (const auto& s : r.source_sessions) out << " " << s;
  out << "\n";
  if (!r.inputs.empty()) {
    out << "  computed with:";
    for (const auto& [kind, id] : r.inputs) out << " " << storage::ToString(kind) << " " << id;
    out << "\n";
  }
  if (r.rms_mm) out << "  rms_mm: " << *r.rms_mm << "\n";
  for (const auto& [key, value] : r.metrics.items()) {
    if (value.is_number() || value.is_string()) out << "  " << key << ": " << value << "\n";
  }
  out << "  changes (newest first):\n";
  for (const auto& e : result.audit) {
    out << "    " << storage::FormatUtc(e.at_us) << " " << e.action << " by " << e.actor;
    if (e.previous_result_id) out << " (replacing " << *e.previous_result_id << ")";
    if (!e.reason.empty()) out << ": " << e.reason;
    out << "\n";
  }
  return out.str();
}

}  // namespace colocate::cli
