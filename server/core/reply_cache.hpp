#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

namespace colocate::server {

// At-most-once execution of requests that change state (solve, activate, rollback). A client
// resends a request with the same (client_id, request_id) when its reply does not come
// (dds::ServiceClient::Wait); the server must not run it twice. The cache remembers the last
// `capacity` requests: a repeat of one still being served is ignored (its reply is on its way),
// a repeat of one answered gets the same reply again. Bounded: the oldest entries are dropped
// (default 128; a solve reply may carry a large estimate). Thread-safe.
template <class Reply>
class ReplyCache {
 public:
  enum class Seen { kNew, kInProgress, kAnswered };

  explicit ReplyCache(std::size_t capacity = 128) : capacity_(capacity) {}

  // Records the request as in progress when new. For kAnswered, *cached is the reply sent.
  Seen Begin(const std::string& client_id, std::uint64_t request_id, Reply* cached) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& e : entries_) {
      if (e.request_id != request_id || e.client_id != client_id) continue;
      if (!e.reply) return Seen::kInProgress;
      *cached = *e.reply;
      return Seen::kAnswered;
    }
    entries_.push_back({client_id, request_id, std::nullopt});
    // Drop the oldest answered entry (an in-progress one must stay, or its resend would run the
    // request again); only when all are in progress, the oldest.
    while (entries_.size() > capacity_) {
      auto victim = entries_.begin();
      while (victim != entries_.end() && !victim->reply) ++victim;
      entries_.erase(victim != entries_.end() ? victim : entries_.begin());
    }
    return Seen::kNew;
  }
  // The reply of a request begun with Begin (ignored when it has been dropped meanwhile).
  void Finish(const std::string& client_id, std::uint64_t request_id, const Reply& reply) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (Entry& e : entries_) {
      if (e.request_id == request_id && e.client_id == client_id) e.reply = reply;
    }
  }
  // Forgets a request that was not served (answered BUSY): a resend runs it.
  void Abandon(const std::string& client_id, std::uint64_t request_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->request_id == request_id && it->client_id == client_id) {
        entries_.erase(it);
        return;
      }
    }
  }

 private:
  struct Entry {
    std::string client_id;
    std::uint64_t request_id = 0;
    std::optional<Reply> reply;
  };
  const std::size_t capacity_;
  std::mutex mutex_;
  std::deque<Entry> entries_;
};

}  // namespace colocate::server
