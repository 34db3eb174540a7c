// The report's SVG writer: ticks a reader can read, labels escaped, and inconsistent data
// refused by name.
#include "clients/report/svg_plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>

namespace colocate::report {
namespace {

std::size_t Count(const std::string& text, const std::string& pattern) {
  std::size_t n = 0;
  for (auto at = text.find(pattern); at != std::string::npos; at = text.find(pattern, at + 1)) ++n;
  return n;
}

TEST(NiceTicksTest, StepsAreOneTwoOrFiveTimesAPowerOfTen) {
  EXPECT_EQ(NiceTicks(0.0, 1.0), (std::vector<double>{0.0, 0.2, 0.4, 0.6, 0.8, 1.0}));
  EXPECT_EQ(NiceTicks(-3.2, 47.0), (std::vector<double>{0, 10, 20, 30, 40}));
  const std::vector<double> small = NiceTicks(0.0012, 0.0031, 4);
  ASSERT_GE(small.size(), 3u);
  EXPECT_NEAR(small[1] - small[0], 0.0005, 1e-12);
  EXPECT_TRUE(NiceTicks(1.0, 1.0).empty());
  EXPECT_TRUE(NiceTicks(NAN, 1.0).empty());
}

TEST(NiceTicksTest, LabelsCarryTheDecimalsTheStepNeeds) {
  EXPECT_EQ(FormatTick(0.25, 0.05), "0.25");
  EXPECT_EQ(FormatTick(100.0, 50.0), "100");
  EXPECT_EQ(FormatTick(1.5, 0.5), "1.5");
  EXPECT_EQ(FormatTick(0.00001, 0.00001), "1e-05");
}

TEST(RenderSvgTest, DrawsAxesLabelsAndEveryPoint) {
  Plot plot;
  plot.id = "p1";
  plot.title = "residuals <of> \"grid\" & more";
  plot.x.label = "sample";
  plot.y.label = "deviation (mm)";
  plot.series.push_back({"full", Series::Style::kPoints, {0, 1, 2}, {0.5, 1.0, 2.0}, {}, "#000"});
  const std::string svg = RenderSvg(plot);
  EXPECT_EQ(svg.rfind("<svg xmlns='http://www.w3.org/2000/svg' class='figure' id='p1'", 0), 0u);
  EXPECT_NE(svg.find("residuals &lt;of&gt; &quot;grid&quot; &amp; more"), std::string::npos);
  EXPECT_EQ(svg.find("<of>"), std::string::npos);
  EXPECT_NE(svg.find(">deviation (mm)</text>"), std::string::npos);
  EXPECT_EQ(Count(svg, "class='point'"), 3u);
  EXPECT_NE(svg.find(">full</text>"), std::string::npos);  // legend
  EXPECT_GE(Count(svg, "class='grid'"), 6u);               // ticks on both axes
}

TEST(RenderSvgTest, SkipsNonFiniteValuesAsGaps) {
  Plot plot;
  plot.id = "gap";
  plot.series.push_back({"", Series::Style::kLinePoints, {0, 1, 2, 3}, {1, NAN, 2, 3}, {}});
  const std::string svg = RenderSvg(plot);
  EXPECT_EQ(Count(svg, "class='point'"), 3u);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  // Two runs of the line: M (move) twice.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("class='line' d='([^']*)'")));
  EXPECT_EQ(Count(m[1].str(), "M"), 2u);
}

TEST(RenderSvgTest, BarsOfSeveralSeriesSitSideBySide) {
  Plot plot;
  plot.id = "bars";
  plot.x.names = {"a", "b"};
  plot.series.push_back({"n", Series::Style::kBars, {0, 1}, {1, 2}, {}, "#f00", 1.5, 0, 2});
  plot.series.push_back({"f", Series::Style::kBars, {0, 1}, {0.5, 0.7}, {}, "#00f", 1.5, 1, 2});
  const std::string svg = RenderSvg(plot);
  EXPECT_EQ(Count(svg, "class='bar'"), 4u);
  EXPECT_NE(svg.find(">a</text>"), std::string::npos);
  EXPECT_NE(svg.find(">b</text>"), std::string::npos);
}

TEST(RenderSvgTest, CellsWithoutAValueAreHatchedAndTheColourBarIsLabelled) {
  Plot plot;
  plot.id = "cells";
  plot.colour_label = "|correction| (mm)";
  plot.cells = {{0, 0, 1, 1, 0.5}, {1, 0, 2, 1, std::nullopt}};
  const std::string svg = RenderSvg(plot);
  EXPECT_EQ(Count(svg, "class='cell'"), 2u);
  EXPECT_EQ(Count(svg, "fill='url(#cells-hatch)'"), 1u);
  EXPECT_NE(svg.find(">|correction| (mm)</text>"), std::string::npos);
  EXPECT_GT(Count(svg, "class='colour-bar'"), 10u);
}

TEST(RenderSvgTest, RefusesInconsistentDataNamingTheSeries) {
  Plot plot;
  plot.id = "bad";
  plot.series.push_back({"held-out", Series::Style::kLine, {0, 1, 2}, {1, 2}, {}});
  try {
    RenderSvg(plot);
    FAIL() << "accepted x and y of different sizes";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("series 0 ('held-out'): x has 3 values, y 2"),
              std::string::npos)
        << e.what();
  }
  Plot log;
  log.id = "log";
  log.y.label = "singular value";
  log.y.log = true;
  log.series.push_back({"", Series::Style::kPoints, {0, 1}, {1.0, 0.0}, {}});
  EXPECT_THROW(RenderSvg(log), std::invalid_argument);
  Plot cells;
  cells.id = "c";
  cells.cells = {{0, 0, 1, 1, 1.0}};
  EXPECT_THROW(RenderSvg(cells), std::invalid_argument);  // no colour label
  Plot unnamed;
  EXPECT_THROW(RenderSvg(unnamed), std::invalid_argument);  // no id
}

TEST(RenderSvgTest, EqualAspectKeepsOneMillimetreTheSameOnBothAxes) {
  Plot plot;
  plot.id = "map";
  plot.equal_aspect = true;
  plot.width_px = 600;
  plot.height_px = 300;
  plot.segments.push_back({0, 0, 100, 0});
  plot.segments.push_back({0, 0, 0, 100});
  const std::string svg = RenderSvg(plot);
  std::smatch m;
  std::vector<double> lengths;
  const std::regex segment(
      "class='segment' x1='([-0-9.]+)' y1='([-0-9.]+)' x2='([-0-9.]+)' y2='([-0-9.]+)'");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), segment);
       it != std::sregex_iterator(); ++it) {
    const double dx = std::stod((*it)[3]) - std::stod((*it)[1]);
    const double dy = std::stod((*it)[4]) - std::stod((*it)[2]);
    lengths.push_back(std::hypot(dx, dy));
  }
  ASSERT_EQ(lengths.size(), 2u);
  EXPECT_NEAR(lengths[0], lengths[1], 0.02);
}

TEST(ScaleColourTest, RunsFromLightToDarkAndClamps) {
  EXPECT_EQ(ScaleColour(0.0), "#ffffcc");
  EXPECT_EQ(ScaleColour(1.0), "#0c2c84");
  EXPECT_EQ(ScaleColour(-5.0), ScaleColour(0.0));
  EXPECT_EQ(ScaleColour(7.0), ScaleColour(1.0));
  EXPECT_EQ(ScaleColour(NAN), ScaleColour(0.0));
}

}  // namespace
}  // namespace colocate::report
