#include "clients/lib/profile_subscription.hpp"

#include <algorithm>

#include "clients/lib/state_filter.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "idl/wire/wire.hpp"

namespace colocate::client {

ProfileSubscription::ProfileSubscription(Connection& connection, std::string user,
                                         std::string application, Callback on_update)
    : user_(std::move(user)),
      application_(std::move(application)),
      on_update_(std::move(on_update)) {
  wire::CheckName(user_, "user");
  wire::CheckName(application_, "application", /*allow_empty=*/true);
  auto* topic = detail::KeyFilteredTopic<UserProfilePubSubType>(
      connection.participant(), dds::kUserProfileTopic, "user", user_);
  reader_ = std::make_unique<dds::Reader<UserProfilePubSubType>>(
      connection.participant(), topic, dds::StateReaderQos(),
      [this](const UserProfile& message, const eprosima::fastdds::dds::SampleInfo&) {
        OnSample(message);
      });
}

ProfileSubscription::~ProfileSubscription() { reader_.reset(); }

void ProfileSubscription::OnSample(const UserProfile& message) {
  if (message.user() != user_) return;  // the content filter should have dropped it
  const bool is_specific = message.application() == application_;
  const bool is_general = message.application().empty();
  if (!is_specific && !is_general) return;
  std::optional<Profile> now;
  try {
    Profile decoded = DecodeProfile(message);
    std::lock_guard<std::mutex> lock(mutex_);
    const std::optional<Profile>& held = is_specific ? specific_ : general_;
    if (held && decoded.revision < held->revision && decoded.updated_us <= held->updated_us) {
      return;  // a superseded revision delivered late (a restarted server's is newer)
    }
    const std::optional<Profile> before = CurrentLocked();
    (is_specific ? specific_ : general_) = std::move(decoded);
    now = CurrentLocked();
    if (before && before->application == now->application && before->revision == now->revision &&
        before->updated_us == now->updated_us) {
      now.reset();  // a fallback key changed underneath the specific one: nothing new to serve
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++rejected_;
    last_error_ = e.what();
    return;
  }
  changed_.notify_all();
  if (now && on_update_) on_update_(*now);
}

std::optional<Profile> ProfileSubscription::CurrentLocked() const {
  if (specific_) return specific_;
  return general_;
}

std::optional<Profile> ProfileSubscription::Current() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return CurrentLocked();
}

std::optional<Profile> ProfileSubscription::WaitFor(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  // The application-independent key may arrive first; when it says this application has a key of
  // its own, that one is on its way (TRANSIENT_LOCAL delivers every key on match).
  changed_.wait_for(lock, timeout, [&] {
    if (specific_) return true;
    if (!general_) return false;
    const auto& apps = general_->applications;
    return application_.empty() || std::find(apps.begin(), apps.end(), application_) == apps.end();
  });
  return CurrentLocked();
}

std::optional<Profile> ProfileSubscription::WaitForChange(const Profile& known,
                                                          std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool changed = changed_.wait_for(lock, timeout, [&] {
    const auto current = CurrentLocked();
    return current &&
           (current->application != known.application || current->revision != known.revision);
  });
  if (!changed) return std::nullopt;
  return CurrentLocked();
}

bool ProfileSubscription::WaitForServer(std::chrono::milliseconds timeout) const {
  return reader_->WaitForWriters(1, timeout);
}

std::uint64_t ProfileSubscription::rejected_messages() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rejected_;
}

std::string ProfileSubscription::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

}  // namespace colocate::client
