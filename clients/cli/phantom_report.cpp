#include "clients/cli/phantom_report.hpp"

#include <cstdio>

namespace colocate::cli {

std::string Fixed(double value, int width, int precision) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%*.*f", width, precision, value);
  return buffer;
}

// The Figure 7 comparison: nominal, offsets and full errors side by side.
void PrintPhantomComparison(
    std::ostream& out, const std::vector<calib::GridSample>& samples,
    const calib::PhantomModel& model,
    const std::map<calib::CalibrationMode, calib::ValidatedCalibration>& fits,
    calib::CalibrationMode chosen, bool per_sample) {
  const auto& offsets = fits.at(calib::CalibrationMode::kOffsets);
  const auto& full = fits.at(calib::CalibrationMode::kFull);
  std::map<int, int> per_grid;
  for (const auto& s : samples) ++per_grid[s.grid];
  out << "PHANToM calibration: " << samples.size() << " samples (";
  for (auto it = per_grid.begin(); it != per_grid.end(); ++it) {
    out << (it == per_grid.begin() ? "" : ", ") << "grid " << it->first << ": " << it->second;
  }
  out << "), validation " << calib::ToString(full.validation.scheme)
      << ", result: " << calib::ToString(chosen) << "\n\n";
  out << "                               nominal   offsets      full\n";
  auto line = [&out](const char* label, double a, double b, double c) {
    out << label << Fixed(a, 10) << Fixed(b, 10) << Fixed(c, 10) << "\n";
  };
  line("fitted samples    rms (mm)  ", full.fit.nominal.rms_mm, offsets.fit.calibrated.rms_mm,
       full.fit.calibrated.rms_mm);
  line("                  mean (mm) ", full.fit.nominal.mean_mm, offsets.fit.calibrated.mean_mm,
       full.fit.calibrated.mean_mm);
  line("                  max (mm)  ", full.fit.nominal.max_mm, offsets.fit.calibrated.max_mm,
       full.fit.calibrated.max_mm);
  if (full.validation.scheme.kind != calib::ValidationScheme::Kind::kNone) {
    line("held-out samples  rms (mm)  ", full.validation.nominal.rms_mm,
         offsets.validation.calibrated.rms_mm, full.validation.calibrated.rms_mm);
    line("                  mean (mm) ", full.validation.nominal.mean_mm,
         offsets.validation.calibrated.mean_mm, full.validation.calibrated.mean_mm);
    line("                  max (mm)  ", full.validation.nominal.max_mm,
         offsets.validation.calibrated.max_mm, full.validation.calibrated.max_mm);
  }
  out << "entries estimated                      -"
      << Fixed(static_cast<double>(calib::MaskedParameterNames(offsets.fit.estimated).size()), 10,
               0)
      << Fixed(static_cast<double>(calib::MaskedParameterNames(full.fit.estimated).size()), 10, 0)
      << "\n";
  out << "condition number                       -"
      << Fixed(offsets.fit.observability.condition_number, 10, 1)
      << Fixed(full.fit.observability.condition_number, 10, 1) << "\n";
  out << "metrics: d_i = |grid point - probe tip| in the grid-1 frame (mm); rms = sqrt(mean "
         "d^2)\ncondition number of the Jacobian with "
      << calib::ObservabilityReport::kScaling << " column scaling\n\n";

  if (!per_sample) return;
  // Per-sample errors, as in Figure 7.
  const std::vector<double> nominal =
      calib::PredictionDistances(model.table, full.fit.nominal_grid_poses, samples);
  const std::vector<double> off =
      calib::PredictionDistances(offsets.fit.table, offsets.fit.grid_poses, samples);
  const std::vector<double> ful =
      calib::PredictionDistances(full.fit.table, full.fit.grid_poses, samples);
  std::vector<bool> held_out(samples.size(), false);
  for (const int i : full.validation.held_out) held_out[static_cast<std::size_t>(i)] = true;
  out << "sample grid   qx_mm   qy_mm   nominal   offsets      full  set\n";
  for (std::size_t i = 0; i < samples.size(); ++i) {
    char buffer[160];
    std::snprintf(buffer, sizeof buffer, "%6zu %4d %7.1f %7.1f %9.2f %9.2f %9.2f  %s\n", i,
                  samples[i].grid, samples[i].p_grid.x(), samples[i].p_grid.y(), nominal[i], off[i],
                  ful[i], held_out[i] ? "held-out" : "fit");
    out << buffer;
  }
}

std::map<calib::CalibrationMode, calib::ValidatedCalibration> CalibrateBothModes(
    const calib::PhantomModel& model, const std::vector<calib::GridSample>& samples,
    const calib::PhantomCalibrationOptions& options, const calib::ValidationScheme& scheme) {
  std::map<calib::CalibrationMode, calib::ValidatedCalibration> fits;
  for (const auto mode : {calib::CalibrationMode::kOffsets, calib::CalibrationMode::kFull}) {
    calib::PhantomCalibrationOptions mode_options = options;
    mode_options.mode = mode;
    mode_options.compute_covariance = mode == options.mode;
    fits[mode] = calib::CalibrateAndValidate(model, samples, mode_options, scheme);
  }
  return fits;
}

}  // namespace colocate::cli
