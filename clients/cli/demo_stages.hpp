#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clients/cli/record_samples.hpp"
#include "clients/io/json_file.hpp"
#include "clients/lib/connection.hpp"
#include "clients/lib/recorder.hpp"
#include "clients/lib/solve_client.hpp"
#include "clients/sim/workbench/workbench_sim.hpp"
#include "storage/measurements.hpp"
#include "storage/results.hpp"

namespace colocate::cli {

// What every stage of `colocate demo` works with: the connection to the demo's server, a
// recorder and a solve client on it, the directory for files, the seed of the simulated
// workbench and the workbench's name. Stages record over DDS, ask the server to solve, and
// compare what comes back (and what the server publishes) with the simulated truth.
// The measured figures of a demo run in print order, for `colocate demo --json`: each stage's
// error against the truth before and after calibration, the colocation rows per user, and the
// stored results.
struct DemoSummary {
  nlohmann::json stages = nlohmann::json::array();
  nlohmann::json colocation = nlohmann::json::array();
  nlohmann::json results = nlohmann::json::array();
};

struct DemoContext {
  client::Connection& connection;
  client::Recorder& recorder;
  client::SolveClient& solver;
  std::filesystem::path dir;
  std::uint32_t seed = 1;
  std::string workbench;
  // The simulated workbench (sim::SimulateWorkbench(seed)) whose raw files, in files_dir, the
  // stages after the PHANToM record: the truth their results are checked against.
  const sim::SimulatedWorkbench* simulated = nullptr;
  std::filesystem::path files_dir;
  DemoSummary* summary = nullptr;  // filled when not null (--json)
  // --devices simulated-serial: the PHANToM grid, tracker link, screen, pivot, eye and world
  // stages are acquired by `colocate acquire` from simulated devices (a Fastrak on a
  // pseudo-terminal, the arm's joint stream over loopback TCP: the real device code paths)
  // instead of their files; the domain and partition are what those acquisitions connect with.
  bool simulated_serial = false;
  int domain = 0;
  std::string partition;
  // With `colocate demo --security PKI`: the recorder's identity directory (PKI/recorder,
  // absolute), the identity every acquisition connects with; empty without security.
  std::string recorder_identity;
};

// How long the demo waits for one acknowledgement, solve or publication.
inline constexpr std::chrono::seconds kDemoTimeout{120};

// `arguments` of a `colocate acquire` the demo runs, with the demo's connection appended
// (--domain, --partition, --workbench, --timeout-s, and --security with the recorder's identity
// when the demo runs secured): every acquisition reaches the demo's server.
inline std::vector<std::string> WithDemoConnection(const DemoContext& context,
                                                   std::vector<std::string> arguments) {
  arguments.insert(arguments.end(), {"--domain", std::to_string(context.domain), "--partition",
                                     context.partition, "--workbench", context.workbench,
                                     "--timeout-s", std::to_string(kDemoTimeout.count())});
  if (!context.recorder_identity.empty()) {
    arguments.insert(arguments.end(), {"--security", context.recorder_identity});
  }
  return arguments;
}

// Device names of the simulated workbench.
inline constexpr const char* kDemoPhantom = "phantom-3.0L";
inline constexpr const char* kDemoTracker = "fastrak";
inline constexpr const char* kDemoScreen = "screen";
inline constexpr const char* kDemoProjector = "projector";
inline constexpr const char* kDemoGlove = "glove";  // the pinch glove's receiver (a tracker)

// Records the raw file `file` (in files_dir) of `kind` as session `name` (for `user` and
// `application` when not empty), read as `colocate record --samples` reads it with `input`
// (the eye, the screen's size).
std::size_t RecordDemoFile(DemoContext& context, const std::string& name,
                           storage::MeasurementKind kind, const std::string& device,
                           const std::string& user, const std::string& file,
                           const RecordInput& input = {}, const std::string& application = "");

// Records `measurements` (sequence numbers 0, 1, ...) as session `name` over DDS and returns how
// many the server acknowledged as durable. Throws std::runtime_error unless all of them were.
std::size_t RecordDemoSession(DemoContext& context, const std::string& name,
                              storage::MeasurementKind kind, const std::string& device,
                              const std::string& user, const std::string& application,
                              const std::vector<storage::Measurement>& measurements);

// Asks the server to solve and prints one line: "  solved <what>: result 7 active (0.61 s)".
// Throws std::runtime_error with the server's message when it refuses.
client::SolveOutcome SolveDemo(DemoContext& context, const client::SolveSpec& spec,
                               const std::string& what);
// The named metric of a reply, if the server reported it.
std::optional<double> Metric(const client::SolveOutcome& outcome, const std::string& name);

// The errors of a stage against the simulated truth, as one printed line:
// "  <label>: before 3.42 mm -> after 0.61 mm".
void PrintBeforeAfter(DemoContext& context, const std::string& label, double before_mm,
                      double after_mm);

// Stage 1: PHANToM kinematic calibration (paper 4.2 and 6): grid samples recorded, offsets and
// full calibrations solved by the server, the truth errors printed.
void RunPhantomStage(DemoContext& context);
// A user's eye before calibration (head receiver frame): the textbook offset from a receiver
// worn on the glasses' bridge.
Eigen::Vector3d TextbookEye(bool left);

// Projector linearisation (paper 4.1), the first stage: grid intersections read against a sheet
// on the screen; the held-out check draws through the published correction.
void RunProjectorStage(DemoContext& context);
// Screen registration from markers touched with the probe (paper 4.1), as joint readings chained
// through the active PHANToM result.
void RunScreenStage(DemoContext& context);
// Tracker registration and distortion correction table (paper 4.3) from the raw link (joint
// readings chained through the PHANToM); the held-out check uses the device state the server
// publishes, as an application would.
void RunTrackerStage(DemoContext& context);
// Stylus hotspot by pivoting (paper 4.4) from raw tracker readings, corrected by the server; each
// user's pinch-glove hotspot by touching the probe tip (raw readings, points as joint readings).
void RunHotspotStage(DemoContext& context);
// The simulated workbench's users' eye offsets, head frames and eye separations (paper 4.4) from
// raw alignments composed through screen, tracker and PHANToM; checked on the published profiles.
void RunViewStage(DemoContext& context);
// The end product: the colocation error of held-out readings through the published chain,
// nominal against calibrated, and what each stage still contributes (demo_colocation_stage.cpp).
void RunColocationStage(DemoContext& context);
// The simulated workbench's applications' world frames (paper 4.4), application scope: origin
// and axis points touched with the probe (joint readings, through PHANToM and screen).
void RunWorldStage(DemoContext& context);

// --devices simulated-serial (demo_acquire_stages.cpp): `colocate acquire --auto --no-solve`
// from the simulated workbench's devices held at the poses its files list, in their order.
// The tracker link as session `session` (the Fastrak on a pseudo-terminal and the arm in step;
// the acquisition's lines go to DIR/acquire-<session>.log); returns the samples durable.
std::size_t AcquireDemoLink(DemoContext& context, const std::string& session);
// The screen markers as session `session`, the arm's stream alone.
void AcquireDemoScreen(DemoContext& context, const std::string& session);
// `app`'s origin, x and y points as session `session`, the arm's stream alone.
void AcquireDemoWorld(DemoContext& context, const sim::SimulatedApplication& app,
                      const std::string& session);

}  // namespace colocate::cli
