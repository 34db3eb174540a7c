// Helper process of crash_test: opens the database and its session, writes "ready\n", then
// ingests PHANToM grid samples in group-committed batches and writes "ack <seq>\n" to stdout
// after each batch is durable, until it is killed (or its parent goes away).
// usage: ingest_child DB SESSION FIRST_SEQ BATCH_SIZE
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "storage/store.hpp"
#include "tests/storage/storage_test_support.hpp"

int main(int argc, char** argv) {
  using namespace colocate::storage;
  if (argc != 5) {
    std::fprintf(stderr, "usage: ingest_child DB SESSION FIRST_SEQ BATCH_SIZE\n");
    return 2;
  }
  try {
    const std::int64_t first = std::atoll(argv[3]);
    const std::int64_t batch_size = std::atoll(argv[4]);
    const pid_t parent = ::getppid();
    Store store(argv[1]);
    testing::AddWorkbench(store);
    const auto session = store.OpenSession(testing::Spec(argv[2], MeasurementKind::kPhantomGrid));
    if (::write(STDOUT_FILENO, "ready\n", 6) != 6) return 4;
    for (std::int64_t seq = first; ::getppid() == parent; seq += batch_size) {
      std::vector<Sample> batch;
      for (std::int64_t k = 0; k < batch_size; ++k) {
        batch.push_back(testing::GridSampleFor(session, seq + k));
      }
      const BatchReport report = store.RecordBatch(batch);
      if (report.conflicts != 0) {
        std::fprintf(stderr, "ingest_child: %s\n", report.outcomes[0].message.c_str());
        return 3;
      }
      // Acknowledge only now: RecordBatch returned, so the batch is committed and synced.
      const std::string line = "ack " + std::to_string(seq + batch_size - 1) + "\n";
      if (::write(STDOUT_FILENO, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
        return 4;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ingest_child: %s\n", e.what());
    return 1;
  }
  return 0;
}
