// The correction table: usable cells of legacy tables, the continuous policy, validation, grid
// covering.
#include "calib/tracker/correction_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace colocate::calib {
namespace {

GridGeometry SmallGrid() {
  GridGeometry g;
  g.origin_mm = Eigen::Vector3d(0.0, 0.0, 0.0);
  g.spacing_mm = 10.0;
  g.dims = {4, 3, 3};
  return g;
}

// The earlier stored form: cells without full support pass readings through.
TableTrust Legacy() {
  TableTrust trust;
  trust.continuous = false;
  return trust;
}

std::vector<NodeCorrection> SupportedNodes(const GridGeometry& g) {
  std::vector<NodeCorrection> nodes(g.NodeCount());
  for (auto& n : nodes) {
    n.dp_mm = Eigen::Vector3d(1.0, 2.0, 3.0);
    n.support = 5.0;
    n.supported = true;
  }
  return nodes;
}

TEST(CorrectionTableTest, ACellWithAnUnsupportedNodePassesReadingsThrough) {
  const GridGeometry g = SmallGrid();
  std::vector<NodeCorrection> nodes = SupportedNodes(g);
  nodes[g.NodeIndex(3, 0, 0)].supported = false;  // corner of cell (2, 0, 0) only
  const CorrectionTable table(g, {{g.origin_mm, g.MaxCorner()}}, nodes, Legacy());
  EXPECT_EQ(table.UsableCellCount(), g.CellCount() - 1);
  EXPECT_FALSE(table.CellUsable(g.CellIndex(2, 0, 0)));
  const CorrectionTableView view = table.View();
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const CorrectedPose inside_bad_cell = view.Correct(Eigen::Vector3d(25.0, 5.0, 5.0), q);
  EXPECT_FALSE(inside_bad_cell.in_table);
  EXPECT_EQ(inside_bad_cell.p_transmitter_receiver, Eigen::Vector3d(25.0, 5.0, 5.0));
  const CorrectedPose neighbour = view.Correct(Eigen::Vector3d(15.0, 5.0, 5.0), q);
  EXPECT_TRUE(neighbour.in_table);
  EXPECT_LT((neighbour.p_transmitter_receiver - Eigen::Vector3d(16.0, 7.0, 8.0)).norm(), 1e-5);
}

TEST(CorrectionTableTest, CellsOutsideEveryRegionBoxAreNotUsable) {
  const GridGeometry g = SmallGrid();
  // A region covering only x in [0, 12]: cells 0 and 1 along x overlap it, cell 2 does not.
  const CorrectionTable table(g, {{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(12, 20, 20)}},
                              SupportedNodes(g), Legacy());
  EXPECT_TRUE(table.CellUsable(g.CellIndex(1, 1, 1)));
  EXPECT_FALSE(table.CellUsable(g.CellIndex(2, 1, 1)));
  EXPECT_FALSE(
      table.View().Correct(Eigen::Vector3d(25, 5, 5), Eigen::Quaterniond::Identity()).in_table);
}

TEST(CorrectionTableTest, RefusesMalformedTablesNamingTheProblem) {
  const GridGeometry g = SmallGrid();
  auto message = [&](GridGeometry grid, std::vector<Box3> regions, std::vector<NodeCorrection> n) {
    try {
      CorrectionTable t(grid, std::move(regions), std::move(n), TableTrust{});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const Box3 box{g.origin_mm, g.MaxCorner()};
  std::vector<NodeCorrection> short_nodes = SupportedNodes(g);
  short_nodes.pop_back();
  EXPECT_NE(message(g, {box}, short_nodes).find("35 nodes given, the grid has 36"),
            std::string::npos);
  std::vector<NodeCorrection> nan_nodes = SupportedNodes(g);
  nan_nodes[7].rotation_vector_rad.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(g, {box}, nan_nodes).find("node 7 has a non-finite value"), std::string::npos);
  GridGeometry flat = g;
  flat.dims[2] = 1;
  EXPECT_NE(message(flat, {box}, SupportedNodes(flat)).find("dims[2] must be at least 2"),
            std::string::npos);
  GridGeometry zero = g;
  zero.spacing_mm = 0.0;
  EXPECT_NE(message(zero, {box}, SupportedNodes(g)).find("spacing_mm"), std::string::npos);
  EXPECT_NE(message(g, {}, SupportedNodes(g)).find("no region box"), std::string::npos);
  const Box3 inverted{Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(1, 1, 1)};
  EXPECT_NE(message(g, {inverted}, SupportedNodes(g)).find("region box 0"), std::string::npos);
  std::vector<NodeCorrection> negative_error = SupportedNodes(g);
  negative_error[3].predicted_error_mm = -1.0;
  EXPECT_NE(message(g, {box}, negative_error).find("node 3 has a predicted_error_mm"),
            std::string::npos);
  TableTrust bad_margin;
  bad_margin.margin_mm = std::numeric_limits<double>::quiet_NaN();
  try {
    CorrectionTable t(g, {box}, SupportedNodes(g), bad_margin);
    ADD_FAILURE() << "a NaN margin was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("margin_mm"), std::string::npos) << e.what();
  }
}

TEST(CorrectionTableTest, AContinuousTableCorrectsEveryCellAndFlagsByTheMargin) {
  // The same unsupported node as above: a continuous table still corrects there.
  const GridGeometry g = SmallGrid();
  std::vector<NodeCorrection> nodes = SupportedNodes(g);
  nodes[g.NodeIndex(3, 0, 0)].supported = false;
  for (auto& n : nodes) n.predicted_error_mm = 0.9;
  TableTrust trust;
  trust.margin_mm = 5.0;
  trust.far_error_mm = 12.0;
  // The region covers x in [0, 12]; with the 5 mm margin readings up to x = 17 are in_table.
  const CorrectionTable table(g, {{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(12, 20, 20)}}, nodes,
                              trust);
  EXPECT_EQ(table.UsableCellCount(), g.CellCount());
  const CorrectionTableView view = table.View();
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const CorrectedPose far_cell = view.Correct(Eigen::Vector3d(25.0, 5.0, 5.0), q);
  EXPECT_FALSE(far_cell.in_table);  // beyond the margin, yet corrected
  EXPECT_LT((far_cell.p_transmitter_receiver - Eigen::Vector3d(26.0, 7.0, 8.0)).norm(), 1e-5);
  EXPECT_NEAR(far_cell.predicted_error_mm, 0.9, 1e-6);
  EXPECT_TRUE(view.Correct(Eigen::Vector3d(16.9, 5.0, 5.0), q).in_table);
  EXPECT_FALSE(view.Correct(Eigen::Vector3d(17.1, 5.0, 5.0), q).in_table);
  // Outside the grid: unchanged, with the table's far error.
  const CorrectedPose outside = view.Correct(Eigen::Vector3d(-1.0, 5.0, 5.0), q);
  EXPECT_EQ(outside.p_transmitter_receiver, Eigen::Vector3d(-1.0, 5.0, 5.0));
  EXPECT_FALSE(outside.in_table);
  EXPECT_EQ(outside.predicted_error_mm, 12.0);
}

TEST(CorrectionTableTest, ALegacyTablePredictsNoError) {
  const GridGeometry g = SmallGrid();
  const CorrectionTable table(g, {{g.origin_mm, g.MaxCorner()}}, SupportedNodes(g), Legacy());
  EXPECT_TRUE(std::isnan(table.View()
                             .Correct(Eigen::Vector3d(5, 5, 5), Eigen::Quaterniond::Identity())
                             .predicted_error_mm));
}

TEST(CorrectionTableTest, GridCoveringSpansAllRegionBoxes) {
  const std::vector<Box3> boxes = {
      {Eigen::Vector3d(-300, 100, 150), Eigen::Vector3d(300, 500, 450)},
      {Eigen::Vector3d(-250, -150, 650), Eigen::Vector3d(250, 250, 900)}};
  const GridGeometry g = GridCovering(boxes, 50.0);
  EXPECT_EQ(g.origin_mm, Eigen::Vector3d(-300, -150, 150));
  EXPECT_EQ(g.dims[0], 13);  // 600 mm / 50 + 1
  EXPECT_EQ(g.dims[1], 14);  // 650 mm / 50 + 1
  EXPECT_EQ(g.dims[2], 16);  // 750 mm / 50 + 1
  for (const Box3& b : boxes) {
    EXPECT_TRUE((b.max_mm.array() <= g.MaxCorner().array()).all());
  }
  const GridGeometry odd = GridCovering(boxes, 70.0);
  EXPECT_TRUE((odd.MaxCorner().array() >= Eigen::Vector3d(300, 500, 900).array()).all());
  EXPECT_THROW(GridCovering(boxes, 0.01), std::invalid_argument);  // far too many nodes
  EXPECT_THROW(GridCovering({}, 50.0), std::invalid_argument);
}

TEST(CorrectionTableTest, PackedNodesAreThirtyTwoBytes) {
  EXPECT_EQ(sizeof(PackedNode), 32u);
  const GridGeometry g = SmallGrid();
  const CorrectionTable table(g, {{g.origin_mm, g.MaxCorner()}}, SupportedNodes(g), TableTrust{});
  EXPECT_EQ(table.EvaluatorBytes(), g.NodeCount() * 32 + g.CellCount());
}

}  // namespace
}  // namespace colocate::calib
