#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "clients/lib/connection.hpp"
#include "clients/lib/device_calibration.hpp"
#include "idl/colocatePubSubTypes.h"
#include "idl/dds/endpoint.hpp"
#include "idl/dds/server_writer_gate.hpp"
#include "idl/dds/topics.hpp"

namespace colocate::client {

// Follows the device state of one workbench (TRANSIENT_LOCAL, one sample per workbench key):
// the PHANToM table, the tracker registration and correction table, the screen registration.
// Only that workbench's key reaches the reader (content filter `workbench = %0`, and a
// reader-side check). With DDS-Security, only samples written by a server identity are read
// (dds::ServerWriterGate). Thread-safe; the callback runs on a Fast DDS thread (as
// ProfileSubscription's), one call at a time.
class DeviceStateSubscription {
 public:
  using Callback = std::function<void(const DeviceCalibration&)>;

  // Throws std::invalid_argument for a workbench that is not a valid name (1..64 characters).
  DeviceStateSubscription(Connection& connection, std::string workbench, Callback on_update = {});
  ~DeviceStateSubscription();
  DeviceStateSubscription(const DeviceStateSubscription&) = delete;
  DeviceStateSubscription& operator=(const DeviceStateSubscription&) = delete;

  // The current state, waiting up to `timeout` for the first one; nullptr when none arrived.
  // Shared: a correction table can be large, and the snapshot stays valid after an update.
  std::shared_ptr<const DeviceCalibration> WaitFor(std::chrono::milliseconds timeout) const;
  // Waits until a revision other than `known_revision` is current.
  std::shared_ptr<const DeviceCalibration> WaitForRevisionOtherThan(
      std::int64_t known_revision, std::chrono::milliseconds timeout) const;
  std::shared_ptr<const DeviceCalibration> Current() const;
  // True once a server's state writer is matched (it then delivers the current state).
  bool WaitForServer(std::chrono::milliseconds timeout) const;
  std::uint64_t rejected_messages() const;
  std::string last_error() const;
  // With DDS-Security: samples refused because their writer is not a server identity.
  std::uint64_t refused_writers() const { return gate_->refused(); }
  const std::string& workbench() const { return workbench_; }

 private:
  void OnSample(const DeviceState& message);

  std::string workbench_;
  Callback on_update_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::shared_ptr<const DeviceCalibration> current_;
  std::uint64_t rejected_ = 0;
  std::string last_error_;
  // Declared last: destroyed first (the reader, then the gate it offers samples to), so no
  // callback runs into destroyed members.
  std::unique_ptr<dds::ServerWriterGate<DeviceState>> gate_;
  std::unique_ptr<dds::Reader<dds::DeviceStateType>> reader_;
};

}  // namespace colocate::client
