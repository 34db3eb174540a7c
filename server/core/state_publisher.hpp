#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "calib/visual/colocation_prediction.hpp"
#include "idl/colocatePubSubTypes.h"
#include "idl/dds/endpoint.hpp"
#include "idl/dds/topics.hpp"
#include "storage/reader.hpp"

namespace colocate::server {

// Publishes what storage holds as DDS state: UserProfile keys and the workbench's DeviceState.
// The profile keys grow with users + applications + the pairs that have results of their own,
// never with users x applications:
//   (user, "")           a user's application-independent profile (user and device results),
//                        `applications` listing the pairs below that the user has;
//   ("", application)    an application's defaults (application and device results);
//   (user, application)  only where a user+application result is stored (of any status): the
//                        whole fallback chain for that pair.
// The client library (ProfileSubscription) composes the profile of any other pair from the
// first two, slot by slot in storage's precedence (ProfileQuery). Keys are written in map
// order, every application's defaults before any user's key and a user's own profile before
// the user's pairs, so a reader holding a user's own profile holds that user's application
// defaults too (reliable delivery is in order) and knows which pairs to wait for.
// The writers are TRANSIENT_LOCAL KEEP_LAST 1 per key (dds::StateWriterQos), so a late-joining
// application gets every current value at once. Refresh() recomputes every key from one read of
// the active results and writes only the keys whose content changed (and any a write refused
// before); revisions come from one counter, so the larger revision of two composed keys grows
// whenever either changes. Each key's new sample replaces its previous one in the writer's
// history (the key's instance handle depends on the key alone: dds::TypeSupportOf), so matched
// readers receive only what changed and a late joiner exactly the newest sample of every key.
// A key that cannot be composed or written is logged and left out; every other key is
// published. Thread-safe: Refresh may be called from any worker thread.
class StatePublisher {
 public:
  // Opens its own Reader on `db_path` (the Store must have created the schema already).
  // Revisions start above `epoch` << 32: a server takes a new epoch at every start
  // (Store::NextCounter), so a restarted server's revisions exceed every earlier one and an
  // application waiting for a newer revision never misses a change.
  // Profiles' predicted colocation error is evaluated over `viewing_geometry` (ServerOptions).
  StatePublisher(dds::Participant& participant, const std::string& db_path, std::string workbench,
                 std::int64_t epoch = 0, calib::ColocationGeometry viewing_geometry = {});

  struct RefreshReport {
    int profiles_written = 0;
    int profiles_total = 0;
    int profiles_failed = 0;   // keys that could not be composed (logged, left out)
    int profiles_refused = 0;  // keys the writer refused (logged, written at the next refresh)
    bool device_state_written = false;
  };
  // Throws std::exception for a database failure; a stored estimate that no longer parses is
  // logged on stderr and left out of the message rather than blocking every other profile.
  RefreshReport Refresh();

  std::uint64_t publications() const;

 private:
  using Key = std::pair<std::string, std::string>;  // (user, application)
  // Writes the published samples of `keys`; returns the number the writer refused (they are
  // kept in unwritten_profiles_ until a write succeeds).
  int WriteProfiles(const std::vector<Key>& keys);

  mutable std::mutex mutex_;
  std::string workbench_;
  calib::ColocationGeometry viewing_geometry_;
  storage::Reader reader_;
  dds::Writer<dds::UserProfileType> profiles_;
  dds::Writer<dds::DeviceStateType> device_;
  std::map<Key, UserProfile> published_profiles_;  // the newest sample of every key
  std::set<Key> unwritten_profiles_;               // keys whose newest sample a write refused
  std::unique_ptr<DeviceState> published_device_;
  bool device_unwritten_ = false;  // the newest device state's write was refused
  std::uint64_t publications_ = 0;
  std::int64_t first_revision_ = 1;
  std::int64_t next_revision_ = 1;
};

}  // namespace colocate::server
