#pragma once

#include <string>
#include <vector>

#include "calib/phantom/phantom_calibration.hpp"

namespace colocate::calib {

// How samples are held out to validate a calibration.
//  kNone:       no validation.
//  kEveryThird: the paper's scheme: samples 2, 5, 8, ... (every third, in input order) are held
//               out; the estimate is the fit to the other two thirds.
//  kKFold:      sample i belongs to fold i mod K; each fold is predicted by a fit to the others
//               (its grids' poses included); the estimate is the fit to all samples.
struct ValidationScheme {
  enum class Kind { kNone, kEveryThird, kKFold };
  Kind kind = Kind::kNone;
  int folds = 0;  // K for kKFold, at least 2
};

// The scheme the server's PHANToM solve validates with unless its options say otherwise
// ("validate"), and so the one a live acquisition predicts the server's figures for.
inline constexpr const char* kDefaultPhantomValidation = "every-third";

// Whether sample `index` (input order) is among those the scheme's estimate is fitted to: every
// third one (2, 5, 8, ...) is not with kEveryThird; every sample is with kNone and kKFold (whose
// estimate is the fit to all samples).
inline bool IsEstimateTraining(const ValidationScheme& scheme, int index) {
  return scheme.kind != ValidationScheme::Kind::kEveryThird || index % 3 != 2;
}

// Parses "none", "every-third" or "kfold:K"; throws std::invalid_argument otherwise.
ValidationScheme ValidationSchemeFromString(const std::string& text);
std::string ToString(const ValidationScheme& scheme);

// Errors of the nominal and calibrated models on samples not used in their fit.
struct ValidationReport {
  ValidationScheme scheme;
  ErrorMetrics nominal;       // nominal table; grid poses fitted rigidly on the training samples
  ErrorMetrics calibrated;    // the fit(s) to the training samples
  std::vector<int> held_out;  // sample indices in the held-out set(s), order of distances_mm
  std::vector<double> distances_mm;          // calibrated distance of each held-out sample
  std::vector<double> nominal_distances_mm;  // the nominal table's, same order (Figure 7)
  std::vector<ErrorMetrics> per_fold;        // kKFold: one entry per fold
};

// A calibration together with its validation.
struct ValidatedCalibration {
  PhantomCalibrationSummary fit;  // the estimate (see ValidationScheme for which samples)
  std::vector<int> training;      // sample indices the estimate was fitted to
  ValidationReport validation;    // empty metrics for kNone
};

// Runs CalibratePhantom with the scheme's training sets and evaluates on the held-out samples.
// Throws std::invalid_argument when a held-out sample's grid has no training samples, or for
// K < 2 or K larger than the number of samples, besides CalibratePhantom's own errors.
ValidatedCalibration CalibrateAndValidate(const PhantomModel& model,
                                          const std::vector<GridSample>& samples,
                                          const PhantomCalibrationOptions& options,
                                          const ValidationScheme& scheme);

}  // namespace colocate::calib
