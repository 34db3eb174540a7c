#pragma once

// A whole solve's wall-clock budget (issue 12). A stage that runs several fits (the tracker's
// cross-validated table, the PHANToM's k-fold validation) checks it between them, so a solve
// whose data or options would take many minutes stops with an error naming where it was instead
// of holding a solver thread. Ceres' own budget (kSolveDeadlineSeconds) bounds each nonlinear
// solve inside. Header-only.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace colocate::calib {

// What SolveDeadline::Check throws: a solve that ran out of its budget (not bad input: the same
// data may solve with a larger budget or fewer samples).
class SolveDeadlineExceeded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Invariant: a deadline made with seconds > 0 expires that long after it was made; a default
// one never expires.
class SolveDeadline {
 public:
  using Clock = std::chrono::steady_clock;

  SolveDeadline() = default;  // never expires

  // Expires `seconds` from now. Throws std::invalid_argument unless seconds is finite and > 0.
  explicit SolveDeadline(double seconds) : seconds_(seconds), start_(Clock::now()) {
    if (!std::isfinite(seconds) || !(seconds > 0.0)) {
      throw std::invalid_argument("solve deadline: expected a finite number of seconds > 0, got " +
                                  std::to_string(seconds));
    }
  }

  double ElapsedSeconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  bool Expired() const { return seconds_ > 0.0 && ElapsedSeconds() > seconds_; }

  // Throws SolveDeadlineExceeded "the solve's deadline of <S> s passed <where> (<E> s in)" when
  // expired; `where` says what was done ("after the registration").
  void Check(const std::string& where) const {
    if (!Expired()) return;
    char figures[96];
    std::snprintf(figures, sizeof figures, "%.3g s passed %s (%.3g s in)", seconds_, where.c_str(),
                  ElapsedSeconds());
    throw SolveDeadlineExceeded(std::string("the solve's deadline of ") + figures +
                                ": use fewer samples, a coarser table or a larger deadline");
  }

 private:
  double seconds_ = 0.0;  // 0: never expires
  Clock::time_point start_ = Clock::now();
};

}  // namespace colocate::calib
