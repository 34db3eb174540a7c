#pragma once

// Helpers for the Options structs' IsValid(std::string* error) (Ceres' convention): each check
// returns true when the value is acceptable, else false with *error set to "<name>: <reason>"
// (error may be null). Header-only.

#include <cmath>
#include <string>

namespace colocate::calib::option_checks {

inline bool Fail(const char* name, const std::string& reason, std::string* error) {
  if (error != nullptr) *error = std::string(name) + ": " + reason;
  return false;
}
// Finite and > 0.
inline bool Positive(double value, const char* name, std::string* error) {
  return (std::isfinite(value) && value > 0.0) ||
         Fail(name, "expected a finite number > 0, got " + std::to_string(value), error);
}
// Finite and >= 0.
inline bool NonNegative(double value, const char* name, std::string* error) {
  return (std::isfinite(value) && value >= 0.0) ||
         Fail(name, "expected a finite number >= 0, got " + std::to_string(value), error);
}
inline bool AtLeast(long value, long minimum, const char* name, std::string* error) {
  return value >= minimum ||
         Fail(name,
              "expected at least " + std::to_string(minimum) + ", got " + std::to_string(value),
              error);
}
// Finite and >= minimum, the reason naming what the minimum is ("min_eye_separation_mm").
inline bool AtLeastOther(double value, double minimum, const char* minimum_name, const char* name,
                         std::string* error) {
  return (std::isfinite(value) && value >= minimum) ||
         Fail(name,
              "expected a finite number >= " + std::string(minimum_name) + " (" +
                  std::to_string(minimum) + "), got " + std::to_string(value),
              error);
}
// Finite and within [lo, hi].
inline bool Within(double value, double lo, double hi, const char* name, std::string* error) {
  return (std::isfinite(value) && value >= lo && value <= hi) ||
         Fail(name,
              "expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "], got " + std::to_string(value),
              error);
}

}  // namespace colocate::calib::option_checks
