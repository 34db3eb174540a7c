#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <limits>
#include <mutex>
#include <optional>
#include <vector>

namespace colocate::server {

// A FIFO between the DDS listener threads (producers, which must never block) and the server's
// worker threads (consumers). Push refuses rather than waits when `capacity` items, or about
// `max_bytes` (the producer says what an item weighs; default: no byte bound), are queued, so
// an overloaded server answers STATUS_BUSY instead of stalling Fast DDS or growing without
// bound. An item always fits into an empty queue. Close() wakes every consumer; queued items
// are still handed out (the server drains before it stops). Thread-safe.
template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity,
                        std::size_t max_bytes = std::numeric_limits<std::size_t>::max())
      : capacity_(capacity), max_bytes_(max_bytes) {}

  // False when full or closed (the item is not queued). `bytes`: about what the item holds.
  bool TryPush(T item, std::size_t bytes = 0) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (closed_ || items_.size() >= capacity_) return false;
      if (!items_.empty() && bytes > max_bytes_ - std::min(bytes_, max_bytes_)) return false;
      items_.push_back({std::move(item), bytes});
      bytes_ += bytes;
    }
    ready_.notify_one();
    return true;
  }

  // Blocks for the next item; nullopt once closed and empty.
  std::optional<T> Pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front().item);
    bytes_ -= items_.front().bytes;
    items_.pop_front();
    return item;
  }

  // Blocks for at least one item, then takes up to `max_items` (group commit); empty once closed
  // and drained.
  std::vector<T> PopUpTo(std::size_t max_items) {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait(lock, [&] { return closed_ || !items_.empty(); });
    std::vector<T> out;
    while (!items_.empty() && out.size() < max_items) {
      out.push_back(std::move(items_.front().item));
      bytes_ -= items_.front().bytes;
      items_.pop_front();
    }
    return out;
  }

  void Close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }
  std::size_t bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return bytes_;
  }

 private:
  struct Weighed {
    T item;
    std::size_t bytes;
  };
  const std::size_t capacity_;
  const std::size_t max_bytes_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Weighed> items_;
  std::size_t bytes_ = 0;
  bool closed_ = false;
};

}  // namespace colocate::server
