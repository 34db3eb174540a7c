// BoundedPubSubType: what a request reader does with bytes from outside before any listener
// sees them (issue 13: one crafted sample used to kill the server). StableKeyPubSubType: a
// key's instance handle depends on the key alone.
#include "idl/dds/topics.hpp"

#include <gtest/gtest.h>

#include "idl/dds/type_support.hpp"

#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace colocate::dds {
namespace {

using History = HistoryService::RequestType;  // BoundedPubSubType<HistoryRequestPubSubType, ..>

eprosima::fastrtps::rtps::SerializedPayload_t Serialized(const HistoryRequest& request) {
  History type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  HistoryRequest copy = request;
  EXPECT_TRUE(type.serialize(&copy, &payload));
  return payload;
}

HistoryRequest Request() {
  HistoryRequest r;
  r.request_id(7);
  r.client_id("client-a");
  r.user("alice");
  r.has_kind(true);
  r.limit(10);
  r.server_workbench("bench-1");
  return r;
}

TEST(BoundedPubSubTypeTest, AWellFormedRequestReadsBack) {
  auto payload = Serialized(Request());
  History type;
  HistoryRequest out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_EQ(out, Request());
}

TEST(BoundedPubSubTypeTest, AnOversizedPayloadIsADefaultSampleEveryServerRefuses) {
  auto payload = Serialized(Request());
  payload.length = HistoryService::RequestType::kMaxSerializedBytes + 1;  // as if that long
  History type;
  HistoryRequest out = Request();
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_TRUE(out.client_id().empty()) << "an oversized payload was deserialised";
}

TEST(BoundedPubSubTypeTest, AMalformedPayloadIsDroppedWithoutAnException) {
  // Find has_kind's byte: the only byte that differs between has_kind true and false.
  HistoryRequest without = Request();
  without.has_kind(false);
  auto with_kind = Serialized(Request()), without_kind = Serialized(without);
  ASSERT_EQ(with_kind.length, without_kind.length);
  int at = -1;
  for (std::uint32_t i = 0; i < with_kind.length; ++i) {
    if (with_kind.data[i] != without_kind.data[i]) {
      ASSERT_EQ(at, -1) << "more than one byte differs";
      at = static_cast<int>(i);
    }
  }
  ASSERT_GE(at, 0);
  with_kind.data[at] = 7;  // a boolean is 0 or 1: Fast CDR throws BadParamException
  History type;
  HistoryRequest out;
  bool ok = true;
  EXPECT_NO_THROW(ok = type.deserialize(&with_kind, &out));
  EXPECT_FALSE(ok) << "a malformed payload was taken as a sample";
  // A string length that runs past the payload: dropped as well.
  auto truncated = Serialized(Request());
  truncated.length = 12;  // encapsulation, request id, half a client id length
  EXPECT_NO_THROW(ok = type.deserialize(&truncated, &out));
  EXPECT_FALSE(ok);
}

template <class PubSub>
std::uint32_t SerializedBytes(const typename PubSub::type& sample) {
  PubSub type;
  return type.getSerializedSizeProvider(const_cast<typename PubSub::type*>(&sample))();
}

// Names and messages at their limits, in 4-byte UTF-8 characters (U+1F600).
std::string Chars(std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n; ++i) s += "\xF0\x9F\x98\x80";
  return s;
}
std::string Name() { return Chars(wire::kMaxWireNameChars); }
std::string Message() { return Chars(wire::kMaxWireMessageChars); }

// The bounds of what a client reads are derived, not guessed: the largest sample the server
// can write of each type fits (else a legitimate one would be dropped).
TEST(ClientBoundsTest, TheLargestProfileTheServerCanWriteFits) {
  UserProfile p;
  p.user(Name());
  p.application(Name());
  p.workbench(Name());
  for (int i = 0; i < 16; ++i) {
    HotspotMsg h;
    h.tool(Name());
    p.hotspots().push_back(h);
  }
  p.results().resize(32);
  p.applications().assign(storage::kMaxApplications, Name());
  p.application_defaults().assign(storage::kMaxApplications, Name());
  p.predicted_colocation().missing(Message());
  const std::uint32_t bytes = SerializedBytes<UserProfilePubSubType>(p);
  EXPECT_LE(bytes, kMaxUserProfileBytes);
  EXPECT_GT(bytes, kMaxUserProfileBytes * 9 / 10) << "the bound is about the largest profile";
}

TEST(ClientBoundsTest, TheLargestDeviceStateTheServerCanWriteFits) {
  DeviceState d;
  d.workbench(Name());
  d.tracker_correction().regions().resize(64);
  d.tracker_correction().nodes().resize(storage::kMaxCorrectionNodes);
  const std::uint32_t bytes = SerializedBytes<DeviceStatePubSubType>(d);
  EXPECT_LE(bytes, kMaxDeviceStateBytes);
  EXPECT_GT(bytes, kMaxDeviceStateBytes * 9 / 10);
}

TEST(ClientBoundsTest, TheLargestStatusAndRepliesFit) {
  ServerStatus status;
  status.server_id(Name());
  status.workbench(Name());
  status.version(Name());
  status.database_path(std::string(4096, 'p'));
  EXPECT_LE(SerializedBytes<ServerStatusPubSubType>(status), kMaxServerStatusBytes);

  IngestAck ack;
  ack.client_id(Name());
  ack.session(Name());
  ack.message(Message());
  ack.durable_seqs().assign(wire::kMaxBatchSamples, 1);
  SampleRejection rejection;
  rejection.message(Message());
  ack.rejections().assign(wire::kMaxBatchSamples, rejection);
  EXPECT_LE(SerializedBytes<IngestAckPubSubType>(ack), kMaxIngestAckBytes);

  AdminReply admin;
  admin.client_id(Name());
  admin.message(Message());
  EXPECT_LE(SerializedBytes<AdminReplyPubSubType>(admin), kMaxAdminReplyBytes);

  SolveReply solve;
  solve.client_id(Name());
  solve.message(Message());
  solve.lifecycle_reason(Message());
  MetricMsg metric;
  metric.name(Name());
  solve.metrics().assign(64, metric);
  solve.warnings().assign(64, Message());
  solve.estimate_json(std::string(storage::kMaxJsonBytes, '1'));
  EXPECT_LE(SerializedBytes<SolveReplyPubSubType>(solve), kMaxSolveReplyBytes);

  ResultGetReply result;
  result.client_id(Name());
  result.message(Message());
  result.estimate_json(std::string(storage::kMaxJsonBytes, '1'));
  result.uncertainty_json(std::string(storage::kMaxJsonBytes, '1'));
  AuditEntryMsg entry;
  entry.actor(Message());
  entry.action(Name());
  entry.reason(Message());
  result.audit().assign(wire::kMaxAuditEntries, entry);
  ResultSummaryMsg summary;
  summary.source_sessions().assign(32, Name());
  summary.lifecycle_reason(Message());
  result.result().push_back(summary);
  EXPECT_LE(SerializedBytes<ResultGetReplyPubSubType>(result), kMaxResultReplyBytes);
}

// What a client reads drops an oversized payload (false: Fast DDS discards it) where a server's
// request type makes it an empty request: a default profile or an OK reply would be taken for
// real.
TEST(ClientBoundsTest, AnOversizedPayloadOfATypeAClientReadsIsDropped) {
  UserProfile p;
  p.user("alice");
  p.revision(3);
  UserProfileType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&p)());
  ASSERT_TRUE(type.serialize(&p, &payload));
  UserProfile out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_EQ(out, p) << "within the bound: the generated deserialiser";
  payload.length = kMaxUserProfileBytes + 1;  // as if that long
  out = UserProfile();
  bool ok = true;
  EXPECT_NO_THROW(ok = type.deserialize(&payload, &out));
  EXPECT_FALSE(ok) << "an oversized profile was taken as a sample";

  SolveService::ReplyType solve_type;
  SolveReply reply;
  reply.client_id("c");
  eprosima::fastrtps::rtps::SerializedPayload_t reply_payload(
      solve_type.getSerializedSizeProvider(&reply)());
  ASSERT_TRUE(solve_type.serialize(&reply, &reply_payload));
  reply_payload.length = kMaxSolveReplyBytes + 1;
  EXPECT_FALSE(solve_type.deserialize(&reply_payload, &reply));
}

using StableProfileType = StableKeyPubSubType<UserProfilePubSubType>;

eprosima::fastrtps::rtps::InstanceHandle_t HandleOf(StableProfileType& type, const char* user,
                                                    const char* application) {
  UserProfile p;
  p.user(user);
  p.application(application);
  eprosima::fastrtps::rtps::InstanceHandle_t handle;
  EXPECT_TRUE(type.getKey(&p, &handle, false));
  return handle;
}

// The order the server writes profile keys in (an application's defaults between two of a
// user's own profiles): the generated type hashes the previous key's bytes left in the key's
// alignment padding, so ("alice", "") got another handle after ("", "viewer").
TEST(StableKeyPubSubTypeTest, AKeysHandleIsTheSameWhateverKeyWasHashedBefore) {
  StableProfileType fresh;
  const auto alice = HandleOf(fresh, "alice", "");
  StableProfileType type;
  for (const auto& [user, application] : std::vector<std::pair<const char*, const char*>>{
           {"", "viewer"}, {"x", "viewer"}, {"bob", ""}, {"a-much-longer-user-name", "trainer"}}) {
    HandleOf(type, user, application);
    EXPECT_EQ(HandleOf(type, "alice", ""), alice)
        << "after ('" << user << "', '" << application << "')";
  }
  EXPECT_NE(HandleOf(type, "alice", "viewer"), alice) << "another key, another handle";
  EXPECT_NE(HandleOf(type, "", "alice"), alice) << "the fields are not concatenated";
}

}  // namespace
}  // namespace colocate::dds
