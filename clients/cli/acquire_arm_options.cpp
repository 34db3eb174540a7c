// The arm kinds' part of `colocate acquire`'s interface: which kinds they are, their options
// and their --help text (the phantom-grid defaults from GridStageOptions, i.e. the activation
// gate's limits). The acquisition itself is in acquire_arm.cpp.
#include <string>
#include <vector>

#include "clients/cli/acquire_arm.hpp"
#include "clients/cli/acquire_arm_stages.hpp"
#include "clients/cli/acquire_sources.hpp"

namespace colocate::cli {

bool IsArmKind(storage::MeasurementKind kind) {
  return kind == storage::MeasurementKind::kPhantomGrid ||
         kind == storage::MeasurementKind::kScreen || kind == storage::MeasurementKind::kWorld;
}

std::vector<OptionSpec> ArmAcquireOptions() {
  const GridStageOptions defaults;
  return {
      {"grid", "GRIDS.csv", "phantom-grid: the grid points (grid,qx_mm,qy_mm,qz_mm; psi ignored)"},
      {"grid-id", "N", "phantom-grid: only grid N of the file (a file without a grid column: N)"},
      {"model", "MODEL.json", "phantom-grid: the kinematic model to start from (needed)"},
      {"mode", "offsets|full", "phantom-grid: the final solve's mode (default full)"},
      {"max-condition", "C",
       "phantom-grid: the condition number gate (default " + Fixed(defaults.max_condition, 0) +
           ", the activation gate's; the paper's rule of thumb: 100)"},
      {"max-tip-stddev-mm", "MM",
       "phantom-grid: the predicted tip sigma's limit (default " +
           Fixed(defaults.max_tip_std_dev_mm, 2) + ", the activation gate's); the stage ends at " +
           Fixed(defaults.tip_margin, 1) + " of it"},
      {"max-tip-std-dev-mm", "MM",
       "phantom-grid: --max-tip-stddev-mm as phantom calibrate says it"},
      {"grid-placement-mm", "MM",
       "phantom-grid: the declared per-axis noise of the probe on a grid point (default " +
           Fixed(defaults.grid_placement_mm, 2) + ", the activation gate's)"},
      {"point-tolerance-mm", "MM",
       "phantom-grid: refuse a hold this far from the point asked for (default 25; 0: never)"},
      {"journal", "FILE",
       "phantom-grid: keep the samples here too, to resume the guidance; world: the holds before "
       "the sample's last (default colocate-acquire-SESSION.world-holds.csv)"},
      {"markers", "MARKERS.csv",
       "screen: the markers (corner and/or sx_mm,sy_mm); eye-alignment: the markers "
       "(marker_x_mm,marker_y_mm; screen mm)"},
      {"width-mm", "MM", "screen: the screen's width (the four corners without --markers)"},
      {"height-mm", "MM", "screen: the screen's height"},
      {"left-handed", "", "world: the frame is left-handed"},
  };
}

std::string ArmAcquireDescription() {
  const GridStageOptions d;
  std::string text =
      "Driven by the arm alone (--phantom, no --tracker); still means every joint within\n"
      "--still-joint-rad (default 0.002) over --still-s of the arm's own stream:\n"
      "  phantom-grid  the probe tip on the grid point named (--grid GRIDS.csv, the grid file of\n"
      "                `colocate phantom`; --grid-id N; --model MODEL.json). After each sample "
      "the\n"
      "                samples so far are calibrated: the condition number and the predicted tip\n"
      "                sigma (from the current estimate's Jacobian and the declared placement\n"
      "                noise --grid-placement-mm, as the activation gate computes it after the\n"
      "                solve) are shown with the weakest direction, and the next point is the one\n"
      "                that lowers the condition number most. Requirement: every point of every\n"
      "                grid in use touched (or --min-samples), and, for the fit the server's\n"
      "                validation makes (every third sample held out unless --solve-options says\n"
      "                otherwise), the predicted tip sigma at most MARGIN of --max-tip-stddev-mm\n"
      "                (default TIP mm, so GATE mm: the solved sigma uses the residuals' noise)\n"
      "                and the condition number at most --max-condition (default COND): the\n"
      "                activation gate's limits, so that a stage that ends by itself ends on a\n"
      "                result the server activates. Grid 1 (the bench) first; when one grid alone\n"
      "                cannot meet it (predicted, then measured with its every point) the "
      "guidance\n"
      "                says so, names the weakest direction and moves to grid 2 (nearly\n"
      "                perpendicular to the bench, paper 6), or asks for a second grid in the "
      "file\n"
      "                when it has one only. --journal FILE keeps the samples so that a resumed\n"
      "                session's guidance knows them.\n"
      "  screen        the probe tip on each marker in turn (--markers FILE, or the four corners\n"
      "                of --width-mm/--height-mm), raw; needs an active PHANToM result.\n"
      "  world         the origin, a point on the x axis, a point on the y axis, in that order: "
      "one\n"
      "                sample of three holds (--left-handed); needs active PHANToM and screen.\n"
      "                The first two holds are synced to --journal FILE as they are taken "
      "(default\n"
      "                colocate-acquire-SESSION.world-holds.csv here; removed once the sample is\n"
      "                durable): a resumed session continues from them.\n"
      "Default --min-samples/--max-samples: phantom-grid the number of points and three times\n"
      "it; screen the number of markers; world 1.\n";
  // The phantom-grid defaults, from GridStageOptions (the acceptance's limits).
  const auto put = [&](const std::string& name, const std::string& value) {
    text.replace(text.find(name), name.size(), value);
  };
  put("MARGIN", Fixed(d.tip_margin, 1));
  put("TIP", Fixed(d.max_tip_std_dev_mm, 2));
  put("GATE", Fixed(d.tip_gate_mm(), 2));
  put("COND", Fixed(d.max_condition, 0));
  text.pop_back();  // the last newline
  return text;
}

}  // namespace colocate::cli
