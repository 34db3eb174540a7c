#include "clients/lib/device_state_subscription.hpp"

#include "clients/lib/state_filter.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "idl/wire/wire.hpp"

namespace colocate::client {

DeviceStateSubscription::DeviceStateSubscription(Connection& connection, std::string workbench,
                                                 Callback on_update)
    : workbench_(std::move(workbench)), on_update_(std::move(on_update)) {
  wire::CheckName(workbench_, "workbench");
  auto* topic = detail::KeyFilteredTopic<dds::DeviceStateType>(
      connection.participant(), dds::kDeviceStateTopic, "workbench", workbench_);
  gate_ = std::make_unique<dds::ServerWriterGate<DeviceState>>(
      connection.participant(), dds::kDeviceStateTopic,
      [this](const DeviceState& message) { OnSample(message); });
  reader_ = std::make_unique<dds::Reader<dds::DeviceStateType>>(
      connection.participant(), topic, dds::StateReaderQos(),
      [this](const DeviceState& message, const eprosima::fastdds::dds::SampleInfo& info) {
        gate_->Offer(message, info);
      });
}

DeviceStateSubscription::~DeviceStateSubscription() {
  reader_.reset();
  gate_.reset();
}

void DeviceStateSubscription::OnSample(const DeviceState& message) {
  if (message.workbench() != workbench_) return;
  std::shared_ptr<const DeviceCalibration> decoded;
  try {
    decoded = std::make_shared<const DeviceCalibration>(DecodeDeviceState(message));
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++rejected_;
    last_error_ = e.what();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (current_ && decoded->revision < current_->revision &&
        decoded->updated_us <= current_->updated_us) {
      return;  // a superseded revision delivered late (a restarted server's is newer)
    }
    current_ = decoded;
  }
  changed_.notify_all();
  if (on_update_) on_update_(*decoded);
}

std::shared_ptr<const DeviceCalibration> DeviceStateSubscription::Current() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return current_;
}

std::shared_ptr<const DeviceCalibration> DeviceStateSubscription::WaitFor(
    std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return current_ != nullptr; });
  return current_;
}

std::shared_ptr<const DeviceCalibration> DeviceStateSubscription::WaitForRevisionOtherThan(
    std::int64_t known_revision, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!changed_.wait_for(lock, timeout, [&] {
        return current_ != nullptr && current_->revision != known_revision;
      })) {
    return nullptr;
  }
  return current_;
}

bool DeviceStateSubscription::WaitForServer(std::chrono::milliseconds timeout) const {
  return reader_->WaitForWriters(1, timeout);
}

std::uint64_t DeviceStateSubscription::rejected_messages() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rejected_;
}

std::string DeviceStateSubscription::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

}  // namespace colocate::client
