#pragma once

// The live status line of `colocate acquire` at a terminal (over ssh too): one line kept at the
// bottom with plain ANSI (`\r` and `ESC[K`, erase to the end of the line; no curses), showing
// how still the device is, how long it has been held, the samples so far, the coverage and the
// stage's preliminary result. Event lines still print above it: the line is cleared before one
// is printed and redrawn after. Only when standard output is a terminal and not --json nor
// --no-live: piped output is byte for byte what it is without it.
#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <cstdint>
#include <string>

namespace colocate::cli {

// Whether the live line is wanted: standard output a terminal (isatty), TERM not "dumb", not
// --json and not --no-live.
bool LiveWanted(bool json, bool no_live);

// The status line. Invariant: when disabled nothing is ever written; when enabled and shown,
// the cursor is at the end of the status line (the line holds nothing else).
class LiveStatus {
 public:
  // Options: the least time between two redraws of a changed line (default 100 ms: an ssh link
  // is not flooded at the device's 120 Hz).
  explicit LiveStatus(bool enabled,
                      std::chrono::milliseconds min_interval = std::chrono::milliseconds(100));
  ~LiveStatus() { Stop(); }
  LiveStatus(const LiveStatus&) = delete;
  LiveStatus& operator=(const LiveStatus&) = delete;

  bool enabled() const { return enabled_; }
  // New content; drawn now unless the last draw was less than min_interval ago (then at the
  // next Set or Redraw after it). `force`: drawn now regardless.
  void Set(const std::string& text, bool force = false);
  // Clears the shown line (the cursor at its start), before an event line is printed.
  void Clear();
  // Draws the current content again (after an event line).
  void Redraw();
  // Clears the line for good: nothing is drawn after it (the end's messages).
  void Stop();

 private:
  void Draw();
  bool enabled_;
  std::chrono::milliseconds min_interval_;
  std::string text_;
  bool shown_ = false;
  bool dirty_ = false;
  std::chrono::steady_clock::time_point last_draw_{};
};

// How long a device has been held: the run of readings ending now that all lie within the
// bounds of the run's first reading (the tracker: position_mm and rotation_rad of its pose;
// the arm: joint_rad on every joint), measured in the device's own time.
class HoldTimer {
 public:
  HoldTimer(double position_mm, double rotation_rad)
      : bound_a_(position_mm), bound_b_(rotation_rad) {}
  // A tracker record; `t_s` its time (record index / rate).
  void Add(const Eigen::Isometry3d& X, double t_s);
  // An arm sample (bound_a: joint_rad); `t_s` the stream's own time stamp.
  void Add(const std::array<double, 6>& psi_rad, double t_s);
  double held_s() const { return started_ ? last_s_ - start_s_ : 0.0; }

 private:
  double bound_a_, bound_b_;
  bool started_ = false;
  double start_s_ = 0.0, last_s_ = 0.0;
  Eigen::Isometry3d anchor_ = Eigen::Isometry3d::Identity();
  std::array<double, 6> anchor_psi_{};
};

}  // namespace colocate::cli
