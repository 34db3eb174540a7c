#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "calib/tracker/correction_table.hpp"
#include "calib/tracker/range_error.hpp"

namespace colocate::calib {

// One scattered observation of the distortion, in transmitter coordinates: at the measured
// receiver position, the correction that maps the reading onto the true pose
// (dp_mm = p_true - p_measured, rotation_vector_rad = log(R_true * R_measured^T)).
struct DistortionSample {
  Eigen::Vector3d p_transmitter_measured = Eigen::Vector3d::Zero();
  Eigen::Vector3d dp_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_vector_rad = Eigen::Vector3d::Zero();
};

// Options of FitCorrectionTable.
struct TableFitOptions {
  // Grid spacing. Default 50 mm: the simulated and published distortion fields vary on scales of
  // 100 mm and more, and 50 mm keeps the linear interpolation error near 0.3 mm.
  double spacing_mm = 50.0;
  // Region boxes (transmitter frame) the table must cover: the sampled regions. Empty (the
  // default): one box, the bounding box of the samples.
  std::vector<Box3> regions;
  // The trusted margin around the region boxes: readings within margin_mm of a box get the full
  // correction and count as in_table. Default 50 mm (one default cell).
  double margin_mm = 50.0;
  // Beyond the margin the correction fades linearly to zero (the registration-only answer) over
  // fade_mm, and the grid ends there, so the correction is continuous everywhere. Default
  // 100 mm. Must be > 0 (a zero fade would be a jump).
  double fade_mm = 100.0;
  // The predicted error of a corrected reading next to the data (mm, RMS). 0 (the default): the
  // RMS position residual of the samples after the fit. CalibrateTracker sets it to the
  // held-out figure, which also counts the error of interpolating between samples.
  double base_error_mm = 0.0;
  // Multiplies the fitted curvature kappa in the predicted error's extrapolation term
  // (kappa d^2 / 2). The thin-plate smoothing flattens the fitted field, so the fitted kappa
  // understates how fast the error grows away from the data; CalibrateTracker measures this
  // factor by a block cross-validation. Default 1 (the fitted curvature as it is); > 0.
  double curvature_scale = 1.0;
  // Whether the uncorrected error level is modelled as growing with the range from the
  // transmitter (range_error.hpp: a power law fitted to the fitted correction at the supported
  // nodes) and used where the correction fades out, outside the grid, and to scale the
  // curvature by range (a field growing as r^n bends as r^(n - 2)). Default true. false: the
  // samples' RMS correction is the uncorrected level everywhere (the earlier, fixed far error,
  // too small where the distortion keeps growing beyond the data).
  bool grow_error_with_range = true;
  // The range model the workbench declares (its far field surveyed, or the tracker's data sheet
  // for its room): when Valid() it is used instead of the one fitted to the samples, which can
  // hold no far-field signal when they all lie near the source (calib/tracker/README.md, "Head
  // level"). Default none (at_1m_mm 0); at_1m_mm finite and >= 0, exponent within [0, 8].
  // Applies with grow_error_with_range.
  RangeErrorModel declared_range_error;
  // Beyond the first layer around the fit the fill holds the field nearly flat, so the error
  // there also grows with the distortion's range gradient (n R / r) times the distance beyond
  // one spacing; this factor multiplies that term. Default 1; 0 leaves it out (what
  // CalibrateTracker's block cross-validation does while it measures curvature_scale, which
  // sees mostly the first layer); >= 0. Used only with grow_error_with_range.
  double fill_growth_scale = 0.5;
  // Weight of the thin-plate smoothness term relative to the data term. The data term is the sum
  // over samples of the squared interpolation residual; the smoothness term is the sum over
  // nodes of the squared second differences (xx, yy, zz and twice xy, yz, zx; units of the
  // correction). It carries the fit across nodes with few samples and averages noise; affine
  // fields are never penalised. Default 0.2 (tuned on simulated data: 50 mm spacing, ~4 samples
  // per cell; larger values blur the metal disturbance, much smaller ones fit the noise).
  double smoothing = 0.2;
  // A node is supported (anchored by data) when at least this many samples lie in the (up to
  // eight) cells that share it. The predicted error grows with the distance from the nearest
  // supported node. Default 2.
  double min_node_support = 2.0;
  // Tiny Tikhonov weight towards zero that keeps every unknown determined (a node whose cells
  // hold a single sample, say).
  double ridge = 1e-6;
  // The most grid nodes the regions may need at spacing_mm; more is refused before anything is
  // allocated (naming the spacing). Default 20 million (GridCovering's); a caller that stores
  // the table sets what its store can hold.
  std::size_t max_nodes = 20'000'000;

  // False with *error naming the field for a spacing, margin, base error, smoothing, support or
  // ridge out of range, a zero fade (a jump), a zero max_nodes, or an inverted region box.
  bool IsValid(std::string* error) const;
};

// What the fit did, for reports.
struct TableFitSummary {
  std::size_t sample_count = 0;     // samples given
  std::size_t samples_in_grid = 0;  // of which inside the grid (the others are ignored)
  std::size_t node_count = 0;
  std::size_t supported_node_count = 0;
  std::size_t usable_cell_count = 0;
  std::size_t cell_count = 0;
  std::size_t trusted_node_count = 0;  // nodes within the margin: full correction
  double base_error_mm = 0.0;          // the predicted error next to the data
  double far_error_mm = 0.0;           // predicted outside the grid (the uncorrected level there)
  double curvature_per_mm = 0.0;       // RMS second derivative of the fitted position correction
  // The uncorrected error's growth with range (RangeErrorModel; 0 and 0 when not modelled).
  double range_error_at_1m_mm = 0.0;
  double range_error_exponent = 0.0;
  double build_seconds = 0.0;
  std::string ToString() const;
};

// Fits a correction table to scattered samples by regularised linear least squares: the node
// values minimise sum_i |sum_k w_ik c_k - y_i|^2 + smoothing * |D c|^2 + ridge * |c|^2, where w_ik
// are the tetrahedral interpolation weights of sample i (the evaluator's own), D the second
// differences, and y_i the sample's six correction components (the three rotation-vector
// components are fitted in the tangent space at the identity, valid for the few-degree
// corrections of a tracker). One sparse Cholesky factorisation serves all six components.
// The grid covers the region boxes grown by margin_mm + fade_mm; every node inside that fades
// less than fully is an unknown, so the smoothness term carries the fit across holes between
// samples and a little beyond them. Node values are then multiplied by the fade weight (1 within
// the margin, linear to 0 over fade_mm), so the correction is continuous everywhere.
// The predicted error of a node is sqrt(e0^2 + (fade x)^2 + ((1 - fade) R)^2): e0 the base
// error; x the error of the extrapolated field, hypot(kappa(r) d^2 / 2, g (n R / r) (d - h)) with
// d the distance from the nearest supported node, kappa(r) the RMS curvature of the fitted field
// scaled by range as a field growing as r^n bends, and the second term (g = fill_growth_scale,
// h the spacing) the growth the nearly flat fill misses; and (1 - fade) R the part of the
// distortion the fade leaves out, R the larger of the fitted |dp| and the range model's
// uncorrected level (grow_error_with_range). It is at most the uncorrected level there (never
// below the samples' RMS correction), which nodes of fade 0 predict; far_error_mm, for readings
// outside the grid, is the largest of those. Without a range model (too few points, or
// grow_error_with_range false) R is the fitted |dp| and the uncorrected level the samples' RMS.
// Throws std::invalid_argument for bad options, non-finite samples, or no sample in the grid.
CorrectionTable FitCorrectionTable(const std::vector<DistortionSample>& samples,
                                   const TableFitOptions& options = {},
                                   TableFitSummary* summary = nullptr);

// Throws std::invalid_argument "distortion sample <i> has a non-finite value" for the first
// sample with a NaN or infinite position or correction.
void RequireFiniteSamples(const std::vector<DistortionSample>& samples);

// The bounding box of the samples' measured positions. Throws for an empty list.
Box3 BoundingBox(const std::vector<DistortionSample>& samples);

}  // namespace colocate::calib
