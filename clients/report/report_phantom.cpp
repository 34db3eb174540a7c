// PHANToM: Figure 7 (held-out deviations: nominal, offsets only, full), the observability of
// the fit (singular values, weakest direction), and the estimated table against Table 2.
#include <algorithm>
#include <cmath>
#include <map>

#include "calib/phantom/dhh_table.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "clients/report/report_sections.hpp"

namespace colocate::report::detail {
namespace {

constexpr double kDegPerRad = 57.29577951308232;

// Per held-out sample: index -> deviation (mm), from metrics.validation.per_sample.
struct HeldOut {
  std::map<int, double> nominal_mm;
  std::map<int, double> calibrated_mm;
};

HeldOut PerSample(const ResultRecord& r) {
  HeldOut out;
  const Json* v = r.metrics.contains("validation") ? &r.metrics["validation"] : nullptr;
  if (!v || !v->is_object() || !v->contains("per_sample")) return out;
  const Json& p = (*v)["per_sample"];
  const std::string where = "result " + std::to_string(r.id) + " metrics.validation.per_sample";
  const std::vector<double> index = Numbers(p, "index", where);
  const std::vector<double> nominal = Numbers(p, "nominal_mm", where);
  const std::vector<double> calibrated = Numbers(p, "calibrated_mm", where);
  if (nominal.size() != index.size() || calibrated.size() != index.size()) {
    throw std::invalid_argument(where + ": index, nominal_mm and calibrated_mm differ in size");
  }
  for (std::size_t i = 0; i < index.size(); ++i) {
    out.nominal_mm[static_cast<int>(index[i])] = nominal[i];
    out.calibrated_mm[static_cast<int>(index[i])] = calibrated[i];
  }
  return out;
}

std::string Mode(const ResultRecord& r) {
  if (r.metrics.contains("mode") && r.metrics["mode"].is_string()) {
    return r.metrics["mode"].get<std::string>();
  }
  return "?";
}

void AddFigure7(Section& section, const ResultSet& set, const ResultRecord& shown) {
  // The results of the same sessions, one per mode (newest), so offsets and full sit together
  // as in the paper's Figure 7.
  std::vector<std::pair<std::string, const ResultRecord*>> by_mode;  // offsets before full
  for (const char* mode : {"offsets", "full"}) {
    for (const ResultRecord* r : set.All(ResultKind::kPhantom)) {
      if (r->source_sessions != shown.source_sessions || Mode(*r) != mode) continue;
      if (r->id != shown.id && Mode(*r) == Mode(shown)) continue;
      by_mode.emplace_back(mode, r);
      break;
    }
  }
  const HeldOut base = PerSample(shown);
  Plot plot;
  plot.id = "phantom-figure7-" + std::to_string(shown.id);
  plot.title = "Figure 7: held-out deviations, result " + std::to_string(shown.id);
  plot.y.label = "deviation from the grid point (mm)";
  plot.width_px = 760;
  std::vector<std::pair<std::string, std::string>> numbers;
  const auto metrics_row = [&](const std::string& name, const ResultRecord& r, const char* which) {
    numbers.push_back(
        {name, "RMS " + Fixed(NumberAt(r.metrics, std::string("validation.") + which + ".rms_mm")) +
                   ", mean " +
                   Fixed(NumberAt(r.metrics, std::string("validation.") + which + ".mean_mm")) +
                   ", max " +
                   Fixed(NumberAt(r.metrics, std::string("validation.") + which + ".max_mm"))});
  };
  metrics_row("nominal table", shown, "nominal");
  if (base.nominal_mm.empty()) {
    // A result stored before per-sample figures were kept: the summary alone.
    plot.x.names = {"RMS", "mean", "max"};
    int slot = 0;
    const int slots = 1 + static_cast<int>(by_mode.size());
    auto bars = [&](const std::string& name, const ResultRecord& r, const char* which,
                    const char* colour) {
      Series s{name, Series::Style::kBars, {0, 1, 2}, {}, {}, colour, 1.5, slot++, slots};
      for (const char* stat : {"rms_mm", "mean_mm", "max_mm"}) {
        s.y.push_back(
            NumberAt(r.metrics, std::string("validation.") + which + "." + stat).value_or(NAN));
      }
      plot.series.push_back(s);
    };
    bars("nominal", shown, "nominal", kNominalColour);
    for (const auto& [mode, r] : by_mode) {
      bars(mode + " (result " + std::to_string(r->id) + ")", *r, "calibrated",
           mode == "offsets" ? kOffsetsColour : kFullColour);
      metrics_row(mode + " (result " + std::to_string(r->id) + ")", *r, "calibrated");
    }
    plot.x.label = "held-out statistic";
    section.AddFigure(plot, KeyValueTable(numbers) +
                                "<p>Per-sample deviations were not stored with this result.</p>");
    return;
  }
  std::vector<int> indices;
  for (const auto& [i, d] : base.nominal_mm) indices.push_back(i);
  for (int i : indices) plot.x.names.push_back(std::to_string(i));
  const int slots = 1 + static_cast<int>(by_mode.size());
  int slot = 0;
  Series nominal{"nominal", Series::Style::kBars, {}, {}, {}, kNominalColour, 1.5, slot++, slots};
  // The axis is logarithmic: a deviation of exactly 0 is drawn as no bar (its number is kept).
  auto positive = [](double v) { return v > 0 ? v : NAN; };
  for (std::size_t k = 0; k < indices.size(); ++k) {
    nominal.x.push_back(static_cast<double>(k));
    nominal.y.push_back(positive(base.nominal_mm.at(indices[k])));
  }
  plot.series.push_back(nominal);
  for (const auto& [mode, r] : by_mode) {
    const HeldOut held = r->id == shown.id ? base : PerSample(*r);
    const std::string name = mode + " (result " + std::to_string(r->id) + ")";
    Series s{name, Series::Style::kBars,
             {},   {},
             {},   mode == "offsets" ? kOffsetsColour : kFullColour,
             1.5,  slot++,
             slots};
    for (std::size_t k = 0; k < indices.size(); ++k) {
      const auto it = held.calibrated_mm.find(indices[k]);
      s.x.push_back(static_cast<double>(k));
      s.y.push_back(it == held.calibrated_mm.end() ? NAN : positive(it->second));
    }
    plot.series.push_back(s);
    metrics_row(name, *r, "calibrated");
  }
  plot.x.label = "held-out sample (index in the session)";
  plot.y.log = true;
  section.AddFigure(plot, KeyValueTable(numbers) +
                              "<p>Distance of the calibrated tip from the grid point it touched, "
                              "for samples not used in the fit (log scale).</p>");
}

void AddObservability(Section& section, const ResultRecord& r) {
  const Json* o = r.metrics.contains("observability") ? &r.metrics["observability"] : nullptr;
  if (!o || !o->is_object()) return;
  const std::string where = "result " + std::to_string(r.id) + " metrics.observability";
  const std::vector<double> values = Numbers(*o, "singular_values", where);
  if (values.empty()) return;
  Plot plot;
  plot.id = "phantom-observability-" + std::to_string(r.id);
  plot.title =
      "Observability: singular values of the scaled Jacobian, result " + std::to_string(r.id);
  plot.x.label = "singular value (largest first)";
  plot.y.label = "singular value (unit column norm)";
  plot.y.log = true;
  Series s{"", Series::Style::kLinePoints, {}, values, {}, kFullColour, 1.5};
  for (std::size_t i = 0; i < values.size(); ++i) {
    s.x.push_back(static_cast<double>(i + 1));
    if (!(s.y[i] > 0)) s.y[i] = NAN;  // a log axis: a zero singular value is a gap (and rank loss)
  }
  plot.series.push_back(s);
  const std::optional<double> condition = NumberAt(*o, "condition_number");
  const double limit = NumberAt(r.solver_options, "condition_warning").value_or(100.0);
  std::vector<std::pair<std::string, std::string>> rows = {
      {"condition number", Fixed(condition, 1) + " (the paper's limit " + Fixed(limit, 0) + ")"},
      {"verdict", condition && *condition > limit ? "above the limit: the estimate is not reliable"
                                                  : "within the limit"},
      {"weakest direction", o->contains("weakest") && (*o)["weakest"].is_string()
                                ? (*o)["weakest"].get<std::string>()
                                : "-"},
      {"parameters", std::to_string(values.size())}};
  section.AddFigure(plot, KeyValueTable(rows));
}

std::string LinkValue(const Json& link, const char* key, bool angle) {
  if (!link.contains(key) || !link[key].is_number()) return "-";
  return Fixed(link[key].get<double>(), angle ? 3 : 2);
}

void AddParameterTable(Section& section, const ResultRecord& r) {
  if (!r.estimate.contains("links") || !r.estimate["links"].is_array()) return;
  const calib::DhhParameters nominal = calib::Phantom30LNominalJointRows();
  std::map<int, const Json*> stddev;
  // {"std_dev": rows, "covariance": ...}; a result stored before the covariance was is the rows.
  const Json& std_dev_rows = r.uncertainty.is_object() && r.uncertainty.contains("std_dev")
                                 ? r.uncertainty.at("std_dev")
                                 : r.uncertainty;
  if (std_dev_rows.is_array()) {
    for (const Json& u : std_dev_rows) {
      if (u.is_object() && u.contains("j") && u["j"].is_number_integer()) {
        stddev[u["j"].get<int>()] = &u;
      }
    }
  }
  std::vector<std::vector<std::string>> rows;
  const char* keys[] = {"d_mm", "a_mm", "alpha_deg", "beta_deg", "gamma_deg"};
  for (const Json& link : r.estimate["links"]) {
    if (!link.is_object() || !link.contains("j") || !link["j"].is_number_integer()) continue;
    const int j = link["j"].get<int>();
    std::vector<std::string> row = {std::to_string(j)};
    for (int e = 0; e < 5; ++e) {
      const bool angle = e >= 2;
      std::string cell = LinkValue(link, keys[e], angle);
      if (auto it = stddev.find(j); it != stddev.end() && it->second->contains(keys[e])) {
        cell += " ± " + LinkValue(*it->second, keys[e], angle);
      }
      if (j >= 1 && j <= 6) {
        const double v =
            nominal[static_cast<std::size_t>(calib::DhhIndex(j, static_cast<calib::DhhEntry>(e)))];
        cell += " (Table 2: " + Fixed(angle ? v * kDegPerRad : v, 1) + ")";
      }
      row.push_back(cell);
    }
    rows.push_back(row);
  }
  section.AddHtml(
      "<p>The estimated table of " + EscapeXml(Describe(r)) +
      " (± one standard deviation; in brackets the nominal value of Table 2 for "
      "the joint rows; rows 0 and 7 are the base and the probe, which depend on "
      "the set-up):</p>" +
      Table({"row", "d (mm)", "a (mm)", "alpha (deg)", "beta (deg)", "gamma (deg)"}, rows));
}

}  // namespace

void AddPhantomSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted) {
  const std::vector<const ResultRecord*> shown = set.Shown(ResultKind::kPhantom);
  if (shown.empty()) {
    omitted.push_back("PHANToM (no phantom result)");
    return;
  }
  Section section("phantom", "PHANToM kinematic calibration");
  for (const ResultRecord* r : shown) {
    section.AddParagraph(Describe(*r) + ", mode " + Mode(*r) + ", " +
                         std::to_string(r->sample_count) + " samples" +
                         (r->status_reason.empty() ? "" : ": " + r->status_reason) + ".");
    AddFigure7(section, set, *r);
    AddObservability(section, *r);
    AddParameterTable(section, *r);
  }
  out.push_back(std::move(section));
}

}  // namespace colocate::report::detail
