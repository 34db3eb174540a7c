#pragma once

// Helpers of the server tests: a real colocate-server child process on a domain and partition
// of the test's own, DDS clients in the test process, and simulated measurements with known
// truth.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "clients/io/pose_record.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/request_reply.hpp"
#include "idl/wire/wire.hpp"
#include "storage/store.hpp"
#include "tests/idl/dds/dds_test_support.hpp"

namespace colocate::server::testing {

using dds::testing::ChildProcess;
using namespace std::chrono_literals;

inline std::filesystem::path TestDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("colocate-server-test-" + std::string(info->test_suite_name()) + "-" + info->name() +
              "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A colocate-server process. Start() waits for its "ready" line.
class ServerProcess {
 public:
  // `extra` arguments follow the others (e.g. --security DIR/NAME).
  ServerProcess(std::string db, int domain, std::string partition,
                std::string workbench = "bench-1", std::vector<std::string> extra = {})
      : db_(std::move(db)),
        domain_(domain),
        partition_(std::move(partition)),
        workbench_(std::move(workbench)),
        extra_(std::move(extra)) {}

  // Starts the server and waits up to `ready_within` for its ready line.
  void Start(std::chrono::seconds ready_within = 30s) {
    std::vector<std::string> argv{
        COLOCATE_SERVER_BINARY, "--db",     db_,           "--domain", std::to_string(domain_),
        "--partition",          partition_, "--workbench", workbench_};
    argv.insert(argv.end(), extra_.begin(), extra_.end());
    process_ = std::make_unique<ChildProcess>(argv);
    std::string line;
    ASSERT_TRUE(process_->ReadLine(&line, ready_within)) << "colocate-server did not start";
    ASSERT_NE(line.find("colocate-server ready"), std::string::npos) << line;
  }
  void Kill() {
    ::kill(process_->pid(), SIGKILL);
    process_->WaitExit(10s);
  }
  // SIGTERM; returns the exit code (0 for a clean stop).
  int Terminate() {
    ::kill(process_->pid(), SIGTERM);
    return process_->WaitExit(20s);
  }
  bool Running() const { return process_ && ::kill(process_->pid(), 0) == 0; }

 private:
  std::string db_;
  int domain_;
  std::string partition_;
  std::string workbench_;
  std::vector<std::string> extra_;
  std::unique_ptr<ChildProcess> process_;
};

// Clients of every service on one participant of the test process.
struct Clients {
  explicit Clients(const dds::ParticipantOptions& options, const std::string& name = "test")
      : participant(options),
        ingest(participant, dds::MakeClientId(name + "-ingest"), dds::MeasurementWriterQos()),
        solve(participant, dds::MakeClientId(name + "-solve")),
        history(participant, dds::MakeClientId(name + "-history")),
        activate(participant, dds::MakeClientId(name + "-activate")),
        rollback(participant, dds::MakeClientId(name + "-rollback")) {}
  dds::Participant participant;
  dds::ServiceClient<dds::IngestService> ingest;
  dds::ServiceClient<dds::SolveService> solve;
  dds::ServiceClient<dds::HistoryService> history;
  dds::ServiceClient<dds::ActivateService> activate;
  dds::ServiceClient<dds::RollbackService> rollback;
};

inline SessionHeader Header(const std::string& session, storage::MeasurementKind kind,
                            const std::string& device, const std::string& user = "",
                            const std::string& application = "",
                            const std::string& workbench = "bench-1") {
  SessionHeader h;
  h.session(session);
  h.kind(wire::ToWire(kind));
  h.workbench(workbench);
  h.device(device);
  h.user(user);
  h.application(application);
  h.client_id("server-test");
  h.started_us(storage::NowMicroseconds());
  return h;
}

// Samples numbered first_seq, first_seq + 1, ...; recorded_us is a function of seq, so building
// the batch again gives an identical retransmission (the server refuses a sample whose
// (session, seq) is stored with other contents, as a conflict).
inline MeasurementBatch Batch(const SessionHeader& header,
                              const std::vector<storage::Measurement>& measurements,
                              std::int64_t first_seq = 0) {
  MeasurementBatch batch;
  batch.header(header);
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    const std::int64_t seq = first_seq + static_cast<std::int64_t>(i);
    wire::AppendSample(batch, {seq, 1'765'000'000'000'000 + 1000 * seq, measurements[i]});
  }
  return batch;
}

// Pivot poses of a simulated stylus (truth in the simulation).
inline sim::PivotSimulation SimulatedPivot(unsigned seed) {
  sim::PivotSimulationOptions options;
  options.seed = seed;
  return sim::SimulatePivoting(options);
}
inline std::vector<storage::Measurement> PivotMeasurements(const sim::PivotSimulation& s) {
  std::vector<storage::Measurement> out;
  for (const auto& X : s.X_tracker_receiver) out.push_back(storage::PivotPose{io::ToPoseRecord(X)});
  return out;
}

// One eye's alignments of a simulated user (`shift_mm` moves the user's true eyes).
inline sim::ViewSimulation SimulatedEye(unsigned seed, sim::EyeSide side,
                                        const Eigen::Vector3d& shift_mm = Eigen::Vector3d::Zero()) {
  sim::ViewSimulationOptions options;
  options.seed = seed;
  options.eye = side;
  options.p_receiver_left_eye += shift_mm;
  options.p_receiver_right_eye += shift_mm;
  return sim::SimulateViewCalibration(options);
}
inline std::vector<storage::Measurement> EyeMeasurements(const sim::ViewSimulation& s,
                                                         storage::Eye eye) {
  std::vector<storage::Measurement> out;
  for (const auto& a : s.alignments) {
    storage::EyeAlignment m;
    m.eye = eye;
    m.X_frame_head = io::ToPoseRecord(a.X_world_receiver);
    m.p_marker_mm = io::ToArray3(a.p_world_marker);
    m.p_tip_mm = io::ToArray3(a.p_world_tip);
    out.push_back(m);
  }
  return out;
}

// A world frame given by its origin and axis directions in the screen frame.
inline storage::Measurement WorldMeasurement(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  storage::WorldPoints m;
  m.p_origin_mm = io::ToArray3(origin);
  m.x_axis = io::ToArray3(x);
  m.y_axis = io::ToArray3(y);
  m.axes_are_points = false;
  return m;
}

inline SolveRequest SolveOf(storage::ResultKind kind, const std::vector<std::string>& sessions,
                            const std::string& user = "", const std::string& application = "") {
  SolveRequest r;
  r.kind(wire::ToWire(kind));
  r.sessions(sessions);
  r.user(user);
  r.application(application);
  r.mode(CALIBRATION_MODE_FULL);
  r.requested_by("server-test");
  r.workbench("bench-1");
  return r;
}

}  // namespace colocate::server::testing
