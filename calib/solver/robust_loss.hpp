#pragma once

#include <memory>
#include <string>

namespace ceres {
class LossFunction;
}

namespace colocate::calib {

// A robust loss for the refinement steps of the registration solvers. The loss acts on the
// squared length s = |r|^2 of each sample's residual vector r (in mm), with `scale_mm` the
// residual length at which it starts to down-weight: Huber is quadratic below the scale and
// linear above, Cauchy grows logarithmically. Invariant: scale_mm > 0 when kind != kNone.
struct RobustLoss {
  enum class Kind { kNone, kHuber, kCauchy };
  Kind kind = Kind::kNone;
  double scale_mm = 1.0;

  bool robust() const { return kind != Kind::kNone; }
  // "none", "huber:1", "cauchy:2.5" (the form the command line accepts).
  std::string ToString() const;
};

// Parses "none", "huber:SCALE_MM" or "cauchy:SCALE_MM". Throws std::invalid_argument naming the
// text and the reason (unknown kind, missing, non-finite or non-positive scale).
RobustLoss ParseRobustLoss(const std::string& text);

// The Ceres loss for `loss` (nullptr for kNone, i.e. plain squares). Throws
// std::invalid_argument for a non-positive or non-finite scale.
std::unique_ptr<ceres::LossFunction> MakeCeresLoss(const RobustLoss& loss);

// Weight the loss gives a residual of length `residual_mm`: rho'(s) with s = residual^2, i.e.
// 1 for squares and inside Huber's scale, smaller outside. Used for reporting outliers.
double RobustWeight(const RobustLoss& loss, double residual_mm);

}  // namespace colocate::calib
