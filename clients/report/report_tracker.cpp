// Tracker: slices of the correction table (the distortion it removes, position and orientation,
// the error predicted after it, the samples' coverage), the smoothing chosen by
// cross-validation, and the held-out and registration residuals.
#include <algorithm>
#include <cmath>

#include "clients/report/report_sections.hpp"

namespace colocate::report::detail {
namespace {

constexpr double kDegPerRad = 57.29577951308232;

struct Node {
  double dp_mm = 0, rotation_deg = 0, predicted_mm = 0, support = 0;
  bool supported = false;
};

// The table's nodes on one z layer, with the grid geometry.
struct Slice {
  int nx = 0, ny = 0, z_index = 0;
  double x0 = 0, y0 = 0, z_mm = 0, spacing = 0;
  std::vector<Node> nodes;  // nx * ny, x fastest
};

double Norm(const Json& v) {
  if (!v.is_array()) return NAN;
  double sum = 0;
  for (const Json& c : v) sum += c.is_number() ? c.get<double>() * c.get<double>() : NAN;
  return std::sqrt(sum);
}

// A node's "supported" flag; a node of any other shape counts as unsupported.
bool Supported(const Json& node) {
  return node.is_object() && node.contains("supported") && node["supported"].is_boolean() &&
         node["supported"].get<bool>();
}

std::optional<Slice> LayerWithMostSupport(const ResultRecord& r) {
  const Json* table = r.estimate.contains("table") ? &r.estimate["table"] : nullptr;
  if (!table || !table->is_object()) return std::nullopt;
  const std::string where = "result " + std::to_string(r.id) + " estimate.table";
  const std::vector<double> dims = Numbers(*table, "dims", where);
  const std::vector<double> origin = Numbers(*table, "origin_mm", where);
  const std::optional<double> spacing = NumberAt(*table, "spacing_mm");
  if (dims.size() != 3 || origin.size() != 3 || !spacing || !table->contains("nodes")) {
    throw std::invalid_argument(where + ": needs dims[3], origin_mm[3], spacing_mm and nodes");
  }
  for (double d : dims) {
    if (!(d >= 1 && d <= 1e6) || d != std::floor(d)) {
      throw std::invalid_argument(where + ".dims: expected whole numbers 1..1e6");
    }
  }
  const int nx = static_cast<int>(dims[0]), ny = static_cast<int>(dims[1]),
            nz = static_cast<int>(dims[2]);
  const std::size_t count =
      static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  const Json& nodes = (*table)["nodes"];
  if (!nodes.is_array() || nodes.size() != count) {
    throw std::invalid_argument(
        where + ".nodes: expected dims[0]*dims[1]*dims[2] = " + std::to_string(count) + " nodes");
  }
  int best = 0, best_count = -1;
  for (int k = 0; k < nz; ++k) {
    int supported = 0;
    for (int i = 0; i < nx * ny; ++i) {
      supported += Supported(nodes[static_cast<std::size_t>(k) * nx * ny + i]) ? 1 : 0;
    }
    if (supported > best_count) best = k, best_count = supported;
  }
  Slice s;
  s.nx = nx, s.ny = ny, s.z_index = best;
  s.x0 = origin[0], s.y0 = origin[1], s.z_mm = origin[2] + best * *spacing, s.spacing = *spacing;
  for (int i = 0; i < nx * ny; ++i) {
    const Json& n = nodes[static_cast<std::size_t>(best) * nx * ny + i];
    Node node;
    node.dp_mm = n.is_object() && n.contains("dp_mm") ? Norm(n["dp_mm"]) : NAN;
    node.rotation_deg = n.is_object() && n.contains("rotation_vector_rad")
                            ? Norm(n["rotation_vector_rad"]) * kDegPerRad
                            : NAN;
    node.predicted_mm = NumberAt(n, "predicted_error_mm").value_or(NAN);
    node.support = NumberAt(n, "support").value_or(0.0);
    node.supported = Supported(n);
    s.nodes.push_back(node);
  }
  return s;
}

Plot SlicePlot(const Slice& s, const std::string& id, const std::string& title,
               const std::string& label, double (*value)(const Node&), bool supported_only) {
  Plot plot;
  plot.id = id;
  plot.title = title;
  plot.x.label = "x, transmitter frame (mm)";
  plot.y.label = "y, transmitter frame (mm)";
  plot.colour_label = label;
  plot.equal_aspect = true;
  plot.width_px = 520;
  plot.height_px = 420;
  for (int j = 0; j < s.ny; ++j) {
    for (int i = 0; i < s.nx; ++i) {
      const Node& n = s.nodes[static_cast<std::size_t>(j) * s.nx + i];
      const double x = s.x0 + i * s.spacing, y = s.y0 + j * s.spacing;
      Cell cell{x - s.spacing / 2, y - s.spacing / 2, x + s.spacing / 2, y + s.spacing / 2, {}};
      const double v = value(n);
      if ((!supported_only || n.supported) && std::isfinite(v)) cell.value = v;
      plot.cells.push_back(cell);
    }
  }
  return plot;
}

void AddResiduals(Section& section, const ResultRecord& r) {
  const Json& m = r.metrics;
  Plot plot;
  plot.id = "tracker-residuals-" + std::to_string(r.id);
  plot.title = "Position error of the tracker: raw against corrected";
  plot.y.label = "position RMS (mm)";
  plot.x.label = "readings";
  plot.x.names = {"held-out", "fit (in-sample)"};
  Series raw{
      "raw (registration only)", Series::Style::kBars, {0, 1}, {}, {}, kNominalColour, 1.5, 0, 2};
  raw.y = {NumberAt(m, "heldout_before_position_rms_mm").value_or(NAN),
           NumberAt(m, "fit_before_position_rms_mm").value_or(NAN)};
  Series corrected{
      "corrected by the table", Series::Style::kBars, {0, 1}, {}, {}, kFullColour, 1.5, 1, 2};
  corrected.y = {NumberAt(m, "heldout_position_rms_mm").value_or(NAN),
                 NumberAt(m, "fit_after_position_rms_mm").value_or(NAN)};
  plot.series = {raw, corrected};
  const std::optional<double> count = NumberAt(m, "heldout_count");
  section.AddFigure(
      plot,
      KeyValueTable(
          {{"held-out readings", Fixed(count, 0) + " (outside the table: " +
                                     Fixed(NumberAt(m, "heldout_outside_table"), 0) + ")"},
           {"held-out RMS raw / corrected (mm)",
            Fixed(NumberAt(m, "heldout_before_position_rms_mm")) + " / " +
                Fixed(NumberAt(m, "heldout_position_rms_mm"))},
           {"fit orientation RMS after (deg)", Fixed(NumberAt(m, "fit_after_orientation_rms_deg"))},
           {"registration position RMS (mm)", Fixed(NumberAt(m, "registration_position_rms_mm"))},
           {"registration orientation RMS (deg)",
            Fixed(NumberAt(m, "registration_orientation_rms_deg"))},
           {"smoothing", Fixed(NumberAt(m, "smoothing"), 3)}}) +
          "<p>The held-out readings are every k-th sample, left out of the table's fit. The "
          "samples form one pool over the sampled regions; per-region figures are not stored "
          "with the result.</p>");
}

void AddSmoothingCurve(Section& section, const ResultRecord& r) {
  const Json* fit = r.estimate.contains("fit") ? &r.estimate["fit"] : nullptr;
  if (!fit || !fit->contains("smoothing_trials") || !(*fit)["smoothing_trials"].is_array()) return;
  Series s{"", Series::Style::kLinePoints, {}, {}, {}, kFullColour, 1.5};
  std::vector<std::vector<std::string>> rows;
  for (const Json& t : (*fit)["smoothing_trials"]) {
    const std::optional<double> lambda = NumberAt(t, "smoothing");
    const std::optional<double> rms = NumberAt(t, "heldout_position_rms_mm");
    if (!lambda || !rms || *lambda <= 0 || *rms <= 0) continue;  // a log axis: positive only
    s.x.push_back(*lambda);
    s.y.push_back(*rms);
    rows.push_back({Fixed(lambda, 3), Fixed(rms, 3), Fixed(NumberAt(t, "count"), 0)});
  }
  if (s.x.empty()) return;
  Plot plot;
  plot.id = "tracker-smoothing-" + std::to_string(r.id);
  plot.title = "Smoothing of the table, chosen by cross-validation";
  plot.x.label = "smoothing (relative weight of the curvature penalty)";
  plot.x.log = true;
  plot.y.label = "cross-validated position RMS (mm)";
  plot.series.push_back(s);
  section.AddFigure(plot, Table({"smoothing", "RMS (mm)", "readings"}, rows) +
                              "<p>Chosen: " + Fixed(NumberAt(r.metrics, "smoothing"), 3) + "</p>");
}

}  // namespace

void AddTrackerSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted) {
  const std::vector<const ResultRecord*> shown = set.Shown(ResultKind::kTracker);
  if (shown.empty()) {
    omitted.push_back("tracker (no tracker result)");
    return;
  }
  Section section("tracker", "Tracker registration and distortion correction");
  for (const ResultRecord* r : shown) {
    section.AddParagraph(Describe(*r) + ", " + std::to_string(r->sample_count) + " samples.");
    AddResiduals(section, *r);
    AddSmoothingCurve(section, *r);
    const std::optional<Slice> slice = LayerWithMostSupport(*r);
    if (!slice) {
      section.AddParagraph("This result has no correction table.");
      continue;
    }
    const std::string id = std::to_string(r->id);
    const std::string where = "z = " + Fixed(slice->z_mm, 0) + " mm";
    const std::string numbers =
        "<p>The layer of the table with the most supported nodes (" + where + ", layer " +
        std::to_string(slice->z_index) + ", node spacing " + Fixed(slice->spacing, 0) +
        " mm). Hatched: nodes no sample supports (the table fades to the registration "
        "there).</p>";
    section.AddFigure(
        SlicePlot(
            *slice, "tracker-distortion-" + id, "Distortion removed (position), " + where,
            "|correction| (mm)", [](const Node& n) { return n.dp_mm; }, true),
        numbers);
    section.AddFigure(
        SlicePlot(
            *slice, "tracker-orientation-" + id, "Distortion removed (orientation), " + where,
            "|rotation| (deg)", [](const Node& n) { return n.rotation_deg; }, true),
        "<p>The rotation the table applies to the receiver's orientation at each node.</p>");
    section.AddFigure(
        SlicePlot(
            *slice, "tracker-after-" + id, "Predicted error after correction, " + where,
            "predicted error (mm)", [](const Node& n) { return n.predicted_mm; }, false),
        "<p>The per-reading error the table predicts after its correction (far from the data "
        "it is the registration-only error).</p>");
    section.AddFigure(
        SlicePlot(
            *slice, "tracker-coverage-" + id, "Sample coverage, " + where,
            "support (weighted samples)", [](const Node& n) { return n.support; }, true),
        "<p>How many samples (weighted by distance) support each node.</p>");
  }
  out.push_back(std::move(section));
}

}  // namespace colocate::report::detail
