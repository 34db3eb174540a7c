#include "server/core/state_publisher.hpp"

#include <iostream>
#include <vector>

#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "server/core/history_sentinel.hpp"
#include "server/publish/state_messages.hpp"
#include "storage/store.hpp"

namespace colocate::server {

StatePublisher::StatePublisher(dds::Participant& participant, const std::string& db_path,
                               std::string workbench, std::int64_t epoch)
    : workbench_(std::move(workbench)),
      reader_(db_path),
      profiles_(participant, dds::kUserProfileTopic, dds::StateWriterQos()),
      device_(participant, dds::kDeviceStateTopic, dds::StateWriterQos()) {
  if (epoch < 0 || epoch >= (std::int64_t{1} << 30)) {
    throw std::invalid_argument("epoch must be 0..2^30-1, got " + std::to_string(epoch));
  }
  first_revision_ = (epoch << 32) + 1;
  WriteHistorySentinel(profiles_);
  WriteHistorySentinel(device_);
}

namespace {

// Empties a state writer's history. Fast DDS 2.9's keyed KEEP_LAST 1 history sometimes keeps a
// superseded sample next to its key's newer one (the very first change a writer writes, and
// others: `colocate demo` showed revision 2 of alice's application-independent profile, without
// an application in its list, delivered to late-joining applications with revision 3, which
// then settled for it; tests/server/core
// ALateJoinerAfterManyRepublicationsGetsOnlyTheNewestOfEveryKey fails without this). Clearing and
// rewriting the current samples leaves exactly one per key. Readers still matched receive the
// rewritten samples again, with their revisions unchanged (the client library treats them as
// nothing new).
template <class PubSubType>
void ClearHistory(dds::Writer<PubSubType>& writer, const char* what) {
  std::size_t removed = 0;
  if (writer.get()->clear_history(&removed) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(std::string("clearing the ") + what + " writer's history failed");
  }
  WriteHistorySentinel(writer);
}

}  // namespace

void StatePublisher::ReplaceProfileHistory() {
  profile_history_incomplete_ = true;  // until every key is written again
  ClearHistory(profiles_, "profile");
  for (const auto& [key, message] : published_profiles_) profiles_.Write(message);
  profile_history_incomplete_ = false;
}

StatePublisher::RefreshReport StatePublisher::Refresh() {
  std::lock_guard<std::mutex> lock(mutex_);
  RefreshReport report;
  const std::int64_t now_us = storage::NowMicroseconds();
  reader_.BeginSnapshot();
  try {
    std::vector<std::pair<std::pair<std::string, std::string>, UserProfile>> changed;
    const std::vector<std::string> known_applications = reader_.Applications();
    std::vector<std::string> applications = known_applications;
    applications.insert(applications.begin(), std::string());  // the user's own profile
    for (const std::string& user : reader_.Users()) {
      for (const std::string& application : applications) {
        storage::ProfileQuery query;
        query.user = user;
        if (!application.empty()) query.application = application;
        query.workbench = workbench_;
        const storage::Profile profile = reader_.ActiveProfile(query);
        auto key = std::make_pair(user, application);
        auto it = published_profiles_.find(key);
        const std::int64_t revision =
            it == published_profiles_.end() ? first_revision_ : it->second.revision() + 1;
        UserProfile message;
        try {
          message = ToWireProfile(profile, workbench_, revision, now_us);
          message.applications(known_applications);
        } catch (const std::runtime_error& e) {
          std::cerr << "colocate-server: profile of user '" << user << "' application '"
                    << application << "' not published: " << e.what() << "\n";
          continue;
        }
        ++report.profiles_total;
        if (it != published_profiles_.end() && SameContent(it->second, message)) continue;
        changed.emplace_back(key, std::move(message));  // written below, with every other key
      }
    }
    for (auto& [key, message] : changed) published_profiles_[key] = std::move(message);
    if (!changed.empty() || profile_history_incomplete_) ReplaceProfileHistory();
    report.profiles_written = static_cast<int>(changed.size());
    publications_ += changed.size();
    // Every active device result of the workbench (the newest 10,000 active results of any
    // scope, as before, left old device results out once users and applications had more).
    std::vector<storage::ResultRecord> device_results = reader_.ActiveDeviceResults(workbench_);
    const std::int64_t revision =
        published_device_ ? published_device_->revision() + 1 : first_revision_;
    DeviceState state = ToWireDeviceState(workbench_, device_results, revision, now_us);
    if (!published_device_ || !SameContent(*published_device_, state) ||
        device_history_incomplete_) {
      device_history_incomplete_ = true;      // until the current state is written again
      ClearHistory(device_, "device state");  // one key: the sentinel and the current state
      device_.Write(state);
      device_history_incomplete_ = false;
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
