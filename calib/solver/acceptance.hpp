#pragma once

// The vocabulary of a stage's acceptance (issue 12): each check is a figure against its limit
// with a reason when it fails, and a verdict is the list of them. The stages' Accept* functions
// (calib/phantom/acceptance.hpp, calib/registration/acceptance.hpp) fill them; the server and
// the offline commands act on the verdict the same way (active or candidate, exit 0 or 3).

#include <string>
#include <vector>

#include "calib/solver/noise_model.hpp"

namespace colocate::calib {

// One acceptance check: a figure against its limit.
struct AcceptanceCheck {
  std::string name;    // the figure, unit in the name: "heldout_chi2_per_dof", "tip_stddev_mm"
  double value = 0.0;  // in the unit of the name
  double limit = 0.0;
  bool passed = false;
  std::string reason;  // why it failed, naming the likely cause; empty when passed
};

// A stage's verdict on one result.
struct AcceptanceVerdict {
  ResidualTest residual_test;  // the residuals against the declared noise
  std::vector<AcceptanceCheck> checks;

  bool accepted() const;
  // The failing checks' reasons joined by "; " (empty when accepted).
  std::string Reasons() const;
};

// The server's figure format: "4.53", "143.3", "0.00512".
std::string FormatAcceptanceFigure(double value);

// value <= limit; the reason "<name> <value> > <limit>" followed by ": <why>" when why is given.
AcceptanceCheck CheckAtMost(const std::string& name, double value, double limit,
                            const std::string& why = "");

// The two checks of a residual test, as the registration stages word them: "<name> <chi2/dof> >
// <critical> (residuals larger than the noise model allows: ...)" and "<name> <chi2/dof> far
// below 1 (residuals a fifth of the declared noise or less: ...)", the latter naming inches when
// `tracker` (a tracker left in the Fastrak's default unit).
// far_below_ratio is the test's (ResidualTestOptions), recorded as the lower check's limit.
std::vector<AcceptanceCheck> ResidualChecks(
    const std::string& name, const ResidualTest& test, bool tracker,
    double far_below_ratio = ResidualTestOptions{}.far_below_ratio);

}  // namespace colocate::calib
