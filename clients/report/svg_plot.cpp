#include "clients/report/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace colocate::report {
namespace {

constexpr double kLeft = 72, kRight = 24, kTop = 34, kBottom = 52, kColourBar = 78;

// A data range being gathered, then widened into a drawable one.
struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", v);
  return buffer;
}

double Transform(const Axis& axis, double v) { return axis.log ? std::log10(v) : v; }

// The drawable range of an axis in transformed units: the fixed bounds, else the data's with a
// 4% margin; a degenerate range is widened to one unit around it.
Range Resolve(const Axis& axis, Range data, const std::string& which) {
  if (axis.log) {
    if (!data.empty() && data.lo <= 0) {
      throw std::invalid_argument(which + " axis '" + axis.label +
                                  "' is logarithmic but has data <= 0");
    }
    if (!data.empty()) data = Range{std::log10(data.lo), std::log10(data.hi)};
  }
  if (!axis.names.empty()) {
    data.Add(-0.5);
    data.Add(static_cast<double>(axis.names.size()) - 0.5);
  }
  if (data.empty()) data = Range{0.0, 1.0};
  const double span = data.hi - data.lo;
  Range out = data;
  if (axis.names.empty()) {
    const double margin = span > 0 ? 0.04 * span : std::max(1.0, std::abs(data.lo) * 0.1);
    out.lo -= margin;
    out.hi += margin;
  }
  if (axis.min) out.lo = Transform(axis, *axis.min);
  if (axis.max) out.hi = Transform(axis, *axis.max);
  if (!(out.hi > out.lo)) out.hi = out.lo + 1.0;
  return out;
}

// Maps transformed data coordinates into pixels.
struct Frame {
  Range x, y;
  double left = 0, top = 0, width = 0, height = 0;
  double Px(double v) const { return left + (v - x.lo) / (x.hi - x.lo) * width; }
  double Py(double v) const { return top + height - (v - y.lo) / (y.hi - y.lo) * height; }
};

void CheckSeries(const Series& s, std::size_t index) {
  const std::string name = "series " + std::to_string(index) + " ('" + s.name + "')";
  if (s.x.size() != s.y.size()) {
    throw std::invalid_argument(name + ": x has " + std::to_string(s.x.size()) + " values, y " +
                                std::to_string(s.y.size()));
  }
  if (!s.y_error.empty() && s.y_error.size() != s.y.size()) {
    throw std::invalid_argument(name + ": y_error has " + std::to_string(s.y_error.size()) +
                                " values, y " + std::to_string(s.y.size()));
  }
  if (s.bar_slots < 1 || s.bar_slot < 0 || s.bar_slot >= s.bar_slots) {
    throw std::invalid_argument(name + ": bar_slot must be in 0..bar_slots-1");
  }
}

// Many long category names are written slanted so they do not overlap.
bool SlantedNames(const Axis& axis) {
  if (axis.names.size() <= 8) return false;
  for (const auto& name : axis.names) {
    if (name.size() > 4) return true;
  }
  return false;
}

void DrawTicks(std::ostringstream& svg, const Frame& f, const Axis& axis, bool is_x) {
  const Range& r = is_x ? f.x : f.y;
  std::vector<std::pair<double, std::string>> ticks;  // transformed position, label
  if (!axis.names.empty()) {
    const std::size_t stride = std::max<std::size_t>(1, axis.names.size() / 24 + 1);
    for (std::size_t i = 0; i < axis.names.size(); i += stride) {
      ticks.emplace_back(static_cast<double>(i), axis.names[i]);
    }
  } else if (axis.log) {
    for (double k = std::ceil(r.lo); k <= std::floor(r.hi) + 1e-9; k += 1.0) {
      ticks.emplace_back(k, FormatTick(std::pow(10.0, k), std::pow(10.0, k)));
    }
  } else {
    const std::vector<double> values = NiceTicks(r.lo, r.hi);
    const double step = values.size() > 1 ? values[1] - values[0] : 1.0;
    for (double v : values) ticks.emplace_back(v, FormatTick(v, step));
  }
  for (const auto& [v, label] : ticks) {
    if (is_x && SlantedNames(axis)) {
      const double px = f.Px(v);
      svg << "<line class='grid' x1='" << Num(px) << "' y1='" << Num(f.top) << "' x2='" << Num(px)
          << "' y2='" << Num(f.top + f.height) << "' stroke='#e4e4e4'/>"
          << "<text transform='translate(" << Num(px + 3) << " " << Num(f.top + f.height + 10)
          << ") rotate(-40)' text-anchor='end'>" << EscapeXml(label) << "</text>";
    } else if (is_x) {
      const double px = f.Px(v);
      svg << "<line class='grid' x1='" << Num(px) << "' y1='" << Num(f.top) << "' x2='" << Num(px)
          << "' y2='" << Num(f.top + f.height) << "' stroke='#e4e4e4'/>"
          << "<text x='" << Num(px) << "' y='" << Num(f.top + f.height + 15)
          << "' text-anchor='middle'>" << EscapeXml(label) << "</text>";
    } else {
      const double py = f.Py(v);
      svg << "<line class='grid' x1='" << Num(f.left) << "' y1='" << Num(py) << "' x2='"
          << Num(f.left + f.width) << "' y2='" << Num(py) << "' stroke='#e4e4e4'/>"
          << "<text x='" << Num(f.left - 6) << "' y='" << Num(py + 4) << "' text-anchor='end'>"
          << EscapeXml(label) << "</text>";
    }
  }
}

void DrawSeries(std::ostringstream& svg, const Frame& f, const Plot& plot, const Series& s) {
  auto tx = [&](double v) { return Transform(plot.x, v); };
  auto ty = [&](double v) { return Transform(plot.y, v); };
  if (s.style == Series::Style::kBars) {
    const double slot = 0.8 / s.bar_slots;
    const double base = plot.y.log ? f.y.lo : std::clamp(0.0, f.y.lo, f.y.hi);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      const double x0 = f.Px(s.x[i] - 0.4 + slot * s.bar_slot);
      const double x1 = f.Px(s.x[i] - 0.4 + slot * (s.bar_slot + 1));
      const double y0 = f.Py(base), y1 = f.Py(ty(s.y[i]));
      svg << "<rect class='bar' x='" << Num(x0) << "' y='" << Num(std::min(y0, y1)) << "' width='"
          << Num(std::max(0.5, x1 - x0)) << "' height='" << Num(std::max(0.5, std::abs(y1 - y0)))
          << "' fill='" << s.colour << "'/>";
    }
  }
  if (s.style == Series::Style::kLine || s.style == Series::Style::kLinePoints) {
    std::string path;
    bool pen_down = false;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen_down = false;
        continue;
      }
      path += (pen_down ? " L" : " M") + Num(f.Px(tx(s.x[i]))) + " " + Num(f.Py(ty(s.y[i])));
      pen_down = true;
    }
    if (!path.empty()) {
      svg << "<path class='line' d='" << path << "' fill='none' stroke='" << s.colour
          << "' stroke-width='" << Num(s.width_px) << "'/>";
    }
  }
  if (s.style == Series::Style::kPoints || s.style == Series::Style::kLinePoints) {
    const double radius = s.style == Series::Style::kPoints ? s.width_px : s.width_px + 1.0;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      svg << "<circle class='point' cx='" << Num(f.Px(tx(s.x[i]))) << "' cy='"
          << Num(f.Py(ty(s.y[i]))) << "' r='" << Num(std::max(1.0, radius)) << "' fill='"
          << s.colour << "'/>";
    }
  }
  for (std::size_t i = 0; i < s.y_error.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.y_error[i])) {
      continue;
    }
    double cx = s.x[i];
    if (s.style == Series::Style::kBars) {
      const double slot = 0.8 / s.bar_slots;
      cx = s.x[i] - 0.4 + slot * (s.bar_slot + 0.5);
    }
    const double px = f.Px(tx(cx));
    const double lo = s.y[i] - s.y_error[i], hi = s.y[i] + s.y_error[i];
    if (plot.y.log && lo <= 0) continue;
    const double y0 = f.Py(ty(lo)), y1 = f.Py(ty(hi));
    svg << "<path class='error-bar' d='M" << Num(px) << " " << Num(y0) << " L" << Num(px) << " "
        << Num(y1) << " M" << Num(px - 3) << " " << Num(y0) << " L" << Num(px + 3) << " " << Num(y0)
        << " M" << Num(px - 3) << " " << Num(y1) << " L" << Num(px + 3) << " " << Num(y1)
        << "' stroke='" << s.colour << "' fill='none'/>";
  }
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo) || target < 1) return {};
  const double raw = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double multiple = 1.0;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    multiple = m;
    if (m * magnitude >= raw) break;
  }
  const double step = multiple * magnitude;
  // Each tick as an integer count of the power of ten, divided (not multiplied) by its inverse
  // below 1, so 0.6 is the double nearest 0.6 and not 3 * 0.2.
  const double inverse = magnitude < 1.0 ? std::round(1.0 / magnitude) : 0.0;
  std::vector<double> ticks;
  const long first = static_cast<long>(std::ceil(lo / step - 1e-9));
  const long last = static_cast<long>(std::floor(hi / step + 1e-9));
  for (long k = first; k <= last; ++k) {
    const double units = static_cast<double>(k) * multiple;
    ticks.push_back(inverse > 0.0 ? units / inverse : units * magnitude);
  }
  return ticks;
}

std::string FormatTick(double value, double step) {
  char buffer[32];
  const double magnitude = std::max(std::abs(value), std::abs(step));
  if (magnitude != 0 && (magnitude >= 1e6 || magnitude < 1e-3)) {
    std::snprintf(buffer, sizeof buffer, "%.3g", value);
    return buffer;
  }
  const int decimals =
      step > 0 ? std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6) : 0;
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string EscapeXml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string ScaleColour(double t) {
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0);
  // Light yellow, teal, dark blue (a sequential scale that prints in grey as light to dark).
  const double stops[3][3] = {{255, 255, 204}, {65, 182, 196}, {12, 44, 132}};
  const int i = t < 0.5 ? 0 : 1;
  const double u = t < 0.5 ? t / 0.5 : (t - 0.5) / 0.5;
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x",
                static_cast<int>(std::lround(stops[i][0] + u * (stops[i + 1][0] - stops[i][0]))),
                static_cast<int>(std::lround(stops[i][1] + u * (stops[i + 1][1] - stops[i][1]))),
                static_cast<int>(std::lround(stops[i][2] + u * (stops[i + 1][2] - stops[i][2]))));
  return buffer;
}

std::string RenderSvg(const Plot& plot) {
  if (plot.id.empty()) throw std::invalid_argument("plot: id is empty");
  if (!plot.cells.empty() && plot.colour_label.empty()) {
    throw std::invalid_argument("plot '" + plot.id + "': cells need a colour_label");
  }
  Range xs, ys, values;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const Series& s = plot.series[i];
    CheckSeries(s, i);
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      xs.Add(s.x[k]);
      ys.Add(s.y[k]);
      if (!s.y_error.empty() && std::isfinite(s.y_error[k])) {
        ys.Add(s.y[k] + s.y_error[k]);
        if (!plot.y.log || s.y[k] - s.y_error[k] > 0) ys.Add(s.y[k] - s.y_error[k]);
      }
    }
    if (s.style == Series::Style::kBars && !plot.y.log) ys.Add(0.0);
  }
  for (const Segment& g : plot.segments) {
    xs.Add(g.x0), xs.Add(g.x1), ys.Add(g.y0), ys.Add(g.y1);
  }
  for (const Cell& c : plot.cells) {
    xs.Add(c.x0), xs.Add(c.x1), ys.Add(c.y0), ys.Add(c.y1);
    if (c.value) values.Add(*c.value);
  }
  for (const Band& b : plot.bands) xs.Add(b.x0), xs.Add(b.x1);

  const double bar = plot.cells.empty() ? 0.0 : kColourBar;
  Frame f;
  f.left = kLeft;
  f.top = kTop;
  f.width = std::max(50.0, plot.width_px - kLeft - kRight - bar);
  const double slant = SlantedNames(plot.x) ? 80.0 : 0.0;  // room for slanted category names
  f.height = std::max(50.0, plot.height_px - kTop - kBottom - slant);
  f.x = Resolve(plot.x, xs, "x");
  f.y = Resolve(plot.y, ys, "y");
  if (plot.equal_aspect) {
    const double scale = std::min(f.width / (f.x.hi - f.x.lo), f.height / (f.y.hi - f.y.lo));
    const double xc = 0.5 * (f.x.lo + f.x.hi), yc = 0.5 * (f.y.lo + f.y.hi);
    f.x = Range{xc - 0.5 * f.width / scale, xc + 0.5 * f.width / scale};
    f.y = Range{yc - 0.5 * f.height / scale, yc + 0.5 * f.height / scale};
  }
  if (values.empty()) values = Range{0.0, 1.0};
  const double v_lo = plot.colour_min.value_or(values.lo);
  double v_hi = plot.colour_max.value_or(values.hi);
  if (!(v_hi > v_lo)) v_hi = v_lo + 1.0;

  std::ostringstream svg;
  const std::string id = EscapeXml(plot.id);
  svg << "<svg xmlns='http://www.w3.org/2000/svg' class='figure' id='" << id << "' width='"
      << plot.width_px << "' height='" << plot.height_px << "' viewBox='0 0 " << plot.width_px
      << " " << plot.height_px << "' role='img' aria-labelledby='" << id
      << "-title' font-family='sans-serif' font-size='11'>"
      << "<title id='" << id << "-title'>" << EscapeXml(plot.title) << "</title>"
      << "<defs><clipPath id='" << id << "-clip'><rect x='" << Num(f.left) << "' y='" << Num(f.top)
      << "' width='" << Num(f.width) << "' height='" << Num(f.height)
      << "'/></clipPath><pattern id='" << id
      << "-hatch' width='6' height='6' patternUnits='userSpaceOnUse'><rect width='6' "
         "height='6' fill='#f2f2f2'/><path d='M0 6 L6 0' stroke='#b0b0b0'/></pattern></defs>"
      << "<text class='title' x='" << Num(f.left) << "' y='18' font-size='13' "
      << "font-weight='bold'>" << EscapeXml(plot.title) << "</text>";
  DrawTicks(svg, f, plot.x, true);
  DrawTicks(svg, f, plot.y, false);
  svg << "<g class='data' clip-path='url(#" << id << "-clip)'>";
  for (const Band& b : plot.bands) {
    const double x0 = f.Px(Transform(plot.x, b.x0)), x1 = f.Px(Transform(plot.x, b.x1));
    svg << "<rect class='band' x='" << Num(std::min(x0, x1)) << "' y='" << Num(f.top) << "' width='"
        << Num(std::max(1.0, std::abs(x1 - x0))) << "' height='" << Num(f.height) << "' fill='"
        << b.colour << "' fill-opacity='0.15'><title>" << EscapeXml(b.label) << "</title></rect>";
  }
  for (const Cell& c : plot.cells) {
    const double x0 = f.Px(c.x0), x1 = f.Px(c.x1), y0 = f.Py(c.y0), y1 = f.Py(c.y1);
    const std::string fill =
        c.value ? ScaleColour((*c.value - v_lo) / (v_hi - v_lo)) : "url(#" + id + "-hatch)";
    svg << "<rect class='cell' x='" << Num(std::min(x0, x1)) << "' y='" << Num(std::min(y0, y1))
        << "' width='" << Num(std::max(0.5, std::abs(x1 - x0))) << "' height='"
        << Num(std::max(0.5, std::abs(y1 - y0))) << "' fill='" << fill << "'/>";
  }
  for (const Segment& g : plot.segments) {
    svg << "<line class='segment' x1='" << Num(f.Px(Transform(plot.x, g.x0))) << "' y1='"
        << Num(f.Py(Transform(plot.y, g.y0))) << "' x2='" << Num(f.Px(Transform(plot.x, g.x1)))
        << "' y2='" << Num(f.Py(Transform(plot.y, g.y1))) << "' stroke='" << g.colour
        << "' stroke-width='" << Num(g.width_px) << "'/>";
  }
  for (const Series& s : plot.series) DrawSeries(svg, f, plot, s);
  for (const Note& n : plot.notes) {
    svg << "<text class='note' x='" << Num(f.Px(Transform(plot.x, n.x)) + 4) << "' y='"
        << Num(f.Py(Transform(plot.y, n.y)) - 4) << "'>" << EscapeXml(n.text) << "</text>";
  }
  svg << "</g><rect class='frame' x='" << Num(f.left) << "' y='" << Num(f.top) << "' width='"
      << Num(f.width) << "' height='" << Num(f.height) << "' fill='none' stroke='#333'/>"
      << "<text class='axis-label' x='" << Num(f.left + f.width / 2) << "' y='"
      << Num(plot.height_px - 14.0) << "' text-anchor='middle'>" << EscapeXml(plot.x.label)
      << "</text><text class='axis-label' transform='translate(16 " << Num(f.top + f.height / 2)
      << ") rotate(-90)' text-anchor='middle'>" << EscapeXml(plot.y.label) << "</text>";
  // Legend, top right inside the frame.
  double ly = f.top + 14;
  for (const Series& s : plot.series) {
    if (s.name.empty()) continue;
    const double lx = f.left + f.width - 150;
    svg << "<rect x='" << Num(lx - 4) << "' y='" << Num(ly - 10) << "' width='152' height='15' "
        << "fill='white' fill-opacity='0.8'/><rect class='legend-key' x='" << Num(lx) << "' y='"
        << Num(ly - 7) << "' width='12' height='8' fill='" << s.colour << "'/><text x='"
        << Num(lx + 16) << "' y='" << Num(ly) << "'>" << EscapeXml(s.name) << "</text>";
    ly += 15;
  }
  if (!plot.cells.empty()) {
    const double bx = f.left + f.width + 18, steps = 24;
    for (int i = 0; i < steps; ++i) {
      const double t = (i + 0.5) / steps;
      svg << "<rect class='colour-bar' x='" << Num(bx) << "' y='"
          << Num(f.top + f.height * (1.0 - (i + 1) / steps)) << "' width='14' height='"
          << Num(f.height / steps + 0.5) << "' fill='" << ScaleColour(t) << "'/>";
    }
    const std::vector<double> ticks = NiceTicks(v_lo, v_hi, 4);
    const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
    for (double v : ticks) {
      const double py = f.top + f.height * (1.0 - (v - v_lo) / (v_hi - v_lo));
      svg << "<text x='" << Num(bx + 18) << "' y='" << Num(py + 4) << "'>" << FormatTick(v, step)
          << "</text>";
    }
    svg << "<text class='axis-label' transform='translate(" << Num(bx + 60) << " "
        << Num(f.top + f.height / 2) << ") rotate(-90)' text-anchor='middle'>"
        << EscapeXml(plot.colour_label) << "</text>";
  }
  svg << "</svg>";
  return svg.str();
}

}  // namespace colocate::report
