#pragma once

// What `colocate acquire` reads from: the tracker (a Fastrak on a serial line, or its byte log)
// as parsed from --tracker, and how it reports progress (text or JSON lines).
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clients/devices/fastrak/fastrak_device.hpp"

namespace colocate::cli {

// --tracker fastrak:DEVICE[,baud=B,units=cm|in,format=ascii|binary,orientation=...,station=N]
// or fastrak-log:FILE, parsed. Invariant: `station` (and extra_station when set) and no other
// is enabled in options.config.
struct TrackerSpec {
  bool log = false;
  std::string path;
  devices::fastrak::FastrakDeviceOptions options;
  int station = 1;
  // A second station read together with it (an eye alignment's head receiver); 0: none.
  int extra_station = 0;
  bool Wanted(int s) const { return s == station || s == extra_station; }
};
// Throws UsageError naming the key and what it must be.
TrackerSpec ParseTrackerSpec(const std::string& text);

// The records of the spec's station (and extra station, interleaved as they arrive), live
// (configured, continuous mode) or from a byte log.
class TrackerSource {
 public:
  // Throws SerialError (cannot open/configure) or std::runtime_error (a bad log).
  TrackerSource(const TrackerSpec& spec, std::chrono::milliseconds silence);
  ~TrackerSource();
  int enabled_stations() const;
  bool at_end() const;
  // The stations' records arriving within `wait` (a log: its next ones). Throws
  // SerialDisconnected, or FastrakTimeout when nothing of them arrived for `silence`.
  std::vector<devices::fastrak::FastrakRecord> Next(std::chrono::milliseconds wait);
  // The reader paused on purpose (a solve between rounds): silence counts from now.
  void Resume() { last_record_ = std::chrono::steady_clock::now(); }

 private:
  TrackerSpec spec_;
  std::chrono::milliseconds silence_;
  std::unique_ptr<devices::fastrak::FastrakDevice> device_;
  devices::fastrak::FastrakLog log_;
  std::size_t next_ = 0;
  std::chrono::steady_clock::time_point last_record_;
};

class LiveStatus;

// Prints events as JSON lines (--json: the fields and "event": name) or as text; with a live
// status line (set_live), each text line is printed above it (the line cleared first, redrawn
// after).
class Events {
 public:
  explicit Events(bool as_json) : json_(as_json) {}
  void Emit(const std::string& name, nlohmann::json fields, const std::string& text);
  // The status line to keep below the text lines (not owned; nullptr: none).
  void set_live(LiveStatus* live) { live_ = live; }

 private:
  bool json_;
  LiveStatus* live_ = nullptr;
};

std::string Fixed(double v, int digits = 1);

}  // namespace colocate::cli
