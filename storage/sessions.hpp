#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "storage/measurements.hpp"

namespace colocate::storage {

// The devices of a workbench that calibration results and sessions refer to.
enum class DeviceKind { kPhantom, kTracker, kScreen, kProjector };

// A measurement session: a named run of one client recording one kind of measurement with one
// device, for a user and an application where they apply. The name is the session's identity
// (unique in the database): opening a session again with the same name and attributes returns
// the same session, with different attributes it is an error naming the attribute.
// Users and applications are created on first use; the workbench and device must exist.
struct SessionSpec {
  std::string name;
  MeasurementKind kind = MeasurementKind::kPhantomGrid;
  std::string workbench;
  std::string device;  // device name within the workbench
  std::optional<std::string> user;
  std::optional<std::string> application;
  std::string client;  // the recording client's id
  std::int64_t started_us = 0;
};

// A stored session, as read back.
struct SessionInfo {
  std::int64_t id = 0;
  SessionSpec spec;
  std::optional<std::int64_t> ended_us;
  std::int64_t sample_count = 0;
  std::optional<std::int64_t> max_seq;  // highest stored sequence number, none when empty
};

}  // namespace colocate::storage
