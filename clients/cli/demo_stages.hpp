#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "storage/store.hpp"

namespace colocate::cli {

// What every stage of `colocate demo` works with: the database it records into, the directory
// for files, the seed of the simulated workbench and the workbench's name.
struct DemoContext {
  storage::Store& store;
  std::filesystem::path dir;
  std::uint32_t seed = 1;
  std::string workbench;
};

// Device names of the simulated workbench.
inline constexpr const char* kDemoPhantom = "phantom-3.0L";
inline constexpr const char* kDemoTracker = "fastrak";
inline constexpr const char* kDemoScreen = "screen";

void RegisterDemoWorkbench(DemoContext& context);

// Stage 1: PHANToM kinematic calibration (paper 4.2 and 6): grid samples recorded, offsets and
// full calibrations stored (full active), the Figure 7 comparison and the truth errors printed.
void RunPhantomStage(DemoContext& context);

}  // namespace colocate::cli
