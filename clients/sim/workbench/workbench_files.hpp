#pragma once

#include <string>

#include "clients/sim/workbench/workbench_sim.hpp"
#include "idl/estimates/estimate_json.hpp"

// The simulated workbench's files, one per record kind (and per user and eye for eye
// alignments), in the raw forms `colocate record` reads, with the truth beside them. The layout
// and TRUTH.json's schema are in clients/sim/workbench/README.md.
namespace colocate::sim {

// TRUTH.json: the workbench's true parameters (schema in README.md).
estimates::Json WorkbenchTruthToJson(const SimulatedWorkbench& workbench,
                                     const WorkbenchSimOptions& options);

// VIEWING.json: the held-out frames' viewing geometry in the form `colocate-server
// --viewing-geometry` reads (server/publish/viewing_geometry.hpp), so that the profiles'
// predicted colocation error is evaluated where the demo measures it: the tips' box, and the
// eyes' midpoint (the head receiver's box moved by the users' mean true eye midpoint, in the
// receiver frame of an untilted head).
estimates::Json ViewingGeometryToJson(const SimulatedWorkbench& workbench,
                                      const WorkbenchSimOptions& options);

// Writes every file into `dir` (created if missing; each file atomically). Throws
// std::runtime_error naming the file that cannot be written.
void WriteWorkbenchFiles(const SimulatedWorkbench& workbench, const WorkbenchSimOptions& options,
                         const std::string& dir);

}  // namespace colocate::sim
