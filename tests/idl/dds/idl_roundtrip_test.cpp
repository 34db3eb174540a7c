// Every IDL type through the generated PubSubType (CDR serialize + deserialize): every field,
// nested ones included, comes back equal (the generated operator== compares all members).
#include <gtest/gtest.h>

#include <cstring>

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <fastrtps/types/TypeObjectFactory.h>

#include "idl/colocatePubSubTypes.h"
#include "idl/colocateTypeObject.h"
#include "tests/idl/dds/sample_values.hpp"

namespace colocate::dds {
namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class PubSubType>
typename PubSubType::type RoundTrip(const typename PubSubType::type& in) {
  PubSubType type;
  auto* data = const_cast<typename PubSubType::type*>(&in);
  SerializedPayload_t payload(type.getSerializedSizeProvider(data)());
  EXPECT_TRUE(type.serialize(data, &payload)) << type.getName();
  typename PubSubType::type out;
  EXPECT_TRUE(type.deserialize(&payload, &out)) << type.getName();
  return out;
}

template <class PubSubType, class Make>
void ExpectRoundTrip(Make make) {
  testing::Values values;
  const auto in = make(values);
  ASSERT_FALSE(in == typename PubSubType::type()) << "the sample fills no field";
  const auto out = RoundTrip<PubSubType>(in);
  EXPECT_TRUE(out == in) << PubSubType().getName() << " changed in the round trip";
}

TEST(IdlRoundTrip, MeasurementSamplesOfEveryKind) {
  ExpectRoundTrip<PhantomGridSamplePubSubType>(testing::MakePhantomGridSample);
  ExpectRoundTrip<TrackerLinkSamplePubSubType>(testing::MakeTrackerLinkSample);
  ExpectRoundTrip<PivotPoseSamplePubSubType>(testing::MakePivotPoseSample);
  ExpectRoundTrip<TouchPointSamplePubSubType>(testing::MakeTouchPointSample);
  ExpectRoundTrip<EyeAlignmentSamplePubSubType>(testing::MakeEyeAlignmentSample);
  ExpectRoundTrip<WorldPointsSamplePubSubType>(testing::MakeWorldPointsSample);
  ExpectRoundTrip<ScreenPointSamplePubSubType>(testing::MakeScreenPointSample);
  ExpectRoundTrip<ProjectorGridSamplePubSubType>(testing::MakeProjectorGridSample);
}

TEST(IdlRoundTrip, BatchAndIngestAck) {
  ExpectRoundTrip<MeasurementBatchPubSubType>(testing::MakeMeasurementBatch);
  ExpectRoundTrip<IngestAckPubSubType>(testing::MakeIngestAck);
}

TEST(IdlRoundTrip, SolveRequestAndReply) {
  ExpectRoundTrip<SolveRequestPubSubType>(testing::MakeSolveRequest);
  ExpectRoundTrip<SolveReplyPubSubType>(testing::MakeSolveReply);
}

TEST(IdlRoundTrip, StateTypes) {
  ExpectRoundTrip<UserProfilePubSubType>(testing::MakeUserProfile);
  ExpectRoundTrip<DeviceStatePubSubType>(testing::MakeDeviceState);
  ExpectRoundTrip<ServerStatusPubSubType>(testing::MakeServerStatus);
}

TEST(IdlRoundTrip, AdminTypes) {
  ExpectRoundTrip<HistoryRequestPubSubType>(testing::MakeHistoryRequest);
  ExpectRoundTrip<HistoryReplyPubSubType>(testing::MakeHistoryReply);
  ExpectRoundTrip<ActivateRequestPubSubType>(testing::MakeActivateRequest);
  ExpectRoundTrip<RollbackRequestPubSubType>(testing::MakeRollbackRequest);
  ExpectRoundTrip<AdminReplyPubSubType>(testing::MakeAdminReply);
}

TEST(IdlRoundTrip, ValuesSurviveExactly) {
  // Spot checks of what operator== covers: doubles bit-exact, nested arrays, enums, strings.
  testing::Values values;
  const DeviceState in = testing::MakeDeviceState(values);
  const DeviceState out = RoundTrip<DeviceStatePubSubType>(in);
  EXPECT_EQ(out.phantom().rows()[7].gamma_rad(), in.phantom().rows()[7].gamma_rad());
  EXPECT_EQ(out.tracker_correction().nodes().size(), 12u);
  EXPECT_EQ(out.tracker_correction().nodes()[11].rotation_vector_rad()[2],
            in.tracker_correction().nodes()[11].rotation_vector_rad()[2]);
  EXPECT_EQ(out.screen_registration().X_screen_phantom().q_wxyz()[3], 0.5);
  EXPECT_EQ(out.workbench(), in.workbench());
}

TEST(IdlRoundTrip, LargeCorrectionTableAndLongStringsRoundTrip) {
  // fastddsgen sizes unbounded members for 100 elements / 255 characters; larger data must
  // still round-trip (a real correction table has thousands of nodes).
  testing::Values values;
  DeviceState in = testing::MakeDeviceState(values);
  in.tracker_correction().nodes().resize(20 * 20 * 20);
  in.tracker_correction().nodes().back().dp_mm({1.5, -2.5, 3.5});
  in.workbench(std::string(300, 'w'));
  const DeviceState out = RoundTrip<DeviceStatePubSubType>(in);
  EXPECT_TRUE(out == in);
  EXPECT_EQ(out.workbench().size(), 300u) << "strings must not be truncated";
}

TEST(IdlRoundTrip, TruncatedOrInflatedPayloadsAreRefusedNotMisread) {
  // A malformed sample must fail to deserialize (Fast DDS then drops it), never yield a
  // half-filled value or allocate what the payload cannot hold.
  testing::Values values;
  MeasurementBatch in = testing::MakeMeasurementBatch(values);
  MeasurementBatchPubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&in)());
  ASSERT_TRUE(type.serialize(&in, &payload));
  const auto full_length = payload.length;
  for (const auto cut : {full_length / 2, full_length - 1, 8u}) {
    payload.length = cut;
    MeasurementBatch out;
    EXPECT_FALSE(type.deserialize(&payload, &out)) << "accepted a payload cut to " << cut;
  }
  // A sequence that claims a million elements in a payload of a few hundred bytes.
  MeasurementBatch empty;
  SerializedPayload_t small(type.getSerializedSizeProvider(&empty)());
  ASSERT_TRUE(type.serialize(&empty, &small));
  // The first sequence length (phantom_grid_samples) follows the header; find it as the first
  // zero length after the strings and claim 1'000'000 there: any 4-byte zero works for the test.
  bool refused_all = true;
  for (std::uint32_t offset = 4; offset + 4 <= small.length; offset += 4) {
    SerializedPayload_t inflated(small.max_size);
    std::memcpy(inflated.data, small.data, small.length);
    inflated.length = small.length;
    inflated.encapsulation = small.encapsulation;
    std::uint32_t word;
    std::memcpy(&word, inflated.data + offset, 4);
    if (word != 0) continue;
    const std::uint32_t million = 1'000'000;
    std::memcpy(inflated.data + offset, &million, 4);
    MeasurementBatch out;
    if (type.deserialize(&inflated, &out)) {
      // Accepted only if the word was a number, not a length: then no sequence is that long.
      for (std::size_t n : {out.phantom_grid_samples().size(), out.screen_point_samples().size(),
                            out.eye_alignment_samples().size()}) {
        refused_all = refused_all && n < million;
      }
    }
  }
  EXPECT_TRUE(refused_all) << "a million-element claim produced a million-element sequence";
}

TEST(IdlRoundTrip, ProfileKeyIsUserAndApplication) {
  UserProfilePubSubType type;
  auto key = [&](UserProfile p) {
    InstanceHandle_t handle;
    EXPECT_TRUE(type.getKey(&p, &handle));
    return handle;
  };
  const UserProfile a1 = testing::ProfileFor(1, 1);
  UserProfile a1_later = testing::ProfileFor(1, 2);  // same user and app, other contents
  UserProfile other_app = a1;
  other_app.application("app2");
  UserProfile other_user = a1;
  other_user.user("user2");
  EXPECT_EQ(key(a1), key(a1_later));
  EXPECT_NE(key(a1), key(other_app));
  EXPECT_NE(key(a1), key(other_user));

  DeviceStatePubSubType device_type;
  testing::Values values;
  DeviceState d1 = testing::MakeDeviceState(values);
  DeviceState d2 = d1;
  d2.revision(d1.revision() + 1);
  InstanceHandle_t h1, h2;
  EXPECT_TRUE(device_type.getKey(&d1, &h1));
  EXPECT_TRUE(device_type.getKey(&d2, &h2));
  EXPECT_EQ(h1, h2) << "device state is keyed by workbench only";
}

}  // namespace
}  // namespace colocate::dds

namespace colocate::dds {
namespace {

TEST(IdlGeneratedCode, ConstructorsDoNotRegisterTypeObjects) {
  // fastddsgen 2.3 registers every TypeObject in every constructor (tens of microseconds per
  // object); idl/strip_type_registration.cmake removes that, Participant registers once.
  auto* factory = eprosima::fastrtps::types::TypeObjectFactory::get_instance();
  testing::Values values;
  const DeviceState state = testing::MakeDeviceState(values);
  EXPECT_EQ(factory->get_type_object("colocate::DeviceState", true), nullptr)
      << "a generated constructor registered the TypeObjects";
  registercolocateTypes();
  EXPECT_NE(factory->get_type_object("colocate::DeviceState", true), nullptr);
  EXPECT_NE(factory->get_type_object("colocate::SolveReply", true), nullptr);
}

}  // namespace
}  // namespace colocate::dds
