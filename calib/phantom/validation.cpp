#include "calib/phantom/validation.hpp"
#include "calib/solver/solve_deadline.hpp"

#include <cstdlib>
#include <stdexcept>

namespace colocate::calib {
namespace {

std::vector<GridSample> Select(const std::vector<GridSample>& samples,
                               const std::vector<int>& indices) {
  std::vector<GridSample> out;
  out.reserve(indices.size());
  for (const int i : indices) out.push_back(samples[static_cast<std::size_t>(i)]);
  return out;
}

struct HoldOutResult {
  PhantomCalibrationSummary fit;
  std::vector<double> nominal_distances;
  std::vector<double> calibrated_distances;
};

HoldOutResult FitAndPredict(const PhantomModel& model, const std::vector<GridSample>& samples,
                            const std::vector<int>& training, const std::vector<int>& held_out,
                            const PhantomCalibrationOptions& options) {
  HoldOutResult result;
  const std::vector<GridSample> test = Select(samples, held_out);
  for (std::size_t k = 0; k < test.size(); ++k) {
    bool grid_trained = false;
    for (const int i : training)
      grid_trained |= samples[static_cast<std::size_t>(i)].grid == test[k].grid;
    if (!grid_trained) {
      throw std::invalid_argument("held-out sample " + std::to_string(held_out[k]) +
                                  " is on grid " + std::to_string(test[k].grid) +
                                  ", which has no training samples");
    }
  }
  result.fit = CalibratePhantom(model, Select(samples, training), options);
  result.nominal_distances = PredictionDistances(model.table, result.fit.nominal_grid_poses, test);
  result.calibrated_distances = PredictionDistances(result.fit.table, result.fit.grid_poses, test);
  return result;
}

}  // namespace

ValidationScheme ValidationSchemeFromString(const std::string& text) {
  ValidationScheme scheme;
  if (text == "none" || text.empty()) return scheme;
  if (text == "every-third") {
    scheme.kind = ValidationScheme::Kind::kEveryThird;
    return scheme;
  }
  if (text.rfind("kfold:", 0) == 0) {
    const std::string k = text.substr(6);
    char* end = nullptr;
    const long folds = std::strtol(k.c_str(), &end, 10);
    if (k.empty() || end != k.c_str() + k.size() || folds < 2 || folds > 1000) {
      throw std::invalid_argument("kfold:K needs an integer K of at least 2, got '" + k + "'");
    }
    scheme.kind = ValidationScheme::Kind::kKFold;
    scheme.folds = static_cast<int>(folds);
    return scheme;
  }
  throw std::invalid_argument("unknown validation '" + text +
                              "' (known: none, every-third, kfold:K)");
}

std::string ToString(const ValidationScheme& scheme) {
  switch (scheme.kind) {
    case ValidationScheme::Kind::kNone:
      return "none";
    case ValidationScheme::Kind::kEveryThird:
      return "every-third";
    case ValidationScheme::Kind::kKFold:
      return "kfold:" + std::to_string(scheme.folds);
  }
  return "none";
}

ValidatedCalibration CalibrateAndValidate(const PhantomModel& model,
                                          const std::vector<GridSample>& samples,
                                          const PhantomCalibrationOptions& options,
                                          const ValidationScheme& scheme) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("PHANToM calibration: " + why);
  const SolveDeadline deadline(options.max_solve_seconds);
  ValidatedCalibration out;
  out.validation.scheme = scheme;
  const int n = static_cast<int>(samples.size());
  std::vector<int> all;
  for (int i = 0; i < n; ++i) all.push_back(i);

  switch (scheme.kind) {
    case ValidationScheme::Kind::kNone:
      out.fit = CalibratePhantom(model, samples, options);
      out.training = all;
      return out;
    case ValidationScheme::Kind::kEveryThird: {
      std::vector<int> held_out;
      for (int i = 0; i < n; ++i)
        (IsEstimateTraining(scheme, i) ? out.training : held_out).push_back(i);
      HoldOutResult r = FitAndPredict(model, samples, out.training, held_out, options);
      out.fit = std::move(r.fit);
      out.validation.held_out = held_out;
      out.validation.distances_mm = r.calibrated_distances;
      out.validation.nominal_distances_mm = r.nominal_distances;
      out.validation.nominal = ComputeErrorMetrics(r.nominal_distances);
      out.validation.calibrated = ComputeErrorMetrics(r.calibrated_distances);
      return out;
    }
    case ValidationScheme::Kind::kKFold: {
      if (scheme.folds < 2 || scheme.folds > n) {
        throw std::invalid_argument("kfold:" + std::to_string(scheme.folds) + " needs 2 <= K <= " +
                                    std::to_string(n) + " (the number of samples)");
      }
      std::vector<double> nominal, calibrated;
      for (int fold = 0; fold < scheme.folds; ++fold) {
        if (fold > 0) {
          deadline.Check("after fold " + std::to_string(fold) + " of " +
                         std::to_string(scheme.folds));
        }
        std::vector<int> training, held_out;
        for (int i = 0; i < n; ++i) (i % scheme.folds == fold ? held_out : training).push_back(i);
        const HoldOutResult r = FitAndPredict(model, samples, training, held_out, options);
        out.validation.per_fold.push_back(ComputeErrorMetrics(r.calibrated_distances));
        out.validation.held_out.insert(out.validation.held_out.end(), held_out.begin(),
                                       held_out.end());
        nominal.insert(nominal.end(), r.nominal_distances.begin(), r.nominal_distances.end());
        calibrated.insert(calibrated.end(), r.calibrated_distances.begin(),
                          r.calibrated_distances.end());
      }
      out.validation.distances_mm = calibrated;
      out.validation.nominal_distances_mm = nominal;
      out.validation.nominal = ComputeErrorMetrics(nominal);
      out.validation.calibrated = ComputeErrorMetrics(calibrated);
      deadline.Check("after the " + std::to_string(scheme.folds) + " folds");
      out.fit = CalibratePhantom(model, samples, options);
      out.training = all;
      return out;
    }
  }
  return out;
}

}  // namespace colocate::calib
