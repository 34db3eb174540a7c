// Requests are bounded by bytes before they are deserialised: a sample above its service's bound
// becomes an empty request the server drops unread (a crafted length field cannot make it
// allocate gigabytes), while the largest legitimate request fits with room to spare.
#include <fastdds/rtps/common/SerializedPayload.h>

#include "idl/dds/topics.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate::server::testing {
namespace {

template <class PubSub>
std::uint32_t SerializedBytes(const typename PubSub::type& sample) {
  PubSub type;
  return type.getSerializedSizeProvider(const_cast<typename PubSub::type*>(&sample))();
}

// 1,000 samples of the widest kind: raw tracker-link samples with joint readings.
MeasurementBatch FullBatch() {
  std::vector<storage::Measurement> samples;
  for (int i = 0; i < 1000; ++i) {
    storage::TrackerLinkSample s;
    s.X_phantom_stylus = {{1.0 + i, 2.0, 3.0}, {1.0, 0.0, 0.0, 0.0}};
    s.X_transmitter_receiver = {{4.0, 5.0 + i, 6.0}, {1.0, 0.0, 0.0, 0.0}};
    s.has_joints = true;
    s.psi_rad = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
    samples.push_back(s);
  }
  SessionHeader header = Header(std::string(64, 's'), storage::MeasurementKind::kTrackerLink,
                                std::string(64, 'd'), std::string(64, 'u'), std::string(64, 'a'));
  MeasurementBatch batch = Batch(header, samples);
  batch.client_id(std::string(64, 'c'));
  return batch;
}

TEST(MessageBoundsTest, TheLargestLegitimateBatchFitsItsBoundWithRoomToSpare) {
  const std::uint32_t bytes = SerializedBytes<MeasurementBatchPubSubType>(FullBatch());
  EXPECT_LT(bytes * 2, dds::kMaxBatchBytes) << bytes << " bytes";
}

TEST(MessageBoundsTest, AnOversizedPayloadDeserialisesToAnEmptyRequest) {
  using Bounded = dds::IngestService::RequestType;
  MeasurementBatch big = FullBatch();
  big.header().session(std::string(dds::kMaxBatchBytes, 'x'));
  Bounded type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&big)());
  ASSERT_TRUE(type.serialize(&big, &payload));
  ASSERT_GT(payload.length, dds::kMaxBatchBytes);
  MeasurementBatch out = FullBatch();
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_TRUE(out.client_id().empty());
  EXPECT_EQ(wire::SampleCount(out), 0u);
  // Within the bound it is the generated deserialiser, unchanged.
  const MeasurementBatch full = FullBatch();
  eprosima::fastrtps::rtps::SerializedPayload_t fits(
      type.getSerializedSizeProvider(const_cast<MeasurementBatch*>(&full))());
  ASSERT_TRUE(type.serialize(const_cast<MeasurementBatch*>(&full), &fits));
  MeasurementBatch back;
  ASSERT_TRUE(type.deserialize(&fits, &back));
  EXPECT_EQ(wire::SampleCount(back), 1000u);
  EXPECT_EQ(back.client_id(), full.client_id());
}

// Over DDS: the oversized batch is dropped unread, the server stays up and serves the next one.
TEST(MessageBoundsTest, TheServerDropsAnOversizedBatchAndServesOn) {
  const auto dir = TestDir();
  const int domain = dds::testing::TestDomainId();
  ServerProcess server((dir / "colocate.db").string(), domain, dds::testing::TestPartition());
  server.Start();
  Clients c(dds::testing::TestParticipantOptions(domain, "bounds"));
  ASSERT_TRUE(c.ingest.WaitForServer(20s));
  MeasurementBatch big = Batch(Header("big", storage::MeasurementKind::kPivot, "tracker"),
                               PivotMeasurements(SimulatedPivot(6)));
  big.header().user(std::string(dds::kMaxBatchBytes + dds::kMaxBatchBytes / 4, 'u'));
  const auto id = c.ingest.Send(big);
  EXPECT_FALSE(c.ingest.Wait(id, 3s).has_value()) << "an oversized batch was answered";
  const auto ack = c.ingest.Call(Batch(Header("fine", storage::MeasurementKind::kPivot, "tracker"),
                                       PivotMeasurements(SimulatedPivot(7))),
                                 20s);
  ASSERT_TRUE(ack.has_value()) << "the server stopped serving";
  EXPECT_EQ(ack->status(), STATUS_OK) << ack->message();
  EXPECT_TRUE(server.Running());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace colocate::server::testing
