#include "server/core/state_publisher.hpp"

#include <algorithm>
#include <iostream>
#include <vector>

#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "server/publish/state_messages.hpp"
#include "storage/store.hpp"

namespace colocate::server {

StatePublisher::StatePublisher(dds::Participant& participant, const std::string& db_path,
                               std::string workbench, std::int64_t epoch,
                               calib::ColocationGeometry viewing_geometry)
    : workbench_(std::move(workbench)),
      viewing_geometry_(std::move(viewing_geometry)),
      reader_(db_path),
      profiles_(participant, dds::kUserProfileTopic, dds::StateWriterQos()),
      device_(participant, dds::kDeviceStateTopic, dds::StateWriterQos()) {
  if (epoch < 0 || epoch >= (std::int64_t{1} << 30)) {
    throw std::invalid_argument("epoch must be 0..2^30-1, got " + std::to_string(epoch));
  }
  first_revision_ = (epoch << 32) + 1;
  next_revision_ = first_revision_;
}

int StatePublisher::WriteProfiles(const std::vector<Key>& keys) {
  // A key the writer refuses (its resource limits, a sample too large) is left out and logged;
  // every other key is still written, and the refused ones are written again at the next
  // refresh (Retry or a change).
  int refused = 0;
  std::string first_error;
  for (const Key& key : keys) {
    const auto it = published_profiles_.find(key);
    if (it == published_profiles_.end()) continue;
    try {
      profiles_.Write(it->second);
      unwritten_profiles_.erase(key);
      ++publications_;
    } catch (const std::exception& e) {
      unwritten_profiles_.insert(key);
      if (refused++ == 0) {
        first_error = "user '" + key.first + "' application '" + key.second + "': " + e.what();
      }
    }
  }
  if (refused > 0) {
    std::cerr << "colocate-server: " << refused << " of " << keys.size()
              << " profile keys not written (first: " << first_error << "); retried\n";
  }
  return refused;
}

namespace {

// The active results a refresh composes every profile from, by the level of the fallback chain
// they belong to (pointers into one ActiveProfileResults read).
struct ProfileSources {
  std::vector<storage::ResultRecord> records;
  std::vector<const storage::ResultRecord*> device;
  std::map<std::string, std::vector<const storage::ResultRecord*>> by_user, by_application;
  std::map<std::pair<std::string, std::string>, std::vector<const storage::ResultRecord*>> by_pair;
};

ProfileSources IndexByScope(std::vector<storage::ResultRecord> records) {
  ProfileSources sources;
  sources.records = std::move(records);
  for (storage::ResultRecord& r : sources.records) {
    switch (r.slot.scope) {
      case storage::Scope::kDevice:
        // A profile lists a device result and reads its figures (metrics, uncertainty; the
        // screen's estimate), never a PHANToM, tracker or projector estimate: those can be
        // megabytes (a correction table), copied into every key's profile otherwise.
        if (r.slot.kind == storage::ResultKind::kPhantom ||
            r.slot.kind == storage::ResultKind::kTracker ||
            r.slot.kind == storage::ResultKind::kProjector) {
          r.estimate = storage::Json::object();
        }
        sources.device.push_back(&r);
        break;
      case storage::Scope::kUser:
        sources.by_user[r.slot.user].push_back(&r);
        break;
      case storage::Scope::kApplication:
        sources.by_application[r.slot.application].push_back(&r);
        break;
      case storage::Scope::kUserApplication:
        sources.by_pair[{r.slot.user, r.slot.application}].push_back(&r);
        break;
    }
  }
  return sources;
}

void Append(std::vector<const storage::ResultRecord*>& to,
            const std::vector<const storage::ResultRecord*>* from) {
  if (from != nullptr) to.insert(to.end(), from->begin(), from->end());
}

template <class Map, class Key>
const typename Map::mapped_type* Lookup(const Map& map, const Key& key) {
  const auto it = map.find(key);
  return it == map.end() ? nullptr : &it->second;
}

}  // namespace

StatePublisher::RefreshReport StatePublisher::Refresh() {
  std::lock_guard<std::mutex> lock(mutex_);
  RefreshReport report;
  const std::int64_t now_us = storage::NowMicroseconds();
  reader_.BeginSnapshot();
  try {
    const ProfileSources sources = IndexByScope(reader_.ActiveProfileResults(workbench_));
    // The keys (see the class comment): every application's defaults ("", application), every
    // user's own profile (user, ""), and the pairs with results of their own. The map's order,
    // which is the order ReplaceProfileHistory writes in, puts an application's defaults before
    // every user's key, and a user's own profile before the user's pairs.
    std::map<std::string, std::vector<std::string>> pairs_of_user;
    for (auto& [user, application] : reader_.UserApplicationPairs()) {
      pairs_of_user[user].push_back(application);
    }
    std::vector<std::pair<std::string, std::string>> keys;
    const std::vector<std::string> applications = reader_.Applications();
    for (const std::string& application : applications) keys.emplace_back("", application);
    for (const std::string& user : reader_.Users()) {
      keys.emplace_back(user, "");
      for (const std::string& application : pairs_of_user[user])
        keys.emplace_back(user, application);
    }
    std::vector<std::pair<Key, UserProfile>> changed;
    for (const auto& key : keys) {
      const auto& [user, application] = key;
      std::vector<const storage::ResultRecord*> candidates = sources.device;
      if (!user.empty()) Append(candidates, Lookup(sources.by_user, user));
      if (!application.empty()) Append(candidates, Lookup(sources.by_application, application));
      if (!user.empty() && !application.empty()) {
        Append(candidates, Lookup(sources.by_pair, key));
      }
      const auto it = published_profiles_.find(key);
      UserProfile message;
      try {
        const storage::Profile profile = storage::ComposeProfile(
            user, application.empty() ? std::nullopt : std::optional<std::string>(application),
            candidates);
        message = ToWireProfile(profile, workbench_, next_revision_, now_us, viewing_geometry_);
        if (!user.empty() && application.empty()) {
          message.applications(pairs_of_user[user]);  // the keys the client waits for
          message.application_defaults(applications);
        }
      } catch (const std::exception& e) {
        ++report.profiles_failed;  // this key only: every other key is still published
        std::cerr << "colocate-server: profile of user '" << user << "' application '"
                  << application << "' not published: " << e.what() << "\n";
        continue;
      }
      ++report.profiles_total;
      if (it != published_profiles_.end() && SameContent(it->second, message)) continue;
      message.revision(next_revision_++);  // one counter: a composed profile's max grows too
      changed.emplace_back(key, std::move(message));
    }
    // Only the keys that changed, and those a write refused before: KEEP_LAST 1 per key
    // replaces each key's previous sample in the writer's history (dds::TypeSupportOf makes a
    // key's instance handle depend on the key alone), so matched readers receive only what
    // changed and a late joiner exactly the newest sample of every key.
    std::vector<Key> to_write(unwritten_profiles_.begin(), unwritten_profiles_.end());
    for (auto& [key, message] : changed) {
      published_profiles_[key] = std::move(message);
      if (unwritten_profiles_.count(key) == 0) to_write.push_back(key);
    }
    // The map's order (see the class comment): an application's defaults before any user's key.
    std::sort(to_write.begin(), to_write.end());
    report.profiles_refused = WriteProfiles(to_write);
    report.profiles_written = static_cast<int>(to_write.size()) - report.profiles_refused;
    // Every active device result of the workbench (the newest 10,000 active results of any
    // scope, as before, left old device results out once users and applications had more).
    std::vector<storage::ResultRecord> device_results = reader_.ActiveDeviceResults(workbench_);
    const std::int64_t revision =
        published_device_ ? published_device_->revision() + 1 : first_revision_;
    DeviceState state = ToWireDeviceState(workbench_, device_results, revision, now_us);
    if (!published_device_ || !SameContent(*published_device_, state) || device_unwritten_) {
      device_unwritten_ = true;  // until the current state is written
      device_.Write(state);
      device_unwritten_ = false;
      published_device_ = std::make_unique<DeviceState>(std::move(state));
      report.device_state_written = true;
      ++publications_;
    }
  } catch (...) {
    reader_.EndSnapshot();
    throw;
  }
  reader_.EndSnapshot();
  return report;
}

std::uint64_t StatePublisher::publications() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return publications_;
}

}  // namespace colocate::server
