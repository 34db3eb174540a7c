#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "idl/colocatePubSubTypes.h"
#include "idl/dds/endpoint.hpp"
#include "storage/reader.hpp"

namespace colocate::server {

// Publishes what storage holds as DDS state: one UserProfile per (user, application) pair, the
// application "" being the user's application-independent profile, and the workbench's
// DeviceState. The writers are TRANSIENT_LOCAL KEEP_LAST 1 per key (dds::StateWriterQos), so a
// late-joining application gets every current value at once. Refresh() recomputes everything
// from the database and writes only the keys whose content changed (revision + 1 per write).
// Fast DDS 2.9 does not always drop a key's superseded sample from such a writer's history (see
// ClearHistory in state_publisher.cpp), so a refresh that wrote anything then replaces the
// writer's whole history by the current sample of every key: a late joiner gets exactly those.
// Thread-safe: Refresh may be called from any worker thread.
class StatePublisher {
 public:
  // Opens its own Reader on `db_path` (the Store must have created the schema already).
  // Revisions start above `epoch` << 32: a server takes a new epoch at every start
  // (Store::NextCounter), so a restarted server's revisions exceed every earlier one and an
  // application waiting for a newer revision never misses a change.
  StatePublisher(dds::Participant& participant, const std::string& db_path, std::string workbench,
                 std::int64_t epoch = 0);

  struct RefreshReport {
    int profiles_written = 0;
    int profiles_total = 0;
    bool device_state_written = false;
  };
  // Throws std::exception for a database failure; a stored estimate that no longer parses is
  // logged on stderr and left out of the message rather than blocking every other profile.
  RefreshReport Refresh();

  std::uint64_t publications() const;

 private:
  void ReplaceProfileHistory();

  mutable std::mutex mutex_;
  std::string workbench_;
  storage::Reader reader_;
  dds::Writer<UserProfilePubSubType> profiles_;
  dds::Writer<DeviceStatePubSubType> device_;
  std::map<std::pair<std::string, std::string>, UserProfile> published_profiles_;
  std::unique_ptr<DeviceState> published_device_;
  bool profile_history_incomplete_ = false;  // a replacement of the history failed midway
  bool device_history_incomplete_ = false;
  std::uint64_t publications_ = 0;
  std::int64_t first_revision_ = 1;
};

}  // namespace colocate::server
