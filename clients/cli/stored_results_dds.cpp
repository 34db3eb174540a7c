// Stored results fetched from a running server: the history, then each result whole.
#include <algorithm>
#include <map>
#include <stdexcept>

#include "clients/cli/stored_results.hpp"

namespace colocate::cli {

StoredResults FetchStoredResults(client::AdminClient& admin, std::chrono::milliseconds timeout,
                                 int limit) {
  std::vector<std::int64_t> ids;
  client::HistoryQuery query;
  while (static_cast<int>(ids.size()) < limit) {
    query.limit = std::min(limit - static_cast<int>(ids.size()), wire::kMaxHistoryLimit);
    const client::HistoryOutcome page = admin.History(query, timeout);
    if (!page.ok()) throw std::runtime_error("the server refused the history: " + page.message);
    for (const auto& summary : page.results) ids.push_back(summary.result_id());
    if (page.next_before_id == 0 || page.results.empty()) break;
    query.before_id = page.next_before_id;
  }
  StoredResults out;
  std::map<std::int64_t, storage::AuditEntry> audit;  // by audit id: no entry twice
  for (std::int64_t id : ids) {
    client::ResultGetOutcome got = admin.GetResult(id, timeout);
    if (got.status == STATUS_NOT_FOUND) continue;  // removed between the two requests
    if (!got.ok()) {
      throw std::runtime_error("the server refused result " + std::to_string(id) + ": " +
                               got.message);
    }
    for (auto& entry : got.result.audit) audit[entry.id] = std::move(entry);
    out.results.push_back(std::move(got.result.record));
  }
  for (auto it = audit.rbegin(); it != audit.rend(); ++it) out.audit.push_back(it->second);
  return out;
}

}  // namespace colocate::cli
