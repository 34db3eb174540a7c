#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "clients/io/json_file.hpp"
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

// Opens a session named `name` of `kind`, records `measurements` in one durable batch (sequence
// numbers 0, 1, ...), ends it and returns how many were stored.
std::size_t RecordDemoSession(DemoContext& context, const std::string& name,
                              storage::MeasurementKind kind, const std::string& device,
                              const std::optional<std::string>& user,
                              const std::optional<std::string>& application,
                              const std::vector<storage::Measurement>& measurements);

// What a demo stage stores for one result.
struct DemoResult {
  storage::ResultSlot slot;
  io::Json estimate;
  io::Json uncertainty = io::Json::object();
  io::Json metrics = io::Json::object();
  std::optional<double> rms_mm;
  std::int64_t sample_count = 0;
  std::vector<std::string> sessions;
  bool active = true;
  std::string reason;
};
std::int64_t StoreDemoResult(DemoContext& context, const DemoResult& result);

// The errors of a stage against the simulated truth, as one printed line:
// "  <label>: before 3.42 mm -> after 0.61 mm".
void PrintBeforeAfter(const std::string& label, double before_mm, double after_mm);

// Stage 1: PHANToM kinematic calibration (paper 4.2 and 6): grid samples recorded, offsets and
// full calibrations stored (full active), the Figure 7 comparison and the truth errors printed.
void RunPhantomStage(DemoContext& context);

// Tracker registration and distortion correction table (paper 4.3): device scope.
void RunTrackerStage(DemoContext& context);
// Stylus hotspot by pivoting (paper 4.4): device scope.
void RunHotspotStage(DemoContext& context);
// Two users' eye offsets, head frames and eye separations (paper 4.4): user scope.
void RunViewStage(DemoContext& context, const std::vector<std::string>& users);
// World frames of two applications (paper 4.4): application scope.
void RunWorldStage(DemoContext& context, const std::vector<std::string>& applications);

}  // namespace colocate::cli
