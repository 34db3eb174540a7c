// Recording and solving over DDS for the stages of `colocate demo`.
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "clients/cli/demo_stages.hpp"
#include "clients/cli/record_samples.hpp"
#include "idl/wire/wire.hpp"
#include "storage/names.hpp"

namespace colocate::cli {

std::size_t RecordDemoFile(DemoContext& context, const std::string& name,
                           storage::MeasurementKind kind, const std::string& device,
                           const std::string& user, const std::string& file,
                           const RecordInput& input, const std::string& application) {
  std::vector<storage::Measurement> measurements;
  for (auto& s : ReadRecordSamples(kind, (context.files_dir / file).string(), input)) {
    measurements.push_back(std::move(s.data));
  }
  return RecordDemoSession(context, name, kind, device, user, application, measurements);
}

std::size_t RecordDemoSession(DemoContext& context, const std::string& name,
                              storage::MeasurementKind kind, const std::string& device,
                              const std::string& user, const std::string& application,
                              const std::vector<storage::Measurement>& measurements) {
  client::RecordSession session;
  session.session = name;
  session.kind = kind;
  session.workbench = context.workbench;
  session.device = device;
  session.user = user;
  session.application = application;
  session.client = "colocate-demo";
  std::vector<wire::WireSample> samples;
  samples.reserve(measurements.size());
  const std::int64_t now_us =
      static_cast<std::int64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count());
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    samples.push_back({static_cast<std::int64_t>(i), now_us, measurements[i]});
  }
  const client::RecordReport report = context.recorder.Record(session, samples);
  if (!report.complete()) {
    throw std::runtime_error("recording '" + name + "' incomplete: " + report.ToString());
  }
  std::cout << "  recorded '" << name << "': " << report.durable << " " << storage::ToString(kind)
            << " samples acknowledged durable (" << report.batches_sent << " batches)\n";
  return report.durable;
}

client::SolveOutcome SolveDemo(DemoContext& context, const client::SolveSpec& spec,
                               const std::string& what) {
  client::SolveSpec filled = spec;
  filled.workbench = context.workbench;
  filled.requested_by = "colocate-demo";
  const client::SolveOutcome outcome = context.solver.Solve(filled, kDemoTimeout);
  if (!outcome.ok()) {
    throw std::runtime_error("the server refused to solve " + what + ": " + outcome.message);
  }
  // A candidate's reasons can run to several hundred characters: no fixed-size buffer.
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.2f s",
                static_cast<double>(outcome.solve_duration_us) * 1e-6);
  std::cout << "  solved " << what << " on the server: result " << outcome.result_id << " "
            << (outcome.lifecycle == LIFECYCLE_ACTIVE ? "active" : "kept as a candidate")
            << (outcome.lifecycle_reason.empty() ? "" : ": ") << outcome.lifecycle_reason << " ("
            << seconds << ")\n";
  for (const auto& warning : outcome.warnings) std::cout << "    warning: " << warning << "\n";
  return outcome;
}

std::optional<double> Metric(const client::SolveOutcome& outcome, const std::string& name) {
  for (const auto& [metric, value] : outcome.metrics) {
    if (metric == name) return value;
  }
  return std::nullopt;
}

void PrintBeforeAfter(DemoContext& context, const std::string& label, double before_mm,
                      double after_mm) {
  char line[200];
  std::snprintf(line, sizeof line, "  %-48s before %6.2f mm -> after %5.2f mm\n", label.c_str(),
                before_mm, after_mm);
  std::cout << line;
  if (context.summary) {
    context.summary->stages.push_back(
        {{"figure", label}, {"before_mm", before_mm}, {"after_mm", after_mm}});
  }
}

}  // namespace colocate::cli
