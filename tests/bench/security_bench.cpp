// The cost of DDS-Security, measured in one run: the same colocate-server child process and
// client participants on loopback, once without security and once with the identities
// deploy/pki.sh makes (server: PKI/server, clients: PKI/recorder; discovery and liveliness
// encrypted, requests and replies encrypted, state signed). Reported for each, and their ratio:
//   - solve request round trip (a pivot solve of 24 poses), median and p99,
//   - durable ingest rate (Recorder, 20,000 pivot poses in 1000-sample batches, acknowledged
//     once durable in SQLite), median of the repetitions,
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

// One server (secured when `pki` is not empty) on a fresh file; the figures of its clients.
Figures Measure(const std::filesystem::path& dir, const std::string& pki, int domain, int rounds) {
  Figures f;
  const std::string partition = "security-bench-" + std::to_string(::getpid());
  const std::string db =
      (dir / ((pki.empty() ? "plain" : "secured") + std::string(".db"))).string();
  std::vector<std::string> argv = {COLOCATE_SERVER_BUILD_PATH, "--db",        db,       "--domain",
                                   std::to_string(domain),     "--partition", partition};
  if (!pki.empty()) argv.insert(argv.end(), {"--security", pki + "/server"});
  cli::ChildProcess server(argv, (dir / "server.log").string());
  std::string line;
  if (!server.ReadLine(&line, 60s)) {
    std::cerr << "colocate-server did not start (see " << (dir / "server.log") << ")\n";
    return f;
  }
  const std::string identity = pki.empty() ? std::string() : pki + "/recorder";
  {
    // From a new participant to its first answered request: discovery (and authentication).
    const auto start = Clock::now();
    client::Connection connection(Connect(domain, partition, identity));
    client::Recorder recorder(connection);
    client::RecordSession session{"bench-pivot",    storage::MeasurementKind::kPivot,
                                  "bench-1",        "tracker",
                                  "alice",          "",
                                  "security_bench", 0};
    if (!recorder.Record(session, PivotSamples()).complete()) {
      std::cerr << "seeding failed\n";
      return f;
    }
    f.first_answer_ms = Us(Clock::now() - start) / 1000;
    client::SolveClient solver(connection);
    client::SolveSpec spec;
    spec.kind = storage::ResultKind::kPivot;
    spec.sessions = {"bench-pivot"};
    spec.user = "alice";
    solver.Solve(spec, 60s);  // warm-up
    std::vector<double> solves;
    for (int k = 0; k < rounds; ++k) {
      const auto t0 = Clock::now();
      if (!solver.Solve(spec, 60s).ok()) {
        std::cerr << "a solve failed\n";
        return f;
      }
      solves.push_back(Us(Clock::now() - t0));
    }
    f.solve_median_us = Quantile(solves, 0.5);
    f.solve_p99_us = Quantile(solves, 0.99);

    const int total = 20'000;
    std::vector<double> rates;
    for (int repetition = 0; repetition < 3; ++repetition) {
      std::vector<wire::WireSample> samples;
      for (int i = 0; i < total; ++i) {
        storage::PivotPose p;
        p.X_transmitter_receiver.p_mm = {0.01 * i + repetition, 1.0, 2.0};
        samples.push_back({i, 0, p});
      }
      client::RecorderOptions options;
      options.batch_size = 1000;
      client::Recorder ingest(connection, options);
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
      if (!report.complete()) {
        std::cerr << "ingest incomplete\n";
        return f;
      }
      rates.push_back(report.durable / (Us(Clock::now() - t0) * 1e-6));
    }
    f.ingest_samples_per_s = Quantile(rates, 0.5);
  }
  server.Stop(SIGTERM, 30s);
  f.ok = true;
  return f;
}

int Run(int rounds) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("colocate-security-bench-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string pki = (dir / "pki").string();
  if (std::system(("'" COLOCATE_PKI_SCRIPT "' '" + pki + "' > /dev/null").c_str()) != 0) {
    std::cerr << "pki.sh failed\n";
    return 1;
  }
  const int domain = 150 + static_cast<int>(::getpid() % 80);
  std::printf("security_bench: domain %d, %d solves per mode, loopback UDP\n", domain, rounds);
  const Figures plain = Measure(dir, "", domain, rounds);
  const Figures secured = Measure(dir, pki, domain, rounds);
  if (!plain.ok || !secured.ok) return 1;
  const auto row = [](const char* what, double a, double b, const char* unit) {
    std::printf("  %-44s %11.0f %11.0f %s   ratio %.2f\n", what, a, b, unit, a > 0 ? b / a : 0.0);
  };
  std::printf("\n  %-44s %11s %11s\n", "", "plain", "secured");
  row("solve round trip, median", plain.solve_median_us, secured.solve_median_us, "us");
  row("solve round trip, p99", plain.solve_p99_us, secured.solve_p99_us, "us");
  row("durable ingest (1000/batch), median of 3", plain.ingest_samples_per_s,
      secured.ingest_samples_per_s, "samples/s");
  row("new participant to first ack", plain.first_answer_ms, secured.first_answer_ms, "ms");
  std::filesystem::remove_all(dir);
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
