// Recorder against a real Ingest service endpoint in this process (dds::ServiceServer, real
// wire::DecodeBatch checks): every sample acknowledged durable, lost acknowledgements and a
// server restart in the middle resent without storing anything twice, rejections reported with
// the server's reason, resume by an empty batch, and the no-server error.
#include "clients/lib/recorder.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <future>
#include <limits>
#include <thread>

#include "tests/clients/lib/service_test_support.hpp"

namespace colocate::client {
namespace {

using namespace std::chrono_literals;
using testing::IngestInto;
using testing::IngestStore;
using testing::TestConnectionOptions;
using IngestServer = testing::TestService<dds::IngestService>;

std::vector<wire::WireSample> PivotSamples(std::size_t count) {
  std::vector<wire::WireSample> samples;
  for (std::size_t i = 0; i < count; ++i) {
    storage::PivotPose pose;
    pose.X_transmitter_receiver.p_mm = {static_cast<double>(i), 2.0, 3.0};
    samples.push_back(
        {static_cast<std::int64_t>(i), 1'000'000 + static_cast<std::int64_t>(i), pose});
  }
  return samples;
}

RecordSession PivotSession(const std::string& name) {
  RecordSession session;
  session.session = name;
  session.kind = storage::MeasurementKind::kPivot;
  session.device = "tracker";
  return session;
}

std::unique_ptr<IngestServer> StartIngest(
    int domain, IngestStore& store, std::function<bool()> answer = [] { return true; }) {
  return std::make_unique<IngestServer>(
      domain,
      [&store, answer](const MeasurementBatch& batch) -> std::optional<IngestAck> {
        IngestAck ack = IngestInto(store, batch);  // durable first, as the real server
        if (!answer()) return std::nullopt;
        return ack;
      },
      dds::MeasurementReaderQos());
}

TEST(RecorderTest, EverySampleIsAcknowledgedDurableOnce) {
  const int domain = dds::testing::TestDomainId();
  IngestStore store;
  auto server = StartIngest(domain, store);
  Connection connection(TestConnectionOptions(domain));
  Recorder recorder(connection);
  const auto samples = PivotSamples(1234);
  const RecordReport report = recorder.Record(PivotSession("pivot-1"), samples);
  EXPECT_TRUE(report.complete()) << report.ToString();
  EXPECT_EQ(report.samples, 1234u);
  EXPECT_EQ(report.durable, 1234u);
  EXPECT_EQ(report.stored, 1234u);
  EXPECT_EQ(report.duplicates, 0u);
  EXPECT_EQ(report.batches_sent, 3u);  // 500 + 500 + 234
  EXPECT_EQ(report.max_durable_seq, 1233);
  EXPECT_EQ(store.Count(), 1234u);
  // What arrived is what was sent.
  std::lock_guard<std::mutex> lock(store.mutex);
  const auto& s = store.samples.at({"pivot-1", 777});
  EXPECT_EQ(s.recorded_us, 1'000'777);
  EXPECT_EQ(std::get<storage::PivotPose>(s.data).X_transmitter_receiver.p_mm[0], 777.0);
}

TEST(RecorderTest, LostAcknowledgementsAreResentAndStoredOnce) {
  const int domain = dds::testing::TestDomainId();
  IngestStore store;
  std::atomic<int> batches{0};
  // The second batch is stored but its ack is lost, and so is the ack of its first resend.
  auto server = StartIngest(domain, store, [&] {
    const int n = ++batches;
    return n != 2 && n != 3;
  });
  Connection connection(TestConnectionOptions(domain));
  RecorderOptions options;
  options.batch_size = 100;
  options.ack_timeout = 300ms;
  Recorder recorder(connection, options);
  const RecordReport report = recorder.Record(PivotSession("pivot-2"), PivotSamples(450));
  EXPECT_TRUE(report.complete()) << report.ToString();
  EXPECT_EQ(report.durable, 450u);
  EXPECT_EQ(report.resends, 2u);
  EXPECT_EQ(report.duplicates, 100u);  // the acknowledged resend found the batch stored
  EXPECT_EQ(store.Count(), 450u);
  EXPECT_EQ(store.store_attempts, 650u);  // seqs 100..199 arrived three times, stored once
}

TEST(RecorderTest, AServerRestartInTheMiddleLosesNothing) {
  const int domain = dds::testing::TestDomainId();
  IngestStore store;
  std::atomic<int> batches{0};
  // The first server acknowledges one batch, stores the next without answering (it "dies"
  // between the commit and the ack), then is gone; a new server takes over the same store.
  auto first = StartIngest(domain, store, [&] { return ++batches == 1; });
  Connection connection(TestConnectionOptions(domain));
  RecorderOptions options;
  options.batch_size = 200;
  options.ack_timeout = 400ms;
  options.server_timeout = 20s;
  Recorder recorder(connection, options);
  auto recording = std::async(std::launch::async, [&] {
    return recorder.Record(PivotSession("pivot-3"), PivotSamples(1000));
  });
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (batches.load() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GE(batches.load(), 2);
  first.reset();
  std::this_thread::sleep_for(500ms);
  auto second = StartIngest(domain, store);
  const RecordReport report = recording.get();
  EXPECT_TRUE(report.complete()) << report.ToString();
  EXPECT_EQ(report.durable, 1000u);
  EXPECT_GE(report.resends, 1u);
  EXPECT_EQ(store.Count(), 1000u);
}

TEST(RecorderTest, RejectedSamplesAreReportedWithTheServersReason) {
  const int domain = dds::testing::TestDomainId();
  IngestStore store;
  auto server = StartIngest(domain, store);
  Connection connection(TestConnectionOptions(domain));
  Recorder recorder(connection);
  auto samples = PivotSamples(20);
  std::get<storage::PivotPose>(samples[7].data).X_transmitter_receiver.p_mm[1] =
      std::numeric_limits<double>::quiet_NaN();
  const RecordReport report = recorder.Record(PivotSession("pivot-4"), samples);
  EXPECT_FALSE(report.complete());
  EXPECT_TRUE(report.error.empty()) << report.error;
  EXPECT_EQ(report.durable, 19u);
  ASSERT_EQ(report.rejected.size(), 1u);
  EXPECT_EQ(report.rejected[0].seq, 7);
  EXPECT_EQ(report.rejected[0].status, STATUS_INVALID_ARGUMENT);
  EXPECT_NE(report.rejected[0].message.find("p_mm"), std::string::npos)
      << report.rejected[0].message;
  EXPECT_EQ(store.Count(), 19u);
}

TEST(RecorderTest, AnEmptyBatchReportsWhereASessionStandsForResuming) {
  const int domain = dds::testing::TestDomainId();
  IngestStore store;
  auto server = StartIngest(domain, store);
  Connection connection(TestConnectionOptions(domain));
  Recorder recorder(connection);
  EXPECT_EQ(recorder.MaxDurableSeq(PivotSession("pivot-5")), -1);
  ASSERT_TRUE(recorder.Record(PivotSession("pivot-5"), PivotSamples(100)).complete());
  EXPECT_EQ(recorder.MaxDurableSeq(PivotSession("pivot-5")), 99);
  // Recording the same samples again is a resume: everything is a duplicate.
  const RecordReport again = recorder.Record(PivotSession("pivot-5"), PivotSamples(150));
  EXPECT_TRUE(again.complete()) << again.ToString();
  EXPECT_EQ(again.duplicates, 100u);
  EXPECT_EQ(again.stored, 50u);
  EXPECT_EQ(store.Count(), 150u);
}

TEST(RecorderTest, ABatchRefusedAsAWholeStopsTheRecordingWithTheMessage) {
  const int domain = dds::testing::TestDomainId();
  IngestStore store;
  auto server = StartIngest(domain, store);
  Connection connection(TestConnectionOptions(domain));
  Recorder recorder(connection);
  RecordSession elsewhere = PivotSession("pivot-6");
  elsewhere.workbench = "bench-9";
  const RecordReport report = recorder.Record(elsewhere, PivotSamples(10));
  EXPECT_FALSE(report.complete());
  EXPECT_EQ(report.durable, 0u);
  EXPECT_EQ(report.unacknowledged, 10u);
  EXPECT_NE(report.error.find("invalid-argument"), std::string::npos) << report.error;
  EXPECT_NE(report.error.find("header.workbench"), std::string::npos) << report.error;
  EXPECT_EQ(report.batches_sent, 1u);  // not resent: the refusal is final
}

TEST(RecorderTest, LocalContractViolationsAreRefusedBeforeSending) {
  const int domain = dds::testing::TestDomainId();
  IngestStore store;
  auto server = StartIngest(domain, store);
  Connection connection(TestConnectionOptions(domain));
  Recorder recorder(connection);
  RecordSession session = PivotSession("pivot-6");
  session.client = std::string(65, 'c');  // refused locally: names are 1..64 characters
  EXPECT_THROW(recorder.Record(session, PivotSamples(3)), wire::WireError);
  auto samples = PivotSamples(3);
  EXPECT_THROW(recorder.Record(PivotSession("pivot-6"), {samples[0], samples[0]}),
               std::invalid_argument);  // seq 0 twice
  EXPECT_EQ(store.Count(), 0u);
}

TEST(RecorderTest, AServerThatKeepsFailingIsRetriedThenReportedWithItsMessage) {
  const int domain = dds::testing::TestDomainId();
  IngestServer server(
      domain,
      [](const MeasurementBatch& batch) -> std::optional<IngestAck> {
        IngestAck ack;
        ack.session(batch.header().session());
        ack.status(STATUS_INTERNAL_ERROR);
        ack.message("storage: disk full");
        return ack;
      },
      dds::MeasurementReaderQos());
  Connection connection(TestConnectionOptions(domain));
  RecorderOptions options;
  options.server_timeout = 1500ms;
  options.retry_delay = 50ms;
  Recorder recorder(connection, options);
  const RecordReport report = recorder.Record(PivotSession("pivot-8"), PivotSamples(5));
  EXPECT_FALSE(report.complete());
  EXPECT_EQ(report.durable, 0u);
  EXPECT_EQ(report.unacknowledged, 5u);
  EXPECT_GE(report.resends, 2u);
  EXPECT_NE(report.error.find("internal-error (storage: disk full)"), std::string::npos)
      << report.error;
}

TEST(RecorderTest, NoServerIsAClearError) {
  const int domain = dds::testing::TestDomainId();
  Connection connection(TestConnectionOptions(domain));
  RecorderOptions options;
  options.server_timeout = 300ms;
  Recorder recorder(connection, options);
  try {
    recorder.Record(PivotSession("pivot-7"), PivotSamples(5));
    FAIL() << "expected NoServerError";
  } catch (const NoServerError& e) {
    EXPECT_EQ(std::string(e.what()),
              "no Colocate server answered on domain " + std::to_string(domain) + " within 0.3 s");
  }
}

TEST(RecorderTest, OptionsAreChecked) {
  Connection connection(TestConnectionOptions(dds::testing::TestDomainId()));
  RecorderOptions options;
  options.batch_size = 1001;
  EXPECT_THROW(Recorder(connection, options), std::invalid_argument);
  options.batch_size = 0;
  EXPECT_THROW(Recorder(connection, options), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::client
