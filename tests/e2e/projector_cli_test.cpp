// The projector stage end to end, every step a separate `colocate` process against a real
// server: a linearisation grid recorded (the file `colocate screen linearize` reads), solved,
// shown first in the chain, published, and exported as a warp grid whose nodes, drawn on the
// simulated projector (its own distortion model), appear where they are meant.
#include <Eigen/Core>
#include <cmath>

#include "calib/geometry/error_metrics.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/registration/registration_csv.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "tests/e2e/service_cli_fixture.hpp"

namespace colocate {
namespace {

class ProjectorCliTest : public ServiceCliTest {};

TEST_F(ProjectorCliTest, AGridRecordedAndSolvedIsExportedAsAWarpThatLandsWhereMeant) {
  sim::ProjectorGridOptions options;
  options.seed = 6;
  const sim::ProjectorGridSimulation simulation = sim::SimulateProjectorGrid(options);
  io::WriteGridFile(Path("GRID.csv"), simulation.grid);
  std::string out;
  // No projector result yet: the export says which stage to calibrate.
  EXPECT_EQ(Client("projector warp --out " + Path("WARP.csv"), &out), 1) << out;
  EXPECT_NE(out.find("colocate solve --kind projector"), std::string::npos) << out;

  Record("--kind projector-grid --samples " + Path("GRID.csv") + " --session projector-grid");
  const nlohmann::json solved = ClientJson("solve --kind projector --session projector-grid");
  ASSERT_EQ(solved.value("status", ""), "ok") << solved.dump(2);

  // The published device state says so (`colocate state`).
  const nlohmann::json state = ClientJson("state");
  ASSERT_TRUE(state.contains("projector")) << state.dump(2);
  EXPECT_EQ(state["projector"].value("result_id", 0), solved.value("result_id", -1));
  EXPECT_EQ(state["projector"].value("polynomial_degree", -1), 3);
  EXPECT_TRUE(state["screen"].is_null());

  const nlohmann::json chain = ClientJson("chain");
  ASSERT_TRUE(chain.contains("stages")) << chain.dump(2);
  EXPECT_EQ(chain["stages"][0].value("stage", ""), "projector");
  EXPECT_EQ(chain["stages"][0].value("state", ""), "current");
  EXPECT_EQ(chain["stages"][0].value("result_id", 0), solved.value("result_id", -1));

  // Exported over the server's device state; the screen's size given (no screen registration).
  ASSERT_EQ(Client("projector warp --out " + Path("WARP.csv") +
                       " --columns 17 --rows 13 --width-mm 1200 --height-mm 900 "
                       "--width-px 1600 --height-px 1200",
                   &out),
            0)
      << out;
  const io::CsvTable warp = io::CsvTable::ReadFile(Path("WARP.csv"));
  ASSERT_EQ(warp.row_count(), 17u * 13u);
  EXPECT_EQ(warp.Number(0, "ix_mm"), -600.0);
  EXPECT_EQ(warp.Number(0, "iy_mm"), -450.0);
  EXPECT_EQ(warp.Number(warp.row_count() - 1, "ix_mm"), 600.0);
  calib::ErrorAccumulator as_drawn, through_warp;
  for (std::size_t r = 0; r < warp.row_count(); ++r) {
    const Eigen::Vector2d meant(warp.Number(r, "ix_mm"), warp.Number(r, "iy_mm"));
    const Eigen::Vector2d drawn(warp.Number(r, "cx_mm"), warp.Number(r, "cy_mm"));
    as_drawn.Add((simulation.distortion.Apply(meant) - meant).norm());
    through_warp.Add((simulation.distortion.Apply(drawn) - meant).norm());
    // Pixels: the documented convention (origin upper left, v down) of the drawn point.
    EXPECT_NEAR(warp.Number(r, "u_px"), (drawn.x() / 1200.0 + 0.5) * 1600.0, 1e-3);
    EXPECT_NEAR(warp.Number(r, "v_px"), (0.5 - drawn.y() / 900.0) * 1200.0, 1e-3);
  }
  std::cout << "warp nodes: " << as_drawn.Rms() << " mm off as drawn, " << through_warp.Rms()
            << " mm through the warp (max " << through_warp.Metrics().max_mm << " mm)\n";
  EXPECT_GT(as_drawn.Rms(), 3.0);
  // Better than one reading of the grid (0.3 mm per axis); the corners extrapolate least well.
  EXPECT_LT(through_warp.Rms(), 0.3 * std::sqrt(2.0));

  // Without a size and without a screen registration the export cannot place its nodes.
  EXPECT_EQ(Client("projector warp --out " + Path("WARP2.csv"), &out), 2) << out;
  EXPECT_NE(out.find("--width-mm and --height-mm"), std::string::npos) << out;
}

}  // namespace
}  // namespace colocate
