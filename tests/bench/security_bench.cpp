// The cost of DDS-Security, measured in one run: the same colocate-server child process and
// client participants on loopback, once without security and once with the identities
// deploy/pki.sh makes (server: PKI/server, clients: PKI/recorder; discovery and liveliness
// encrypted, requests and replies encrypted, state signed). Reported for each, and their ratio:
//   - solve request round trip (a pivot solve of 24 poses), median and p99,
//   - durable ingest rate (Recorder, 20,000 pivot poses in 1000-sample batches, acknowledged
//     once durable in SQLite), median of 5 repetitions,
// with both servers running at once and the measurements alternating between them.
//   - the time from a new client participant to its first answered request (discovery plus,
//     with security, the authentication handshake).
//   build/tests/bench/security_bench [--rounds N]
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "clients/cli/child_process.hpp"
#include "clients/lib/recorder.hpp"
#include "clients/lib/solve_client.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"

namespace colocate::bench {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

double Us(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

struct Figures {
  double solve_median_us = 0, solve_p99_us = 0;
  double ingest_samples_per_s = 0;
  double first_answer_ms = 0;
  bool ok = false;
};

client::ConnectionOptions Connect(int domain, const std::string& partition,
                                  const std::string& identity) {
  client::ConnectionOptions o;
  o.domain_id = domain;
  o.partition = partition;
  o.use_environment_profiles = false;
  o.name = "security_bench";
  o.security_identity_dir = identity;
  return o;
}

std::vector<wire::WireSample> PivotSamples() {
  std::vector<wire::WireSample> samples;
  for (const auto& X : sim::SimulatePivoting(sim::PivotSimulationOptions{}).X_tracker_receiver) {
    const Eigen::Quaterniond q(X.linear());
    samples.push_back(
        {static_cast<std::int64_t>(samples.size()), 0,
         storage::PivotPose{{{X.translation().x(), X.translation().y(), X.translation().z()},
                             {q.w(), q.x(), q.y(), q.z()}}}});
  }
  return samples;
}

// One server (secured when `pki` is not empty) on a fresh file, a client connection to it with
// a pivot session stored; the figures are filled in by Run, interleaved with the other mode's.
struct Mode {
  Mode(const std::filesystem::path& dir, const std::string& pki, int domain)
      : secured(!pki.empty()),
        partition("security-bench-" + std::to_string(::getpid())),
        server(ServerArgv(dir, pki, domain, partition),
               (dir / (secured ? "secured.log" : "plain.log")).string()) {
    std::string line;
    if (!server.ReadLine(&line, 60s)) {
      std::cerr << "colocate-server did not start (see " << dir << ")\n";
      return;
    }
    // From a new participant to its first acknowledged batch: discovery (and authentication).
    const auto start = Clock::now();
    connection = std::make_unique<client::Connection>(
        Connect(domain, partition, secured ? pki + "/recorder" : std::string()));
    client::Recorder recorder(*connection);
    client::RecordSession session{"bench-pivot",    storage::MeasurementKind::kPivot,
                                  "bench-1",        "tracker",
                                  "alice",          "",
                                  "security_bench", 0};
    if (!recorder.Record(session, PivotSamples()).complete()) {
      std::cerr << "seeding failed\n";
      return;
    }
    figures.first_answer_ms = Us(Clock::now() - start) / 1000;
    solver = std::make_unique<client::SolveClient>(*connection);
    spec.kind = storage::ResultKind::kPivot;
    spec.sessions = {"bench-pivot"};
    spec.user = "alice";
    figures.ok = solver->Solve(spec, 60s).ok();  // warm-up
  }
  ~Mode() {
    solver.reset();
    connection.reset();
    server.Stop(SIGTERM, 30s);
  }
  static std::vector<std::string> ServerArgv(const std::filesystem::path& dir,
                                             const std::string& pki, int domain,
                                             const std::string& partition) {
    std::vector<std::string> argv = {COLOCATE_SERVER_BUILD_PATH,
                                     "--db",
                                     (dir / (pki.empty() ? "plain.db" : "secured.db")).string(),
                                     "--domain",
                                     std::to_string(domain),
                                     "--partition",
                                     partition};
    if (!pki.empty()) argv.insert(argv.end(), {"--security", pki + "/server"});
    return argv;
  }
  // One timed solve; false when it failed.
  bool TimeSolve() {
    const auto t0 = Clock::now();
    if (!solver->Solve(spec, 60s).ok()) return false;
    solves.push_back(Us(Clock::now() - t0));
    return true;
  }
  // One timed ingest of 20,000 pivot poses in 1000-sample batches; false when incomplete.
  bool TimeIngest(int repetition) {
    const int total = 20'000;
    std::vector<wire::WireSample> samples;
    for (int i = 0; i < total; ++i) {
      storage::PivotPose p;
      p.X_transmitter_receiver.p_mm = {0.01 * i + repetition, 1.0, 2.0};
      samples.push_back({i, 0, p});
    }
    client::RecorderOptions options;
    options.batch_size = 1000;
    client::Recorder ingest(*connection, options);
    client::RecordSession s{"bench-ingest-" + std::to_string(repetition),
                            storage::MeasurementKind::kPivot,
                            "bench-1",
                            "tracker",
                            "",
                            "",
                            "security_bench",
                            0};
    const auto t0 = Clock::now();
    const client::RecordReport report = ingest.Record(s, samples);
    if (!report.complete()) return false;
    rates.push_back(report.durable / (Us(Clock::now() - t0) * 1e-6));
    return true;
  }

  bool secured;
  std::string partition;
  cli::ChildProcess server;
  std::unique_ptr<client::Connection> connection;
  std::unique_ptr<client::SolveClient> solver;
  client::SolveSpec spec;
  std::vector<double> solves, rates;
  Figures figures;
};

int Run(int rounds) {
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() { std::filesystem::remove_all(dir); }
  };
  const auto dir = std::filesystem::temp_directory_path() /
                   ("colocate-security-bench-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Cleanup cleanup{dir};  // after the servers (declared below) are stopped
  const std::string pki = (dir / "pki").string();
  if (std::system(("'" COLOCATE_PKI_SCRIPT "' '" + pki + "' > /dev/null").c_str()) != 0) {
    std::cerr << "pki.sh failed\n";
    return 1;
  }
  const int domain = 150 + static_cast<int>(::getpid() % 80);
  std::printf("security_bench: domains %d and %d, %d solves per mode, alternating, loopback UDP\n",
              domain, domain + 1, rounds);
  // Both servers run at once and the measurements alternate between them, so that the load of
  // this shared machine weighs on both alike.
  Mode plain_mode(dir, "", domain);
  Mode secured_mode(dir, pki, domain + 1);
  if (!plain_mode.figures.ok || !secured_mode.figures.ok) return 1;
  for (int k = 0; k < rounds; ++k) {
    if (!plain_mode.TimeSolve() || !secured_mode.TimeSolve()) {
      std::cerr << "a solve failed\n";
      return 1;
    }
  }
  for (int repetition = 0; repetition < 5; ++repetition) {
    if (!plain_mode.TimeIngest(repetition) || !secured_mode.TimeIngest(repetition)) {
      std::cerr << "an ingest was incomplete\n";
      return 1;
    }
  }
  for (Mode* m : {&plain_mode, &secured_mode}) {
    m->figures.solve_median_us = Quantile(m->solves, 0.5);
    m->figures.solve_p99_us = Quantile(m->solves, 0.99);
    m->figures.ingest_samples_per_s = Quantile(m->rates, 0.5);
  }
  const Figures& plain = plain_mode.figures;
  const Figures& secured = secured_mode.figures;
  const auto row = [](const char* what, double a, double b, const char* unit) {
    std::printf("  %-44s %11.0f %11.0f %s   ratio %.2f\n", what, a, b, unit, a > 0 ? b / a : 0.0);
  };
  std::printf("\n  %-44s %11s %11s\n", "", "plain", "secured");
  row("solve round trip, median", plain.solve_median_us, secured.solve_median_us, "us");
  row("solve round trip, p99", plain.solve_p99_us, secured.solve_p99_us, "us");
  row("durable ingest (1000/batch), median of 5", plain.ingest_samples_per_s,
      secured.ingest_samples_per_s, "samples/s");
  row("new participant to first ack", plain.first_answer_ms, secured.first_answer_ms, "ms");
  return 0;
}

}  // namespace
}  // namespace colocate::bench

int main(int argc, char** argv) {
  int rounds = 100;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--rounds") rounds = std::max(5, std::stoi(argv[i + 1]));
  }
  return colocate::bench::Run(rounds);
}
