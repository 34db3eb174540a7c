#include "calib/solver/robust_loss.hpp"

#include <ceres/loss_function.h>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace colocate::calib {
namespace {

void CheckScale(double scale_mm, const std::string& what) {
  if (!std::isfinite(scale_mm) || scale_mm <= 0.0) {
    throw std::invalid_argument(what + ": the loss scale must be a positive number of mm, got " +
                                std::to_string(scale_mm));
  }
}

// Shortest decimal form that reads back as the same scale ("1", "0.75").
std::string FormatScale(double scale_mm) {
  std::ostringstream out;
  out << std::setprecision(17) << scale_mm;
  for (int precision = 1; precision < 17; ++precision) {
    std::ostringstream shorter;
    shorter << std::setprecision(precision) << scale_mm;
    if (std::strtod(shorter.str().c_str(), nullptr) == scale_mm) return shorter.str();
  }
  return out.str();
}

}  // namespace

std::string RobustLoss::ToString() const {
  switch (kind) {
    case Kind::kNone:
      return "none";
    case Kind::kHuber:
      return "huber:" + FormatScale(scale_mm);
    case Kind::kCauchy:
      return "cauchy:" + FormatScale(scale_mm);
  }
  return "none";
}

RobustLoss ParseRobustLoss(const std::string& text) {
  if (text == "none" || text.empty()) return {};
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon);
  RobustLoss loss;
  if (name == "huber") {
    loss.kind = RobustLoss::Kind::kHuber;
  } else if (name == "cauchy") {
    loss.kind = RobustLoss::Kind::kCauchy;
  } else {
    throw std::invalid_argument("loss '" + text +
                                "': unknown kind (expected none, huber:SCALE_MM or "
                                "cauchy:SCALE_MM)");
  }
  if (colon == std::string::npos) {
    throw std::invalid_argument("loss '" + text + "': missing scale in mm (e.g. " + name + ":1.0)");
  }
  const std::string scale_text = text.substr(colon + 1);
  char* end = nullptr;
  const double scale = std::strtod(scale_text.c_str(), &end);
  if (scale_text.empty() || end != scale_text.c_str() + scale_text.size()) {
    throw std::invalid_argument("loss '" + text + "': scale '" + scale_text + "' is not a number");
  }
  CheckScale(scale, "loss '" + text + "'");
  loss.scale_mm = scale;
  return loss;
}

std::unique_ptr<ceres::LossFunction> MakeCeresLoss(const RobustLoss& loss) {
  switch (loss.kind) {
    case RobustLoss::Kind::kNone:
      return nullptr;
    case RobustLoss::Kind::kHuber:
      CheckScale(loss.scale_mm, "Huber loss");
      return std::make_unique<ceres::HuberLoss>(loss.scale_mm);
    case RobustLoss::Kind::kCauchy:
      CheckScale(loss.scale_mm, "Cauchy loss");
      return std::make_unique<ceres::CauchyLoss>(loss.scale_mm);
  }
  return nullptr;
}

double RobustWeight(const RobustLoss& loss, double residual_mm) {
  const auto ceres_loss = MakeCeresLoss(loss);
  if (!ceres_loss) return 1.0;
  double rho[3];
  ceres_loss->Evaluate(residual_mm * residual_mm, rho);
  return rho[1];
}

}  // namespace colocate::calib
