#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "idl/wire/wire.hpp"
#include "storage/measurements.hpp"

// The samples `colocate record` sends: read from the calibration stages' CSV files, or taken
// from the simulators. Samples are numbered 0, 1, ... in file order (seq = data row index), so
// recording the same file again is a resume: the server finds identical samples and stores
// nothing twice.
namespace colocate::cli {

struct RecordInput {
  std::optional<storage::Eye> eye;        // eye-alignment: required
  std::optional<double> screen_width_mm;  // screen: the measured size (needed for corners)
  std::optional<double> screen_height_mm;
  // phantom-grid --simulate: where to write the simulator's starting model (MODEL.json, what
  // `colocate solve --kind phantom --model` needs); empty: nowhere.
  std::string simulated_model_path;
};

// Reads FILE.csv of `kind`:
//   phantom-grid   SAMPLES.csv  grid, qx_mm..qz_mm, psi1_rad..psi6_rad
//   tracker-link   LINK.csv     stylus_x_mm..stylus_qz, tracker_x_mm..tracker_qz
//   pivot          POSES.csv    px_mm,py_mm,pz_mm and qw..qz or R00..R22
//   touch          TOUCHES.csv  the pose columns and tx_mm,ty_mm,tz_mm
//   eye-alignment  ALIGN.csv    the pose columns, mx_mm..mz_mm, qx_mm..qz_mm
//   world          WORLD.csv    ox_mm,oy_mm,oz_mm (origin, screen frame) and either a touched
//                               point on each axis xx_mm,xy_mm,xz_mm / yx_mm,yy_mm,yz_mm or
//                               directions xdx,xdy,xdz / ydx,ydy,ydz; optional left_handed 0|1
//   screen         CORNERS.csv  px_mm,py_mm,pz_mm and `corner` and/or sx_mm,sy_mm
// Raw forms (the server chains them through the active upstream results; where a file has both,
// the raw columns are used and the choice is printed):
//   tracker-link   psi1_rad..psi6_rad with tracker_x_mm..tracker_qz
//   pivot          tracker_x_mm..tracker_qz (the reading as the tracker reports it)
//   touch          tracker_x_mm..tracker_qz with psi1_rad..psi6_rad (the probe tip on the point)
//                  or tx_mm,ty_mm,tz_mm (the point in the transmitter frame)
//   eye-alignment  head_x_mm..head_qz (the head receiver's reading), marker_x_mm,marker_y_mm
//                  (the marker on the screen, screen frame) and psi1_rad..psi6_rad (the probe
//                  tip on the line of sight)
//   screen         psi1_rad..psi6_rad (the probe tip on the point) with `corner` and/or
//                  sx_mm,sy_mm
//   world          origin_psi1_rad.., x_psi1_rad.., y_psi1_rad.. (the origin and a point on each
//                  axis touched with the probe), optional left_handed
// An optional recorded_us column gives each row's time; without it every row carries the
// file's modification time (stable, so a re-recording is a duplicate and not a conflict).
// Throws std::runtime_error naming the file, line and column.
std::vector<wire::WireSample> ReadRecordSamples(storage::MeasurementKind kind,
                                                const std::string& path, const RecordInput& input);

// Simulated samples of `kind` from clients/sim (seeded; recorded_us = seq, fixed so that a
// repeated simulation with the same seed is a duplicate).
std::vector<wire::WireSample> SimulateRecordSamples(storage::MeasurementKind kind,
                                                    std::uint32_t seed, const RecordInput& input);

}  // namespace colocate::cli
