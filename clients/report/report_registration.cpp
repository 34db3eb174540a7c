// Projector linearisation, screen and world registration, hotspots and eyes.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>

#include "calib/registration/projector_correction.hpp"
#include "clients/report/report_sections.hpp"
#include "idl/estimates/registration_estimates.hpp"
#include "storage/names.hpp"

namespace colocate::report::detail {
namespace {

std::string Where(const ResultRecord& r) { return "result " + std::to_string(r.id) + " estimate"; }

std::string Vector(const Json& object, const std::string& key, const ResultRecord& r) {
  const std::vector<double> v = Numbers(object, key, Where(r));
  std::string text = "(";
  for (std::size_t i = 0; i < v.size(); ++i) text += (i ? ", " : "") + Fixed(v[i]);
  return text + ")";
}

// Bars of a per-sample residual list (estimate[key]) with the fit's numbers beside them.
void AddResidualBars(Section& section, const ResultRecord& r, const std::string& key,
                     const std::string& id, const std::string& title,
                     const std::string& sample_name,
                     const std::vector<std::pair<std::string, std::string>>& numbers) {
  const std::vector<double> residuals = Numbers(r.estimate, key, Where(r));
  if (residuals.empty()) return;
  Plot plot;
  plot.id = id;
  plot.title = title;
  plot.x.label = sample_name;
  plot.y.label = "residual (mm)";
  Series s{"", Series::Style::kBars, {}, residuals, {}, kFullColour, 1.5};
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    s.x.push_back(static_cast<double>(i));
    plot.x.names.push_back(std::to_string(i));
  }
  plot.series.push_back(s);
  section.AddFigure(plot, KeyValueTable(numbers));
}

std::string Chi2Text(const ResultRecord& r) {
  const std::optional<double> chi2 = NumberAt(r.metrics, "chi2_per_dof");
  const std::optional<double> critical = NumberAt(r.metrics, "chi2_critical_per_dof");
  if (!chi2) return "-";
  return Fixed(chi2) +
         (critical ? " (consistent with the declared noise below " + Fixed(critical) + ")" : "");
}

// The 1-sigma ellipse of a 2x2 covariance as segments around `centre`.
void AddEllipse(Plot& plot, const Eigen::Vector2d& centre, const Eigen::Matrix2d& covariance,
                const std::string& colour) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(covariance);
  const Eigen::Vector2d axes = solver.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const Eigen::Matrix2d basis = solver.eigenvectors();
  Eigen::Vector2d previous;
  for (int i = 0; i <= 48; ++i) {
    const double t = 2 * M_PI * i / 48;
    const Eigen::Vector2d p =
        centre + basis * Eigen::Vector2d(axes[0] * std::cos(t), axes[1] * std::sin(t));
    if (i > 0) plot.segments.push_back({previous.x(), previous.y(), p.x(), p.y(), colour, 1.5});
    previous = p;
  }
}

}  // namespace

void AddProjectorSection(const ResultSet& set, SectionList& out,
                         std::vector<std::string>& omitted) {
  const std::vector<const ResultRecord*> shown = set.Shown(ResultKind::kProjector);
  if (shown.empty()) {
    omitted.push_back("projector (no projector result)");
    return;
  }
  Section section("projector", "Projector linearisation");
  // The screen's extent, when a screen result says it; else the correction's own scale.
  const std::vector<const ResultRecord*> screens = set.Shown(ResultKind::kScreen);
  for (const ResultRecord* r : shown) {
    const calib::ProjectorCorrection correction =
        estimates::ProjectorCorrectionFromJson(r->estimate, Where(*r));
    double half_w = correction.scale_mm, half_h = correction.scale_mm * 0.75;
    if (!screens.empty()) {
      half_w = NumberAt(screens.front()->estimate, "width_mm").value_or(2 * half_w) / 2;
      half_h = NumberAt(screens.front()->estimate, "height_mm").value_or(2 * half_h) / 2;
    }
    // Where the projector draws a regular grid (thin) and where the correction says it belongs
    // (thick), the displacement exaggerated so a millimetre shows.
    const int n = 9;
    std::vector<Eigen::Vector2d> measured, ideal;
    double largest = 0;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d m(correction.centre_mm.x() - half_w + 2 * half_w * i / (n - 1),
                                correction.centre_mm.y() - half_h + 2 * half_h * j / (n - 1));
        measured.push_back(m);
        ideal.push_back(correction.Apply(m));
        largest = std::max(largest, (ideal.back() - m).norm());
      }
    }
    const double gain = largest > 0 ? std::max(1.0, std::floor(0.04 * half_w / largest)) : 1.0;
    Plot plot;
    plot.id = "projector-grid-" + std::to_string(r->id);
    plot.title = "Grid drawn (thin) and corrected (thick), displacement x" + Fixed(gain, 0);
    plot.x.label = "x on the screen (mm)";
    plot.y.label = "y on the screen (mm)";
    plot.equal_aspect = true;
    plot.width_px = 560;
    plot.height_px = 440;
    auto point = [&](int i, int j, bool corrected) {
      const std::size_t k = static_cast<std::size_t>(j) * n + i;
      return corrected ? Eigen::Vector2d(measured[k] + gain * (ideal[k] - measured[k]))
                       : measured[k];
    };
    for (bool corrected : {false, true}) {
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          const Eigen::Vector2d p = point(i, j, corrected);
          for (const auto& q : {i + 1 < n ? point(i + 1, j, corrected) : p,
                                j + 1 < n ? point(i, j + 1, corrected) : p}) {
            if (q == p) continue;
            plot.segments.push_back({p.x(), p.y(), q.x(), q.y(),
                                     corrected ? kFullColour : "#999999", corrected ? 2.0 : 0.8});
          }
        }
      }
    }
    section.AddParagraph(Describe(*r) + ", " + std::to_string(r->sample_count) +
                         " grid intersections.");
    section.AddFigure(
        plot,
        KeyValueTable(
            {{"uncorrected RMS (mm)", Fixed(NumberAt(r->metrics, "rms_uncorrected_mm"))},
             {"projective map alone, RMS (mm)", Fixed(NumberAt(r->metrics, "rms_projective_mm"))},
             {"with the polynomial, RMS (mm)", Fixed(NumberAt(r->metrics, "rms_corrected_mm"))},
             {"leave-one-out RMS (mm)", Fixed(NumberAt(r->metrics, "leave_one_out_rms_mm"))},
             {"largest correction in the grid (mm)", Fixed(largest)},
             {"polynomial degree", std::to_string(correction.polynomial_degree)},
             {"chi-square per degree of freedom", Chi2Text(*r)}}));
  }
  out.push_back(std::move(section));
}

void AddScreenWorldSection(const ResultSet& set, SectionList& out,
                           std::vector<std::string>& omitted) {
  const std::vector<const ResultRecord*> screens = set.Shown(ResultKind::kScreen);
  const std::vector<const ResultRecord*> worlds = set.Shown(ResultKind::kWorld);
  if (screens.empty() && worlds.empty()) {
    omitted.push_back("screen and world (no result)");
    return;
  }
  Section section("screen", "Screen and world registration");
  for (const ResultRecord* r : screens) {
    section.AddParagraph(Describe(*r) + ".");
    AddResidualBars(section, *r, "residuals_mm", "screen-residuals-" + std::to_string(r->id),
                    "Screen registration: residual of each touched screen point", "touch",
                    {{"RMS (mm)", Fixed(NumberAt(r->metrics, "rms_residual_mm"))},
                     {"max (mm)", Fixed(NumberAt(r->metrics, "max_residual_mm"))},
                     {"out of plane RMS (mm)", Fixed(NumberAt(r->metrics, "rms_out_of_plane_mm"))},
                     {"largest distance discrepancy (mm)",
                      Fixed(NumberAt(r->metrics, "max_distance_discrepancy_mm"))},
                     {"screen size (mm)", Fixed(NumberAt(r->estimate, "width_mm"), 0) + " x " +
                                              Fixed(NumberAt(r->estimate, "height_mm"), 0)},
                     {"translation (mm)", Vector(r->estimate, "translation_mm", *r)}});
  }
  if (!worlds.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const ResultRecord* r : worlds) {
      rows.push_back({std::to_string(r->id), SlotText(*r), storage::ToString(r->status),
                      Vector(r->estimate, "origin_mm", *r),
                      r->estimate.contains("handedness") && r->estimate["handedness"].is_string()
                          ? r->estimate["handedness"].get<std::string>()
                          : std::string("-"),
                      Fixed(NumberAt(r->estimate, "y_adjustment_deg")),
                      Fixed(NumberAt(r->metrics, "origin_rms_mm"))});
    }
    section.AddHtml("<p>World frames (each application's frame in the screen frame):</p>" +
                    Table({"result", "slot", "lifecycle", "origin in the screen frame (mm)",
                           "handedness", "y adjusted (deg)", "origin RMS (mm)"},
                          rows));
  }
  out.push_back(std::move(section));
}

void AddHotspotSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted) {
  const std::vector<const ResultRecord*> pivots = set.Shown(ResultKind::kPivot);
  const std::vector<const ResultRecord*> touches = set.Shown(ResultKind::kTouch);
  if (pivots.empty() && touches.empty()) {
    omitted.push_back("hotspots (no pivot or touch result)");
    return;
  }
  Section section("hotspots", "Hotspots");
  for (const ResultRecord* r : pivots) {
    section.AddParagraph(Describe(*r) + ": the stylus pivoted about its tip.");
    AddResidualBars(
        section, *r, "residuals_mm", "pivot-residuals-" + std::to_string(r->id),
        "Pivot: distance of each pose's tip from the pivot point", "pose",
        {{"tip offset, receiver frame (mm)", Vector(r->estimate, "tip_offset_mm", *r)},
         {"tip offset 1-sigma (mm)", Vector(r->estimate, "tip_offset_stddev_mm", *r)},
         {"pivot, transmitter frame (mm)", Vector(r->estimate, "pivot_mm", *r)},
         {"RMS (mm)", Fixed(NumberAt(r->metrics, "rms_residual_mm"))},
         {"angular spread of the poses (deg)", Fixed(NumberAt(r->metrics, "angular_spread_deg"))},
         {"outliers", Fixed(NumberAt(r->metrics, "outlier_count"), 0)},
         {"chi-square per degree of freedom", Chi2Text(*r)}});
  }
  for (const ResultRecord* r : touches) {
    section.AddParagraph(Describe(*r) + ": the hotspot touched known points.");
    AddResidualBars(
        section, *r, "residuals_mm", "touch-residuals-" + std::to_string(r->id),
        "Touch hotspot: residual of each touch", "touch",
        {{"hotspot offset, receiver frame (mm)", Vector(r->estimate, "hotspot_offset_mm", *r)},
         {"hotspot offset 1-sigma (mm)", Vector(r->estimate, "hotspot_offset_stddev_mm", *r)},
         {"RMS (mm)", Fixed(NumberAt(r->metrics, "rms_residual_mm"))},
         {"chi-square per degree of freedom", Chi2Text(*r)}});
  }
  out.push_back(std::move(section));
}

void AddEyeSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted) {
  std::map<std::string, std::vector<const ResultRecord*>> by_user;
  for (const ResultRecord* r : set.Shown(ResultKind::kView)) by_user[r->slot.user].push_back(r);
  if (by_user.empty()) {
    omitted.push_back("eyes (no view result)");
    return;
  }
  Section section("eyes", "Eyes and head frame");
  for (const auto& [user, results] : by_user) {
    Plot plot;
    plot.id = "eyes-" + (user.empty() ? std::string("default") : user) + "-" +
              std::to_string(results.front()->id);
    plot.title = "Eyes of " + (user.empty() ? std::string("the default") : user) +
                 " seen from above, head receiver frame (1-sigma ellipses)";
    plot.x.label = "x, head receiver frame (mm)";
    plot.y.label = "z, head receiver frame (mm)";
    plot.equal_aspect = true;
    Series receiver{"head receiver", Series::Style::kPoints, {0.0}, {0.0}, {}, "#333333", 4.0};
    plot.series.push_back(receiver);
    std::vector<std::pair<std::string, std::string>> numbers;
    Plot lines;
    lines.id = "eye-lines-" + plot.id.substr(5);
    lines.title = "Distance of the solved eye from each alignment's sight line";
    lines.x.label = "alignment";
    lines.y.label = "eye to sight line (mm)";
    int slot = 0;
    for (const ResultRecord* r : results) {
      if (!r->slot.eye) {
        const std::optional<double> e = NumberAt(r->estimate, "eye_separation_mm");
        const std::optional<double> pupillometer = NumberAt(r->solver_options, "pupillometer_mm");
        numbers.push_back(
            {"eye separation (mm)", Fixed(e) + " ± " +
                                        Fixed(NumberAt(r->estimate, "eye_separation_stddev_mm")) +
                                        " (result " + std::to_string(r->id) + ")"});
        numbers.push_back({"pupillometer (mm)",
                           pupillometer
                               ? Fixed(pupillometer) + ", difference " + Fixed(*e - *pupillometer)
                               : std::string("not given (solve option pupillometer_mm)")});
        continue;
      }
      const std::string eye = storage::ToString(*r->slot.eye);
      const std::vector<double> p = Numbers(r->estimate, "eye_offset_mm", Where(*r));
      if (p.size() != 3) continue;
      const std::string colour = *r->slot.eye == storage::Eye::kLeft ? kNominalColour : kFullColour;
      plot.series.push_back({eye + " eye (result " + std::to_string(r->id) + ")",
                             Series::Style::kPoints,
                             {p[0]},
                             {p[2]},
                             {},
                             colour,
                             3.0});
      // The ellipse needs a 3x3 covariance of numbers; without one the eye is drawn alone.
      const Json* c = r->estimate.contains("eye_offset_covariance_mm2")
                          ? &r->estimate["eye_offset_covariance_mm2"]
                          : nullptr;
      auto entry = [&](std::size_t i, std::size_t j) -> std::optional<double> {
        if (!c || !c->is_array() || c->size() != 3 || !(*c)[i].is_array() || (*c)[i].size() != 3 ||
            !(*c)[i][j].is_number()) {
          return std::nullopt;
        }
        return (*c)[i][j].get<double>();
      };
      if (entry(0, 0) && entry(0, 2) && entry(2, 0) && entry(2, 2)) {
        Eigen::Matrix2d cov;
        cov << *entry(0, 0), *entry(0, 2), *entry(2, 0), *entry(2, 2);
        AddEllipse(plot, Eigen::Vector2d(p[0], p[2]), cov, colour);
      }
      numbers.push_back({eye + " eye (mm)", Vector(r->estimate, "eye_offset_mm", *r) + " ± " +
                                                Vector(r->estimate, "eye_offset_stddev_mm", *r)});
      numbers.push_back({eye + " eye: alignments, spread (deg)",
                         std::to_string(r->sample_count) + ", " +
                             Fixed(NumberAt(r->metrics, "line_spread_deg"))});
      numbers.push_back({eye + " eye: chi-square per dof", Chi2Text(*r)});
      const std::vector<double> d = Numbers(r->estimate, "eye_to_line_mm", Where(*r));
      Series s{eye + " eye", Series::Style::kBars, {}, d, {}, colour, 1.5, slot++, 2};
      for (std::size_t i = 0; i < d.size(); ++i) {
        s.x.push_back(static_cast<double>(i));
        if (lines.x.names.size() <= i) lines.x.names.push_back(std::to_string(i));
      }
      lines.series.push_back(s);
    }
    section.AddFigure(plot, KeyValueTable(numbers));
    if (!lines.series.empty()) {
      section.AddFigure(lines,
                        "<p>Each alignment superimposes the probe tip on a marker; the eye lies "
                        "on the line through both. This distance grows with the eye-to-marker "
                        "distance, not only with the eye's error.</p>");
    }
  }
  out.push_back(std::move(section));
}

}  // namespace colocate::report::detail
