#include "clients/lib/profile_subscription.hpp"

#include <algorithm>
#include <vector>

#include "clients/lib/profile_composition.hpp"
#include "clients/lib/state_filter.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "idl/wire/wire.hpp"

namespace colocate::client {

namespace {

// The profile topic through the filter `user = %0`, or, for an application,
// `user = %0 OR (user = '' AND application = %1)`: the user's keys and the application's
// defaults; given a workbench, only its samples (`workbench = ... AND (...)`). A value the
// filter cannot quote gets the plain topic (OnSample checks anyway).
eprosima::fastdds::dds::TopicDescription* ProfileTopic(dds::Participant& participant,
                                                       const std::string& user,
                                                       const std::string& application,
                                                       const std::string& workbench) {
  if (application.empty() && workbench.empty()) {
    return detail::KeyFilteredTopic<dds::UserProfileType>(participant, dds::kUserProfileTopic,
                                                          "user", user);
  }
  eprosima::fastdds::dds::TypeSupport type = dds::TypeSupportOf<dds::UserProfileType>();
  for (const std::string* value : {&user, &application, &workbench}) {
    if (value->find('\'') != std::string::npos) {
      return participant.GetTopic(dds::kUserProfileTopic, type);
    }
  }
  std::string expression = application.empty()
                               ? std::string("user = %0")
                               : std::string("(user = %0 OR (user = %1 AND application = %2))");
  std::vector<std::string> parameters{"'" + user + "'"};
  if (!application.empty()) {
    parameters.push_back("''");
    parameters.push_back("'" + application + "'");
  }
  if (!workbench.empty()) {
    expression = "workbench = %" + std::to_string(parameters.size()) + " AND " + expression;
    parameters.push_back("'" + workbench + "'");
  }
  return participant.GetFilteredTopic(
      std::string(dds::kUserProfileTopic) + "/user+defaults=" + detail::HexOf(user) + "," +
          detail::HexOf(application) + "@" + detail::HexOf(workbench),
      dds::kUserProfileTopic, type, expression, parameters);
}

}  // namespace

ProfileSubscription::ProfileSubscription(Connection& connection, std::string user,
                                         std::string application, Callback on_update,
                                         std::string workbench)
    : user_(std::move(user)),
      application_(std::move(application)),
      workbench_(std::move(workbench)),
      on_update_(std::move(on_update)) {
  wire::CheckName(user_, "user");
  wire::CheckName(application_, "application", /*allow_empty=*/true);
  wire::CheckName(workbench_, "workbench", /*allow_empty=*/true);
  gate_ = std::make_unique<dds::ServerWriterGate<UserProfile>>(
      connection.participant(), dds::kUserProfileTopic,
      [this](const UserProfile& message) { OnSample(message); });
  reader_ = std::make_unique<dds::Reader<dds::UserProfileType>>(
      connection.participant(),
      ProfileTopic(connection.participant(), user_, application_, workbench_),
      dds::StateReaderQos(),
      [this](const UserProfile& message, const eprosima::fastdds::dds::SampleInfo& info) {
        gate_->Offer(message, info);
      });
}

ProfileSubscription::~ProfileSubscription() {
  reader_.reset();
  gate_.reset();
}

void ProfileSubscription::OnSample(const UserProfile& message) {
  // Which of this subscription's keys the sample is (anything else: the filter should have
  // dropped it).
  std::optional<Profile>* slot = nullptr;
  if (message.user() == user_ && message.application().empty()) {
    slot = &own_;
  } else if (!application_.empty() && message.user() == user_ &&
             message.application() == application_) {
    slot = &specific_;
  } else if (!application_.empty() && message.user().empty() &&
             message.application() == application_) {
    slot = &defaults_;
  }
  if (slot == nullptr) return;
  if (!workbench_.empty() && message.workbench() != workbench_) return;  // another workbench's
  if (workbench_.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (seen_workbench_.empty()) seen_workbench_ = message.workbench();
    if (message.workbench() != seen_workbench_ && !two_workbenches_) {
      two_workbenches_ = true;
      last_error_ = "profiles of two workbenches ('" + seen_workbench_ + "' and '" +
                    message.workbench() +
                    "') are published on this domain and partition: name the workbench";
    }
    if (two_workbenches_) {
      changed_.notify_all();
      return;
    }
  }
  std::optional<Profile> now;
  try {
    Profile decoded = DecodeProfile(message);
    if (slot == &defaults_) {
      for (const ResultRef& ref : decoded.results) {
        if (ref.kind == RESULT_VIEW) {
          throw wire::WireError("results", "application '" + application_ +
                                               "''s defaults hold a view result; eyes belong "
                                               "to a user");
        }
      }
    }
    std::lock_guard<std::mutex> lock(mutex_);
    const std::optional<Profile>& held = *slot;
    if (held && decoded.revision < held->revision && decoded.updated_us <= held->updated_us) {
      return;  // a superseded revision delivered late (a restarted server's is newer)
    }
    const std::optional<Profile> before = CurrentLocked();
    *slot = std::move(decoded);
    now = CurrentLocked();
    if (before && now && before->application == now->application &&
        before->revision == now->revision && before->updated_us == now->updated_us &&
        before->defaults_revision == now->defaults_revision) {
      now.reset();  // a key changed underneath the one served: nothing new to serve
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
  if (two_workbenches_) return std::nullopt;
  if (specific_) return specific_;
  if (!own_) return std::nullopt;
  if (application_.empty()) return own_;
  return ComposeProfile(*own_, defaults_ ? &*defaults_ : nullptr, application_);
}

std::optional<Profile> ProfileSubscription::Current() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return CurrentLocked();
}

std::optional<Profile> ProfileSubscription::WaitFor(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  // Samples of several keys are not taken in the order the server wrote them (Fast DDS takes
  // available samples by instance), so the user's own key says what else to wait for: the
  // pair's key when the application has one with this user, else the application's defaults
  // when it has them.
  auto listed = [&](const std::vector<std::string>& apps) {
    return std::find(apps.begin(), apps.end(), application_) != apps.end();
  };
  changed_.wait_for(lock, timeout, [&] {
    if (two_workbenches_) return true;
    if (specific_) return true;
    if (!own_) return false;
    if (application_.empty()) return true;
    if (listed(own_->applications)) return false;
    return !listed(own_->application_defaults) || defaults_.has_value();
  });
  return CurrentLocked();
}

std::optional<Profile> ProfileSubscription::WaitForChange(const Profile& known,
                                                          std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool changed = changed_.wait_for(lock, timeout, [&] {
    const auto current = CurrentLocked();
    return current &&
           (current->application != known.application || current->revision != known.revision ||
            current->defaults_revision != known.defaults_revision);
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
