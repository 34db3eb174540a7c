// Storage throughput: durable measurements per second with group commit (one transaction and
// one fsync per batch) against one transaction per sample, in the same run; and the database
// size per 10^5 samples. Real files on the disk under TMPDIR (or /tmp), WAL + synchronous=FULL.
// Run with --benchmark_repetitions=5 for medians; times are wall-clock (fsync waits are the
// cost), so every benchmark uses real time.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "storage/measurement_rows.hpp"
#include "storage/reader.hpp"
#include "storage/sqlite.hpp"
#include "storage/store.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

// A tracker rigid-link sample, the widest measurement (14 doubles).
Sample LinkSample(std::int64_t session, std::int64_t seq) {
  const double k = static_cast<double>(seq % 1000);
  return Sample{session, seq, seq, TrackerLinkSample{testing::Pose(k), testing::Pose(k + 0.5)}};
}

struct Fixture {
  testing::TempDir dir;
  Store store{dir.File("bench.db")};
  std::int64_t session = 0;
  std::int64_t next_seq = 0;

  Fixture() {
    testing::AddWorkbench(store);
    session = store.OpenSession(testing::Spec("link", MeasurementKind::kTrackerLink, "tracker-1"));
  }
  std::vector<Sample> Batch(std::int64_t size) {
    std::vector<Sample> batch;
    batch.reserve(static_cast<std::size_t>(size));
    for (std::int64_t i = 0; i < size; ++i) batch.push_back(LinkSample(session, next_seq++));
    return batch;
  }
};

// Group commit: RecordBatch of `batch` samples, returning when they are durable.
void BM_GroupCommit(benchmark::State& state) {
  Fixture f;
  const std::int64_t size = state.range(0);
  for (auto _ : state) {
    state.PauseTiming();
    const std::vector<Sample> batch = f.Batch(size);
    state.ResumeTiming();
    benchmark::DoNotOptimize(f.store.RecordBatch(batch));
  }
  state.SetItemsProcessed(state.iterations() * size);
  state.counters["batch_size"] = static_cast<double>(size);
}
BENCHMARK(BM_GroupCommit)
    ->Arg(100)
    ->Arg(1000)
    ->Arg(10000)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Reference: the same rows through a bare prepared INSERT in one transaction per batch on the
// same connection settings (no validation, no duplicate detection): the floor set by SQLite.
void BM_BareSqliteInsert(benchmark::State& state) {
  Fixture f;
  Connection db(f.store.path(), Connection::Mode::kReadWrite, 5000);
  db.Execute("PRAGMA synchronous = FULL", "bench");
  Statement insert(db, detail::TableOf(MeasurementKind::kTrackerLink).insert_sql);
  const std::int64_t size = state.range(0);
  for (auto _ : state) {
    state.PauseTiming();
    const std::vector<Sample> batch = f.Batch(size);
    state.ResumeTiming();
    Transaction transaction(db, Transaction::Kind::kImmediate);
    for (const Sample& sample : batch) {
      insert.Reset();
      detail::BindRow(insert, sample, detail::ToRow(sample.data));
      insert.Run();
    }
    transaction.Commit();
  }
  state.SetItemsProcessed(state.iterations() * size);
  state.counters["batch_size"] = static_cast<double>(size);
}
BENCHMARK(BM_BareSqliteInsert)->Arg(1000)->Arg(10000)->UseRealTime()->Unit(benchmark::kMillisecond);

// Baseline: every sample in its own durable transaction (one fsync per sample).
void BM_OneTransactionPerSample(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.store.RecordBatch(f.Batch(1)));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["batch_size"] = 1;
}
BENCHMARK(BM_OneTransactionPerSample)->UseRealTime()->Unit(benchmark::kMicrosecond);

// Size of the database file per 10^5 samples of a kind, after the WAL is checkpointed into it.
template <MeasurementKind kKind>
void BM_DatabaseSizePer100kSamples(benchmark::State& state) {
  for (auto _ : state) {
    testing::TempDir dir;
    const std::string path = dir.File("size.db");
    std::uintmax_t empty_bytes = 0;
    {
      Store store(path);
      testing::AddWorkbench(store);
      store.OpenSession(testing::Spec("s", kKind, "tracker-1"));
      store.AddUser("probe");  // settle the file before measuring the empty size
    }
    empty_bytes = std::filesystem::file_size(path);
    {
      Store store(path);
      const auto session = store.OpenSession(testing::Spec("s", kKind, "tracker-1"));
      for (std::int64_t start = 0; start < 100000; start += 5000) {
        std::vector<Sample> batch;
        for (std::int64_t seq = start; seq < start + 5000; ++seq) {
          batch.push_back(kKind == MeasurementKind::kTrackerLink
                              ? LinkSample(session, seq)
                              : testing::GridSampleFor(session, seq));
        }
        store.RecordBatch(batch);
      }
    }  // closing checkpoints the WAL into the main file
    const auto bytes = std::filesystem::file_size(path) - empty_bytes;
    state.counters["bytes_per_1e5_samples"] = static_cast<double>(bytes);
    state.counters["bytes_per_sample"] = static_cast<double>(bytes) / 1e5;
  }
}
BENCHMARK_TEMPLATE(BM_DatabaseSizePer100kSamples, MeasurementKind::kTrackerLink)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_DatabaseSizePer100kSamples, MeasurementKind::kPhantomGrid)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// One session ingested as the server does it: batches of 1000 samples, each acknowledged with
// the session's highest durable sequence number read back. kMaxSeq is the server's query (max
// by the primary key); kCount the one it used before (FindSession counts the session's rows),
// which made ingest quadratic. Time per 1000 samples stays flat for kMaxSeq as the session grows;
// the ratio of the 300k to the 100k run is ~3 when linear, ~9 when quadratic.
enum class AckQuery { kMaxSeq, kCount };
template <AckQuery kQuery>
void BM_IngestSessionWithAcks(benchmark::State& state) {
  const std::int64_t rows = state.range(0);
  for (auto _ : state) {
    testing::TempDir dir;
    const std::string path = dir.File("ingest.db");
    Store store(path);
    testing::AddWorkbench(store);
    const auto session =
        store.OpenSession(testing::Spec("s", MeasurementKind::kTrackerLink, "tracker-1"));
    Reader reader(path);
    std::int64_t acked = -1;
    for (std::int64_t start = 0; start < rows; start += 1000) {
      std::vector<Sample> batch;
      for (std::int64_t seq = start; seq < start + 1000; ++seq)
        batch.push_back(LinkSample(session, seq));
      store.RecordBatch(batch);
      acked = kQuery == AckQuery::kMaxSeq ? reader.MaxSeq("s").value_or(-1)
                                          : reader.FindSession("s")->max_seq.value_or(-1);
    }
    if (acked != rows - 1) state.SkipWithError("acknowledged the wrong sequence number");
  }
  state.counters["rows"] = static_cast<double>(rows);
  state.SetItemsProcessed(state.iterations() * rows);
}
BENCHMARK_TEMPLATE(BM_IngestSessionWithAcks, AckQuery::kMaxSeq)
    ->Arg(30000)
    ->Arg(100000)
    ->Arg(300000)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_IngestSessionWithAcks, AckQuery::kCount)
    ->Arg(30000)
    ->Arg(100000)
    ->Arg(300000)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace colocate::storage

BENCHMARK_MAIN();
