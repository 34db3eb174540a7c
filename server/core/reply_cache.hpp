#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

namespace colocate::server {

// At-most-once execution of requests that change state (solve, activate, rollback). A client
// resends a request with the same (client_id, request_id) when its reply does not come
// (dds::ServiceClient::Wait); the server must not run it twice. The cache remembers the last
// `capacity` requests: a repeat of one still being served is ignored (its reply is on its way),
// a repeat of one answered gets the same reply again. Bounded: the oldest entries are dropped
// (default 128; a solve reply may carry a large estimate). Thread-safe.
namespace detail {
template <class T, class = void>
struct HasCdrSize : std::false_type {};
template <class T>
struct HasCdrSize<T, std::void_t<decltype(T::getCdrSerializedSize(std::declval<const T&>()))>>
    : std::true_type {};
}  // namespace detail

// About how many bytes a cached reply holds: its serialised size for a generated DDS type, its
// length for a string (the unit tests' replies).
template <class Reply>
std::size_t ReplyBytes(const Reply& reply) {
  if constexpr (detail::HasCdrSize<Reply>::value) {
    return Reply::getCdrSerializedSize(reply);
  } else {
    return reply.size();
  }
}

template <class Reply>
class ReplyCache {
 public:
  enum class Seen { kNew, kInProgress, kAnswered };

  // At most `capacity` entries and about `max_bytes` of cached replies and keys (default
  // 16 MiB: a solve reply carries its estimate, up to megabytes). Over either bound, the oldest
  // answered entries go first; an entry always fits alone.
  explicit ReplyCache(std::size_t capacity = 128, std::size_t max_bytes = 16u << 20)
      : capacity_(capacity), max_bytes_(max_bytes) {}

  // Records the request as in progress when new. For kAnswered, *cached is the reply sent.
  Seen Begin(const std::string& client_id, std::uint64_t request_id, Reply* cached) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& e : entries_) {
      if (e.request_id != request_id || e.client_id != client_id) continue;
      if (!e.reply) return Seen::kInProgress;
      *cached = *e.reply;
      return Seen::kAnswered;
    }
    entries_.push_back({client_id, request_id, std::nullopt, client_id.size()});
    bytes_ += client_id.size();
    Trim();
    return Seen::kNew;
  }
  // The reply of a request begun with Begin (ignored when it has been dropped meanwhile).
  void Finish(const std::string& client_id, std::uint64_t request_id, const Reply& reply) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (Entry& e : entries_) {
      if (e.request_id != request_id || e.client_id != client_id) continue;
      bytes_ -= e.bytes;
      e.reply = reply;
      e.bytes = client_id.size() + ReplyBytes(reply);
      bytes_ += e.bytes;
    }
    Trim();
  }
  // Forgets a request that was not served (answered BUSY): a resend runs it.
  void Abandon(const std::string& client_id, std::uint64_t request_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->request_id == request_id && it->client_id == client_id) {
        bytes_ -= it->bytes;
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
    std::size_t bytes = 0;  // client_id and reply
  };

  // Drops the oldest answered entries (an in-progress one must stay, or its resend would run
  // the request again; only when all are in progress, the oldest) until both bounds hold or one
  // entry is left.
  void Trim() {
    while (entries_.size() > 1 && (entries_.size() > capacity_ || bytes_ > max_bytes_)) {
      auto victim = entries_.begin();
      while (victim != entries_.end() && !victim->reply) ++victim;
      if (victim == entries_.end()) victim = entries_.begin();
      bytes_ -= victim->bytes;
      entries_.erase(victim);
    }
  }

  const std::size_t capacity_;
  const std::size_t max_bytes_;
  std::mutex mutex_;
  std::deque<Entry> entries_;
  std::size_t bytes_ = 0;
};

}  // namespace colocate::server
