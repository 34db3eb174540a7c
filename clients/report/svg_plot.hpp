#pragma once

#include <optional>
#include <string>
#include <vector>

// A small SVG plot writer for the calibration report: one plot per figure, with axes, "nice"
// ticks (1, 2, 5 x 10^k), axis labels that carry their units, a legend, and a few layers
// (lines, points with error bars, bars, line segments, filled cells with a colour bar, shaded
// x-bands). The SVG is inline and self-contained (no fonts, scripts or links), so a report stays
// readable offline and printable. Pure string output: no files.
namespace colocate::report {

// One axis. Without min/max the range is taken from the data (with a small margin, and zero
// included for bars). `log` uses decades (all data must be > 0).
struct Axis {
  std::string label;  // with its unit, e.g. "held-out deviation (mm)"
  std::optional<double> min;
  std::optional<double> max;
  bool log = false;
  // Categorical ticks: tick i at x = i labelled names[i] (bars per sample or per stage).
  std::vector<std::string> names;
};

// A data series. x and y have the same length; y_error, when not empty, too (a symmetric
// error bar of that half-length). Non-finite points are skipped (a gap in a line).
struct Series {
  enum class Style { kLine, kPoints, kLinePoints, kBars };
  std::string name;  // the legend entry; empty: not in the legend
  Style style = Style::kLine;
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> y_error;
  std::string colour = "#1f77b4";
  double width_px = 1.5;  // line width, or point radius
  // Bars of several series side by side at one category: this series' slot of `bar_slots`.
  int bar_slot = 0;
  int bar_slots = 1;
};

// A straight segment in data coordinates (grids of Figures 5 and 6, ellipses as polylines).
struct Segment {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::string colour = "#444444";
  double width_px = 1.0;
};

// A filled rectangle in data coordinates whose colour comes from `value` on the plot's colour
// scale; a cell without a value is drawn hatched grey (e.g. an unsupported table node).
struct Cell {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::optional<double> value;
};

// A shaded vertical band from x0 to x1 (an active period of a result), with a label.
struct Band {
  double x0 = 0, x1 = 0;
  std::string label;
  std::string colour = "#2ca02c";
};

// A text label at a data position.
struct Note {
  double x = 0, y = 0;
  std::string text;
};

// A whole figure. Invariant checked by RenderSvg: every series has x.size() == y.size() (and
// y_error empty or of that size); a plot with cells has a colour_label.
struct Plot {
  std::string id;     // unique within the report: the SVG's id
  std::string title;  // printed above the plot
  Axis x;
  Axis y;
  std::vector<Series> series;
  std::vector<Segment> segments;
  std::vector<Cell> cells;
  std::string colour_label;  // the colour bar's label with unit
  std::optional<double> colour_min;
  std::optional<double> colour_max;
  std::vector<Band> bands;
  std::vector<Note> notes;
  int width_px = 640;
  int height_px = 360;
  // Same scale on both axes (a map: grids, eye positions); the ranges are widened to fit.
  bool equal_aspect = false;
};

// The plot as an <svg> element with class "figure". Throws std::invalid_argument naming the
// series or layer whose sizes disagree, or for a log axis over data <= 0.
std::string RenderSvg(const Plot& plot);

// Tick positions between lo and hi: about `target` of them at 1, 2 or 5 x 10^k steps.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);
// A tick label with as many decimals as the step needs ("0.25", "100", "1e-05").
std::string FormatTick(double value, double step);
// Text with &, <, >, " and ' escaped for XML and HTML.
std::string EscapeXml(const std::string& text);
// The colour of a value on the report's sequential scale (t in 0..1, clamped): light yellow
// to dark blue.
std::string ScaleColour(double t);

}  // namespace colocate::report
