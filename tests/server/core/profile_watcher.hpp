#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "idl/dds/endpoint.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"

namespace colocate::server::testing {

// Every UserProfile a participant hears, by (user, application), with a wait for a condition.
class ProfileWatcher {
 public:
  using Key = std::pair<std::string, std::string>;
  explicit ProfileWatcher(dds::Participant& participant)
      : reader_(participant, dds::kUserProfileTopic, dds::StateReaderQos(),
                [this](const UserProfile& p, const eprosima::fastdds::dds::SampleInfo&) {
                  {
                    std::lock_guard<std::mutex> lock(mutex_);
                    profiles_[{p.user(), p.application()}] = p;
                    ++received_;
                  }
                  changed_.notify_all();
                }) {}

  // Waits until the profile of `key` exists and satisfies `accept`; returns it.
  std::optional<UserProfile> WaitFor(
      const Key& key, std::chrono::milliseconds timeout,
      const std::function<bool(const UserProfile&)>& accept = [](const UserProfile&) {
        return true;
      }) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool ok = changed_.wait_for(lock, timeout, [&] {
      auto it = profiles_.find(key);
      return it != profiles_.end() && accept(it->second);
    });
    if (!ok) return std::nullopt;
    return profiles_.at(key);
  }
  std::map<Key, UserProfile> All() {
    std::lock_guard<std::mutex> lock(mutex_);
    return profiles_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<Key, UserProfile> profiles_;
  int received_ = 0;
  dds::Reader<UserProfilePubSubType> reader_;  // last: destroyed first
};

}  // namespace colocate::server::testing
