#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "clients/lib/connection.hpp"
#include "clients/lib/profile.hpp"
#include "idl/colocatePubSubTypes.h"
#include "idl/dds/endpoint.hpp"
#include "idl/dds/server_writer_gate.hpp"
#include "idl/dds/topics.hpp"

namespace colocate::client {

// Follows one user's profile for one application. The server publishes profiles TRANSIENT_LOCAL
// with one sample per key, so a subscription created late has the current profile within a
// discovery round trip.
//
// Keys (server/core/state_publisher.hpp): (user, "") the user's application-independent
// profile, ("", application) the application's defaults, and (user, application) only for a
// pair with results of its own. The subscription serves the pair's key when there is one (and
// switches to it for good once it appears), else the user's profile and the application's
// defaults composed slot by slot (ComposeProfile; Profile::application is the application's
// name then too). Only those keys reach this reader (content filter
// `user = %0 OR (user = '' AND application = %1)`, and a check here).
// Workbench: the profile keys do not name one, so servers of two workbenches on one domain and
// partition publish the same keys. Given a workbench, only that workbench's samples are read
// (content filter `workbench = ...` and a check here); without one, the samples of the first
// workbench seen are read, and a sample of a second one stops the subscription serving
// anything (Current and WaitFor give nullopt, last_error() names both workbenches): never a
// profile composed of two workbenches' calibrations.
// With DDS-Security, only samples written by a server identity are read (dds::ServerWriterGate).
// Thread-safe. The callback runs on a Fast DDS thread (the reader's; with security, the discovery
// thread for a sample that waited for its writer's identity), one call at a time: keep it short.
class ProfileSubscription {
 public:
  using Callback = std::function<void(const Profile&)>;

  // Throws std::invalid_argument for a user that is not a valid name (1..64 characters) or an
  // application or workbench longer than 64 characters; empty application = the
  // application-independent profile itself; empty workbench = whichever one server publishes.
  ProfileSubscription(Connection& connection, std::string user, std::string application,
                      Callback on_update = {}, std::string workbench = "");
  ~ProfileSubscription();
  ProfileSubscription(const ProfileSubscription&) = delete;
  ProfileSubscription& operator=(const ProfileSubscription&) = delete;

  // The current profile, waiting up to `timeout` for the first one; nullopt when none arrived.
  // When the application-independent key arrives first and lists this application among those
  // with a key of their own, it waits for that key (and serves the fallback only at timeout).
  std::optional<Profile> WaitFor(std::chrono::milliseconds timeout) const;
  // Waits until the current profile's revision or key differs from `known` (an update).
  std::optional<Profile> WaitForChange(const Profile& known,
                                       std::chrono::milliseconds timeout) const;
  // The current profile without waiting.
  std::optional<Profile> Current() const;
  // Publications that failed to decode (a malformed message): how many, and the last error.
  // True once a server's state writer is matched (it then delivers the current state).
  bool WaitForServer(std::chrono::milliseconds timeout) const;
  std::uint64_t rejected_messages() const;
  std::string last_error() const;
  // With DDS-Security: samples refused because their writer is not a server identity
  // (dds::ServerWriterGate; a sample whose writer is not announced yet waits for it).
  std::uint64_t refused_writers() const { return gate_->refused(); }

  const std::string& user() const { return user_; }
  const std::string& application() const { return application_; }
  const std::string& workbench() const { return workbench_; }

 private:
  void OnSample(const UserProfile& message);
  std::optional<Profile> CurrentLocked() const;

  std::string user_;
  std::string application_;
  std::string workbench_;  // empty: the first seen (seen_workbench_)
  Callback on_update_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::optional<Profile> specific_;  // key (user, application)
  std::optional<Profile> own_;       // key (user, "")
  std::optional<Profile> defaults_;  // key ("", application)
  std::string seen_workbench_;
  bool two_workbenches_ = false;  // samples of two workbenches arrived: serve nothing
  std::uint64_t rejected_ = 0;
  std::string last_error_;
  // Declared last: destroyed first (the reader, then the gate it offers samples to), so no
  // callback runs into destroyed members.
  std::unique_ptr<dds::ServerWriterGate<UserProfile>> gate_;
  std::unique_ptr<dds::Reader<dds::UserProfileType>> reader_;
};

}  // namespace colocate::client
