// Paper section 5: the perceived grid against the true grid (Figures 5 and 6) for a user's
// measured eye separation, eye uncertainty and the tracker's head-tracking error, with the
// diamond region of equation (17).
#include <algorithm>
#include <cmath>

#include "calib/visual/visual_distortion.hpp"
#include "clients/report/report_sections.hpp"

namespace colocate::report::detail {
namespace {

constexpr double kViewingDistanceMm = 600.0;  // eyes above the screen in the 2-D model
constexpr double kDegToRad = M_PI / 180.0;

// The true grid (thin) and the perceived one (thick, displacement times `gain`), and the eyes.
void DrawGrids(Plot& plot, const calib::DistortionMap& map, double gain) {
  auto shown = [&](int row, int column) {
    const std::size_t k = static_cast<std::size_t>(row) * map.columns + column;
    if (!map.valid[k]) return Eigen::Vector2d(NAN, NAN);
    return Eigen::Vector2d(map.desired[k] + gain * (map.perceived[k] - map.desired[k]));
  };
  for (bool perceived : {false, true}) {
    for (int row = 0; row < map.rows; ++row) {
      for (int column = 0; column < map.columns; ++column) {
        const std::size_t k = static_cast<std::size_t>(row) * map.columns + column;
        const Eigen::Vector2d p = perceived ? shown(row, column) : map.desired[k];
        auto line_to = [&](int r2, int c2) {
          const std::size_t k2 = static_cast<std::size_t>(r2) * map.columns + c2;
          const Eigen::Vector2d q = perceived ? shown(r2, c2) : map.desired[k2];
          if (!p.allFinite() || !q.allFinite()) return;
          plot.segments.push_back({p.x(), p.y(), q.x(), q.y(), perceived ? kFullColour : "#aaaaaa",
                                   perceived ? 2.0 : 0.8});
        };
        if (column + 1 < map.columns) line_to(row, column + 1);
        if (row + 1 < map.rows) line_to(row + 1, column);
      }
    }
  }
}

void AddEyes(Plot& plot, const calib::EyePair& actual, const calib::EyePair& modelled) {
  plot.series.push_back({"actual eyes",
                         Series::Style::kPoints,
                         {actual.left.x(), actual.right.x()},
                         {actual.left.y(), actual.right.y()},
                         {},
                         "#333333",
                         4.0});
  plot.series.push_back({"modelled eyes",
                         Series::Style::kPoints,
                         {modelled.left.x(), modelled.right.x()},
                         {modelled.left.y(), modelled.right.y()},
                         {},
                         kNominalColour,
                         2.5});
}

double Gain(const calib::DistortionMap& map, double span_mm) {
  double largest = 0;
  for (std::size_t k = 0; k < map.error_mm.size(); ++k) {
    if (map.valid[k]) largest = std::max(largest, map.error_mm[k]);
  }
  return largest > 0 ? std::max(1.0, std::floor(0.05 * span_mm / largest)) : 1.0;
}

// A section-5 figure: the true and the perceived grid of `map` in the (x, z) plane, the eyes.
Plot DistortionPlot(const std::string& id, const std::string& title,
                    const calib::DistortionMap& map, double gain, const calib::EyePair& actual,
                    const calib::EyePair& modelled) {
  Plot plot;
  plot.id = id;
  plot.title = title;
  plot.x.label = "x along the screen (mm)";
  plot.y.label = "z from the screen (mm)";
  plot.equal_aspect = true;
  plot.width_px = 520;
  plot.height_px = 520;
  DrawGrids(plot, map, gain);
  AddEyes(plot, actual, modelled);
  return plot;
}

double Largest(const calib::DistortionMap& map) {
  double largest = 0;
  for (std::size_t k = 0; k < map.error_mm.size(); ++k) {
    if (map.valid[k]) largest = std::max(largest, map.error_mm[k]);
  }
  return largest;
}

}  // namespace

void AddDistortionSection(const ResultSet& set, SectionList& out,
                          std::vector<std::string>& omitted) {
  if (set.input().result_id) {
    omitted.push_back("visual distortion (a single result was selected)");
    return;
  }
  const std::vector<const ResultRecord*> trackers = set.Shown(ResultKind::kTracker);
  const ResultRecord* tracker = nullptr;
  for (const ResultRecord* r : trackers) {
    if (!tracker || r->status == storage::ResultStatus::kActive) tracker = r;
  }
  const double head_position_mm =
      tracker ? NumberAt(tracker->metrics, "heldout_position_rms_mm").value_or(0.0) : 0.0;
  const double head_orientation_deg =
      tracker ? NumberAt(tracker->metrics, "fit_after_orientation_rms_deg").value_or(0.0) : 0.0;
  Section section("distortion", "Visual distortion (paper section 5)");
  section.AddParagraph(
      "The two-dimensional parallel case of section 5: the eyes " + Fixed(kViewingDistanceMm, 0) +
      " mm above the screen, a 500 x 500 mm grid of desired points centred on the screen (z > 0 "
      "in front of it). The thin grid is the true workspace, the thick one what the user "
      "perceives, its displacement enlarged by the factor in the title (x20: twenty times) so "
      "a millimetre shows. Filled circles: the actual eyes; red: the modelled ones.");
  for (const ResultRecord* head : set.Shown(ResultKind::kView)) {
    if (head->slot.eye) continue;
    const std::optional<double> e = NumberAt(head->estimate, "eye_separation_mm");
    if (!e) continue;
    // The user's eye uncertainty: the larger 1-sigma of the two eyes' positions.
    double eye_sigma_mm = 0;
    for (const ResultRecord* r : set.Shown(ResultKind::kView)) {
      if (!r->slot.eye || r->slot.user != head->slot.user) continue;
      eye_sigma_mm = std::max(eye_sigma_mm, Headline(*r).second.value_or(0.0));
    }
    const double sigma_mm = std::hypot(eye_sigma_mm, head_position_mm);
    const std::string who = head->slot.user.empty() ? "the default user" : head->slot.user;
    calib::DistortionGrid grid;
    const calib::EyePair actual = calib::ParallelEyes(0.0, kViewingDistanceMm, *e);
    const Eigen::Vector2d epsilon = sigma_mm / std::sqrt(2.0) * Eigen::Vector2d(1.0, 1.0);
    const calib::DistortionMap position = calib::PositionErrorMap(grid, actual, epsilon);
    const double span = grid.x_max_mm - grid.x_min_mm;
    const double gain5 = Gain(position, span);
    const Plot fig5 = DistortionPlot("figure5-" + std::to_string(head->id),
                                     "Figure 5, " + who + ": position error " + Fixed(sigma_mm) +
                                         " mm (x" + Fixed(gain5, 0) + ")",
                                     position, gain5, actual,
                                     calib::ModelledEyesForPositionError(actual, epsilon));
    const Eigen::Vector2d front(0.0, grid.z_max_mm);
    section.AddFigure(
        fig5, KeyValueTable({{"eye separation (mm)", Fixed(*e)},
                             {"eye position 1-sigma, larger eye (mm)", Fixed(eye_sigma_mm)},
                             {"tracker held-out position RMS (mm)", Fixed(head_position_mm)},
                             {"head position error used, |eps| (mm)", Fixed(sigma_mm)},
                             {"largest perceived displacement (mm)", Fixed(Largest(position))},
                             {"at z = 250 mm, eq. (8) (mm)",
                              Fixed(calib::PositionError(front, kViewingDistanceMm, epsilon))},
                             {"on the screen (mm)", "0 (eq. 8: proportional to |E_z|)"}}));

    const double angle_rad = head_orientation_deg * kDegToRad;
    const calib::DistortionMap orientation = calib::OrientationErrorMap(grid, actual, angle_rad);
    const double gain6 = Gain(orientation, span);
    const double eps_mm = calib::OrientationEpsilon(*e, angle_rad);
    Plot fig6 = DistortionPlot(
        "figure6-" + std::to_string(head->id),
        "Figure 6, " + who + ": orientation error " + Fixed(head_orientation_deg, 3) + " deg (x" +
            Fixed(gain6, 0) + ")",
        orientation, gain6, actual, calib::ModelledEyesForOrientationError(actual, eps_mm));
    // The diamond of (17) with mu = 1: where the distortion is at most the eyes' displacement.
    // Its boundary |E_z| |E_x - I_x| = mu A_z e / 2 (I_x = 0), four hyperbola branches.
    const double mu = 1.0, k = mu * kViewingDistanceMm * *e / 2.0;
    for (double sx : {-1.0, 1.0}) {
      for (double sz : {-1.0, 1.0}) {
        double previous_z = 0, previous_x = 0;
        bool have = false;
        for (int i = 0; i <= 60; ++i) {
          const double z = sz * (grid.z_max_mm * (i + 1) / 61.0);
          const double x = sx * k / std::abs(z);
          if (std::abs(x) > grid.x_max_mm) {
            have = false;
            continue;
          }
          if (have) fig6.segments.push_back({previous_x, previous_z, x, z, kActiveColour, 2.0});
          previous_x = x, previous_z = z, have = true;
        }
      }
    }
    int inside = 0, total = 0;
    for (std::size_t n = 0; n < orientation.desired.size(); ++n) {
      ++total;
      inside += calib::InOrientationErrorRegion(actual, orientation.desired[n], mu) ? 1 : 0;
    }
    section.AddFigure(
        fig6,
        KeyValueTable({{"orientation error used (deg)",
                        Fixed(head_orientation_deg, 3) + " (tracker fit orientation RMS)"},
                       {"eye displacement |eps| (mm)", Fixed(eps_mm, 4)},
                       {"largest perceived displacement (mm)", Fixed(Largest(orientation), 4)},
                       {"grid points inside the diamond (mu = 1)",
                        std::to_string(inside) + " of " + std::to_string(total)}}) +
            "<p>Green: the boundary of equation (17) for mu = 1, inside which the distortion is "
            "no larger than the eyes' displacement.</p>");
  }
  if (section.figures().empty()) {
    omitted.push_back("visual distortion (no head frame with an eye separation)");
    return;
  }
  if (!tracker) {
    section.AddParagraph("No tracker result: the head-tracking error is taken as zero.");
  }
  out.push_back(std::move(section));
}

}  // namespace colocate::report::detail
