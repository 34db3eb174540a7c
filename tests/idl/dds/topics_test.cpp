// BoundedPubSubType: what a request reader does with bytes from outside before any listener
// sees them (issue 13: one crafted sample used to kill the server). StableKeyPubSubType: a
// key's instance handle depends on the key alone.
#include "idl/dds/topics.hpp"

#include <gtest/gtest.h>

#include "idl/dds/type_support.hpp"

#include <cstring>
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
