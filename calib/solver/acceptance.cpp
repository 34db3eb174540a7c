#include "calib/solver/acceptance.hpp"

#include <cmath>
#include <cstdio>

namespace colocate::calib {

bool AcceptanceVerdict::accepted() const {
  for (const auto& check : checks) {
    if (!check.passed) return false;
  }
  return true;
}

std::string AcceptanceVerdict::Reasons() const {
  std::string reasons;
  for (const auto& check : checks) {
    if (!check.passed) reasons += (reasons.empty() ? "" : "; ") + check.reason;
  }
  return reasons;
}

std::string FormatAcceptanceFigure(double value) {
  char buffer[64];
  const double magnitude = std::abs(value);
  std::snprintf(buffer, sizeof buffer,
                magnitude >= 100.0  ? "%.1f"
                : magnitude >= 0.01 ? "%.2f"
                                    : "%.3g",
                value);
  return buffer;
}

AcceptanceCheck CheckAtMost(const std::string& name, double value, double limit,
                            const std::string& why) {
  // NaN fails: a figure that could not be computed is no reason to accept.
  AcceptanceCheck check{name, value, limit, value <= limit, ""};
  if (!check.passed) {
    check.reason = name + " " + FormatAcceptanceFigure(value) + " > " +
                   FormatAcceptanceFigure(limit) + (why.empty() ? "" : ": " + why);
  }
  return check;
}

std::vector<AcceptanceCheck> ResidualChecks(const std::string& name, const ResidualTest& test,
                                            bool tracker, double far_below_ratio) {
  AcceptanceCheck above{name, test.chi2_per_dof, test.critical_per_dof, test.consistent, ""};
  if (!above.passed) {
    above.reason = name + " " + FormatAcceptanceFigure(test.chi2_per_dof) + " > " +
                   FormatAcceptanceFigure(test.critical_per_dof) +
                   " (residuals larger than the noise model allows: a slip, an outlier, data of "
                   "another stage, or a noise model set too low)";
  }
  AcceptanceCheck below{name + "_min", test.chi2_per_dof, far_below_ratio, !test.far_below, ""};
  if (!below.passed) {
    below.reason =
        name + " " + FormatAcceptanceFigure(test.chi2_per_dof) +
        " far below 1 (residuals a fifth of the declared noise or less: " +
        (tracker ? std::string("positions look like inches, the Fastrak's default unit; ")
                 : std::string()) +
        "or the noise model is set too high)";
  }
  return {above, below};
}

}  // namespace colocate::calib
