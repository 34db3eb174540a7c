#include "clients/cli/acquire_live.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

namespace colocate::cli {

bool LiveWanted(bool json, bool no_live) {
  if (json || no_live || ::isatty(STDOUT_FILENO) != 1) return false;
  const char* term = std::getenv("TERM");
  return term == nullptr || std::string(term) != "dumb";
}

LiveStatus::LiveStatus(bool enabled, std::chrono::milliseconds min_interval)
    : enabled_(enabled), min_interval_(min_interval) {}

void LiveStatus::Set(const std::string& text, bool force) {
  if (!enabled_) return;
  if (text != text_) {
    text_ = text;
    dirty_ = true;
  }
  if (dirty_ && (force || std::chrono::steady_clock::now() - last_draw_ >= min_interval_)) Draw();
}

void LiveStatus::Clear() {
  if (!enabled_ || !shown_) return;
  std::cout << "\r\x1b[K" << std::flush;
  shown_ = false;
  dirty_ = true;
}

void LiveStatus::Redraw() {
  if (enabled_ && !text_.empty()) Draw();
}

void LiveStatus::Stop() {
  Clear();
  enabled_ = false;
}

void LiveStatus::Draw() {
  // One line only: a line longer than the terminal would wrap and `\r` would redraw only its
  // last part, so it is cut to the width (80 when the terminal does not say).
  std::size_t width = 80;
  winsize w{};
  if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0) width = w.ws_col;
  std::string line = text_;
  if (line.size() > width - 1) line.resize(width - 1);
  std::cout << "\r\x1b[K" << line << std::flush;
  shown_ = true;
  dirty_ = false;
  last_draw_ = std::chrono::steady_clock::now();
}

void HoldTimer::Add(const Eigen::Isometry3d& X, double t_s) {
  const bool within =
      started_ && (X.translation() - anchor_.translation()).norm() <= bound_a_ &&
      Eigen::AngleAxisd(X.linear().transpose() * anchor_.linear()).angle() <= bound_b_;
  if (!within) {
    started_ = true;
    anchor_ = X;
    start_s_ = t_s;
  }
  last_s_ = t_s;
}

void HoldTimer::Add(const std::array<double, 6>& psi_rad, double t_s) {
  bool within = started_;
  for (std::size_t j = 0; j < 6 && within; ++j) {
    within = std::abs(psi_rad[j] - anchor_psi_[j]) <= bound_a_;
  }
  if (!within) {
    started_ = true;
    anchor_psi_ = psi_rad;
    start_s_ = t_s;
  }
  last_s_ = t_s;
}

}  // namespace colocate::cli
