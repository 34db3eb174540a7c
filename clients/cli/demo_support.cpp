// Recording and storing for the stages of `colocate demo`.
#include <cstdio>
#include <iostream>

#include "clients/cli/demo_stages.hpp"

namespace colocate::cli {

void RegisterDemoWorkbench(DemoContext& context) {
  context.store.AddWorkbench(context.workbench);
  context.store.AddDevice(context.workbench, storage::DeviceKind::kPhantom, kDemoPhantom);
  context.store.AddDevice(context.workbench, storage::DeviceKind::kTracker, kDemoTracker);
  context.store.AddDevice(context.workbench, storage::DeviceKind::kScreen, kDemoScreen);
}

std::size_t RecordDemoSession(DemoContext& context, const std::string& name,
                              storage::MeasurementKind kind, const std::string& device,
                              const std::optional<std::string>& user,
                              const std::optional<std::string>& application,
                              const std::vector<storage::Measurement>& measurements) {
  storage::SessionSpec spec;
  spec.name = name;
  spec.kind = kind;
  spec.workbench = context.workbench;
  spec.device = device;
  spec.user = user;
  spec.application = application;
  spec.client = "colocate-demo";
  spec.started_us = storage::NowMicroseconds();
  const std::int64_t id = context.store.OpenSession(spec);
  std::vector<storage::Sample> batch;
  batch.reserve(measurements.size());
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    batch.push_back({id, static_cast<std::int64_t>(i), spec.started_us, measurements[i]});
  }
  const storage::BatchReport report = context.store.RecordBatch(batch);
  context.store.EndSession(id, storage::NowMicroseconds());
  return report.stored + report.duplicates;
}

std::int64_t StoreDemoResult(DemoContext& context, const DemoResult& result) {
  auto to_storage = [](const io::Json& json) { return storage::Json::parse(json.dump()); };
  storage::ResultRecord record;
  record.slot = result.slot;
  record.estimate = to_storage(result.estimate);
  record.uncertainty = to_storage(result.uncertainty);
  record.metrics = to_storage(result.metrics);
  record.rms_mm = result.rms_mm;
  record.sample_count = result.sample_count;
  record.source_sessions = result.sessions;
  record.requested_by = "colocate-demo";
  record.created_us = storage::NowMicroseconds();
  record.status =
      result.active ? storage::ResultStatus::kActive : storage::ResultStatus::kCandidate;
  record.status_reason = result.reason;
  return context.store.StoreResult(record, "colocate-demo");
}

void PrintBeforeAfter(const std::string& label, double before_mm, double after_mm) {
  char line[200];
  std::snprintf(line, sizeof line, "  %-44s before %6.2f mm -> after %5.2f mm\n", label.c_str(),
                before_mm, after_mm);
  std::cout << line;
}

}  // namespace colocate::cli
