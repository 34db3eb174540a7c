// idl/wire: every measurement kind through a batch and through real CDR serialisation, the
// receiver-side refusals of malformed batches (each naming its field), and the history,
// summary and rollback conversions against a real SQLite store.
#include "idl/wire/wire.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "idl/colocatePubSubTypes.h"
#include "storage/names.hpp"
#include "storage/reader.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::wire {
namespace {

using storage::testing::Pose;
using storage::testing::Same;
using storage::testing::TempDir;

// A sample of `kind` whose values all depend on k (same k, same sample).
storage::Measurement MeasurementOf(storage::MeasurementKind kind, double k) {
  const std::array<double, 3> v{1.5 * k, -2.25 + k, 300.0 + 0.125 * k};
  switch (kind) {
    case storage::MeasurementKind::kPhantomGrid:
      return storage::testing::GridSample(static_cast<std::int64_t>(k));
    case storage::MeasurementKind::kTrackerLink:
      return storage::TrackerLinkSample{Pose(k), Pose(k + 0.5)};
    case storage::MeasurementKind::kPivot:
      return storage::PivotPose{Pose(k), static_cast<int>(k) % 2 == 1};
    case storage::MeasurementKind::kTouch:
      return storage::TouchPoint{Pose(k), v, static_cast<int>(k) % 2 == 1};
    case storage::MeasurementKind::kEyeAlignment:
      return storage::EyeAlignment{
          static_cast<int>(k) % 2 ? storage::Eye::kRight : storage::Eye::kLeft,
          Pose(k),
          v,
          {v[2], v[0], v[1]}};
    case storage::MeasurementKind::kWorld:
      return storage::WorldPoints{v, {1.0, 0.1 * k, 0.0}, {0.0, 1.0, 0.2}, false, k > 1.0};
    case storage::MeasurementKind::kScreen:
      return storage::ScreenPoint{static_cast<std::int64_t>(k), v, {v[0], v[1]}};
    case storage::MeasurementKind::kProjectorGrid:
      return storage::ProjectorGridPoint{{v[0], v[1]}, {v[1] + 0.5, v[0] - 0.25}};
  }
  throw std::logic_error("unknown kind");
}

storage::SessionSpec SpecOf(storage::MeasurementKind kind) {
  storage::SessionSpec spec;
  spec.name = std::string("session-") + storage::ToString(kind);
  spec.kind = kind;
  spec.workbench = "bench-1";
  spec.device = "device-1";
  spec.user = "ana";
  spec.application = "surgery-sim";
  spec.client = "recorder-7";
  spec.started_us = 1'765'000'000'000'000;
  return spec;
}

// A batch of `count` valid samples (seq 10, 11, ...).
MeasurementBatch BatchOf(storage::MeasurementKind kind, int count = 3) {
  MeasurementBatch batch;
  batch.request_id(42);
  batch.client_id("recorder-7");
  batch.header(ToWireHeader(SpecOf(kind)));
  for (int i = 0; i < count; ++i) {
    AppendSample(batch, {10 + i, 1'765'000'000'000'000 + 1000 * i, MeasurementOf(kind, 1.0 + i)});
  }
  return batch;
}

MeasurementBatch ThroughCdr(const MeasurementBatch& in) {
  MeasurementBatchPubSubType type;
  auto* data = const_cast<MeasurementBatch*>(&in);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(data)());
  EXPECT_TRUE(type.serialize(data, &payload));
  MeasurementBatch out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

// The WireError DecodeBatch throws for `batch` (fails the test when it does not throw).
WireError DecodeError(const MeasurementBatch& batch) {
  try {
    DecodeBatch(batch);
  } catch (const WireError& e) {
    return e;
  }
  ADD_FAILURE() << "DecodeBatch accepted a malformed batch";
  return WireError("", "");
}

const storage::MeasurementKind kAllKinds[] = {
    storage::MeasurementKind::kPhantomGrid,  storage::MeasurementKind::kTrackerLink,
    storage::MeasurementKind::kPivot,        storage::MeasurementKind::kTouch,
    storage::MeasurementKind::kEyeAlignment, storage::MeasurementKind::kWorld,
    storage::MeasurementKind::kScreen,       storage::MeasurementKind::kProjectorGrid};
static_assert(std::size(kAllKinds) == storage::kMeasurementKindCount);

TEST(WireBatch, EveryKindRoundTripsThroughCdr) {
  for (const auto kind : kAllKinds) {
    SCOPED_TRACE(storage::ToString(kind));
    const MeasurementBatch sent = BatchOf(kind);
    EXPECT_EQ(SampleCount(sent), 3u);
    const MeasurementBatch received = ThroughCdr(sent);
    EXPECT_TRUE(received == sent);
    const DecodedBatch decoded = DecodeBatch(received);
    EXPECT_TRUE(decoded.rejected.empty()) << decoded.rejected.front().second;
    ASSERT_EQ(decoded.samples.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(decoded.samples[i].seq, 10 + i);
      EXPECT_EQ(decoded.samples[i].recorded_us, 1'765'000'000'000'000 + 1000 * i);
      EXPECT_TRUE(Same(decoded.samples[i].data, MeasurementOf(kind, 1.0 + i))) << "sample " << i;
    }
    const storage::SessionSpec expected = SpecOf(kind);
    EXPECT_EQ(decoded.spec.name, expected.name);
    EXPECT_EQ(decoded.spec.kind, kind);
    EXPECT_EQ(decoded.spec.workbench, "bench-1");
    EXPECT_EQ(decoded.spec.device, "device-1");
    EXPECT_EQ(decoded.spec.user, expected.user);
    EXPECT_EQ(decoded.spec.application, expected.application);
    EXPECT_EQ(decoded.spec.client, "recorder-7");
    EXPECT_EQ(decoded.spec.started_us, expected.started_us);
  }
}

TEST(WireBatch, DecodedSamplesAreStoredAsSent) {
  // What DecodeBatch passes, Store::RecordBatch accepts, and the stored values are the sent ones.
  TempDir dir;
  storage::Store store(dir.File("wire.db"));
  store.AddWorkbench("bench-1");
  store.AddDevice("bench-1", storage::DeviceKind::kPhantom, "device-1");
  for (const auto kind : kAllKinds) {
    SCOPED_TRACE(storage::ToString(kind));
    const DecodedBatch decoded = DecodeBatch(ThroughCdr(BatchOf(kind)));
    const std::int64_t session = store.OpenSession(decoded.spec);
    std::vector<storage::Sample> samples;
    for (const auto& s : decoded.samples) {
      samples.push_back({session, s.seq, s.recorded_us, s.data});
    }
    EXPECT_EQ(store.RecordBatch(samples).stored, 3u);
    storage::Reader reader(dir.File("wire.db"));
    const auto stored = reader.SessionSamples(session);
    ASSERT_EQ(stored.size(), 3u);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(Same(stored[i].data, MeasurementOf(kind, 1.0 + i)));
  }
}

TEST(WireBatch, EmptyUserApplicationAndClientMeanNone) {
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPivot);
  batch.header().user("");
  batch.header().application("");
  batch.header().client_id("");
  const DecodedBatch decoded = DecodeBatch(batch);
  EXPECT_FALSE(decoded.spec.user.has_value());
  EXPECT_FALSE(decoded.spec.application.has_value());
  EXPECT_EQ(decoded.spec.client, "recorder-7");  // the batch's client_id
}

TEST(WireBatch, AppendSampleRefusesAnotherKind) {
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPivot, 0);
  EXPECT_THROW(AppendSample(batch, {0, 0, MeasurementOf(storage::MeasurementKind::kTouch, 1.0)}),
               std::invalid_argument);
  EXPECT_EQ(SampleCount(batch), 0u);
}

TEST(WireBatchRefusal, BadNamesNameTheirField) {
  struct Case {
    const char* field;
    void (*spoil)(MeasurementBatch&, const std::string&);
  };
  const Case cases[] = {
      {"client_id", [](MeasurementBatch& b, const std::string& v) { b.client_id(v); }},
      {"header.session", [](MeasurementBatch& b, const std::string& v) { b.header().session(v); }},
      {"header.workbench",
       [](MeasurementBatch& b, const std::string& v) { b.header().workbench(v); }},
      {"header.device", [](MeasurementBatch& b, const std::string& v) { b.header().device(v); }},
      {"header.user", [](MeasurementBatch& b, const std::string& v) { b.header().user(v); }},
      {"header.application",
       [](MeasurementBatch& b, const std::string& v) { b.header().application(v); }},
      {"header.client_id",
       [](MeasurementBatch& b, const std::string& v) { b.header().client_id(v); }},
  };
  const std::pair<std::string, const char*> bad_values[] = {
      {std::string(65, 'a'), "longer than 64 characters"},
      {"caf\xC3", "not valid UTF-8"},       // truncated sequence
      {"\xC0\xAF", "not valid UTF-8"},      // overlong '/'
      {"\xED\xA0\x80", "not valid UTF-8"},  // a UTF-16 surrogate
      {"line\nbreak", "control character 10"},
      {std::string("nul\0byte", 8), "control character 0"},
  };
  for (const Case& c : cases) {
    for (const auto& [value, reason] : bad_values) {
      MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPivot);
      c.spoil(batch, value);
      // Fast CDR writes strings up to their first NUL, so a NUL never arrives over DDS; the
      // other values do, and are refused after the real deserialisation.
      const bool has_nul = value.find('\0') != std::string::npos;
      const WireError e = DecodeError(has_nul ? batch : ThroughCdr(batch));
      EXPECT_EQ(e.field(), c.field);
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(std::string(c.field) + ": ", 0), 0u) << e.what();
    }
  }
  // Required names may not be empty; user and application may.
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPivot);
  batch.header().session("");
  EXPECT_EQ(DecodeError(batch).field(), "header.session");
}

TEST(WireBatchRefusal, NameLimitCountsCharactersNotBytes) {
  std::string accented;  // 64 characters, 128 bytes
  for (int i = 0; i < 64; ++i) accented += "\xC3\xA9";
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPivot);
  batch.header().user(accented);
  EXPECT_EQ(*DecodeBatch(batch).spec.user, accented);
  batch.header().user(accented + "e");
  EXPECT_EQ(DecodeError(batch).field(), "header.user");
}

TEST(WireBatchRefusal, OutOfRangeKindFromAHostilePeer) {
  for (const std::uint32_t value :
       {static_cast<std::uint32_t>(storage::kMeasurementKindCount), 99u, 0xFFFFFFFFu}) {
    MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPivot, 0);
    batch.header().kind(static_cast<MeasurementKindCode>(value));
    const WireError e = DecodeError(ThroughCdr(batch));
    EXPECT_EQ(e.field(), "header.kind");
    EXPECT_NE(std::string(e.what()).find("unknown value " + std::to_string(value)),
              std::string::npos)
        << e.what();
  }
}

TEST(WireBatchRefusal, NegativeStartTime) {
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPivot);
  batch.header().started_us(-1);
  EXPECT_EQ(DecodeError(batch).field(), "header.started_us");
}

TEST(WireBatchRefusal, AMillionSamples) {
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kScreen, 0);
  batch.screen_point_samples().resize(1'000'000);
  const WireError e = DecodeError(batch);
  EXPECT_EQ(e.field(), "screen_point_samples");
  EXPECT_NE(std::string(e.what()).find("1000000 samples exceed the limit of 1000"),
            std::string::npos)
      << e.what();
}

TEST(WireBatchRefusal, LimitIsExactlyAThousand) {
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kScreen, 1000);
  EXPECT_EQ(DecodeBatch(batch).samples.size(), 1000u);
  AppendSample(batch, {5000, 0, MeasurementOf(storage::MeasurementKind::kScreen, 3.0)});
  EXPECT_EQ(DecodeError(batch).field(), "screen_point_samples");
}

TEST(WireBatchRefusal, ASequenceOfAnotherKind) {
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPhantomGrid);
  batch.eye_alignment_samples().resize(2);
  const WireError e = DecodeError(ThroughCdr(batch));
  EXPECT_EQ(e.field(), "eye_alignment_samples");
  EXPECT_NE(std::string(e.what()).find("kind 'phantom-grid'"), std::string::npos) << e.what();
}

// The rejection recorded for `seq`, or "" when none.
std::string RejectionOf(const DecodedBatch& decoded, std::int64_t seq) {
  for (const auto& [s, message] : decoded.rejected) {
    if (s == seq) return message;
  }
  return "";
}

TEST(WireBatchSamples, BadSamplesAreRejectedOneByOneAndTheRestKept) {
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPhantomGrid, 8);  // seq 10..17
  auto& s = batch.phantom_grid_samples();
  s[3].record().psi_rad()[4] = std::numeric_limits<double>::quiet_NaN();  // seq 13
  s[4].record().q_mm()[1] = std::numeric_limits<double>::infinity();      // seq 14
  s[5].seq(-3);
  s[6].session("another-session");  // seq 16
  s[7].seq(11);                     // repeats s[1]
  s[0].record().grid(0);            // seq 10
  const DecodedBatch decoded = DecodeBatch(ThroughCdr(batch));
  EXPECT_EQ(RejectionOf(decoded, 13),
            "phantom_grid_samples[3].record.psi_rad[4]: not a finite number");
  EXPECT_EQ(RejectionOf(decoded, 14),
            "phantom_grid_samples[4].record.q_mm[1]: not a finite number");
  EXPECT_EQ(RejectionOf(decoded, -3), "phantom_grid_samples[5].seq: must be >= 0, got -3");
  EXPECT_EQ(RejectionOf(decoded, 16).rfind("phantom_grid_samples[6].session: differs from", 0), 0u);
  EXPECT_EQ(RejectionOf(decoded, 11),
            "phantom_grid_samples[7].seq: 11 repeats phantom_grid_samples[1].seq within the batch");
  EXPECT_EQ(RejectionOf(decoded, 10), "phantom_grid_samples[0].record.grid: must be >= 1");
  EXPECT_EQ(decoded.rejected.size(), 6u);
  ASSERT_EQ(decoded.samples.size(), 2u);  // seq 11 (the first one) and 12
  EXPECT_EQ(decoded.samples[0].seq, 11);
  EXPECT_EQ(decoded.samples[1].seq, 12);
}

TEST(WireBatchSamples, PoseAndEyeProblems) {
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kEyeAlignment, 3);
  auto& s = batch.eye_alignment_samples();
  s[0].record().X_frame_head().q_wxyz({1.0, 0.1, 0.0, 0.0});  // norm 1.005
  s[1].record().eye(static_cast<EyeCode>(7));
  s[2].recorded_us(-5);
  const DecodedBatch decoded = DecodeBatch(ThroughCdr(batch));
  EXPECT_EQ(
      RejectionOf(decoded, 10)
          .rfind("eye_alignment_samples[0].record.X_frame_head.q_wxyz: quaternion is not unit", 0),
      0u)
      << RejectionOf(decoded, 10);
  EXPECT_EQ(
      RejectionOf(decoded, 11).rfind("eye_alignment_samples[1].record.eye: unknown value 7", 0), 0u)
      << RejectionOf(decoded, 11);
  EXPECT_EQ(RejectionOf(decoded, 12).rfind("eye_alignment_samples[2].recorded_us: must be >= 0", 0),
            0u);
  EXPECT_TRUE(decoded.samples.empty());
}

TEST(WireBatchSamples, ARejectedSampleDoesNotShadowALaterOneWithItsSeq) {
  MeasurementBatch batch = BatchOf(storage::MeasurementKind::kPivot, 2);
  auto& s = batch.pivot_pose_samples();
  s[0].record().X_transmitter_receiver().p_mm()[0] = std::nan("");
  s[1].seq(s[0].seq());  // the client resent it, corrected
  const DecodedBatch decoded = DecodeBatch(batch);
  EXPECT_EQ(decoded.rejected.size(), 1u);
  ASSERT_EQ(decoded.samples.size(), 1u);
  EXPECT_EQ(decoded.samples[0].seq, 10);
}

TEST(WireText, CheckText) {
  EXPECT_NO_THROW(CheckText(std::string(1024, 'x'), "message", kMaxWireMessageChars));
  EXPECT_NO_THROW(CheckText("tab\tand\nnewline", "message", kMaxWireMessageChars));
  try {
    CheckText(std::string(1025, 'x'), "reason", kMaxWireMessageChars);
    ADD_FAILURE() << "accepted 1025 characters";
  } catch (const WireError& e) {
    EXPECT_EQ(e.field(), "reason");
  }
  EXPECT_THROW(CheckText(std::string("a\0b", 3), "reason", 10), WireError);
  EXPECT_THROW(CheckText("\xFF", "reason", 10), WireError);
  // A JSON text of a megabyte is within its limit (no storage byte limit applies).
  EXPECT_NO_THROW(CheckText(std::string(kMaxJsonChars, ' '), "model_json", kMaxJsonChars));
}

TEST(WireText, TruncateTextCutsOnCharacterBoundaries) {
  EXPECT_EQ(TruncateText("short", 1024), "short");
  std::string euros;  // 2000 characters of 3 bytes
  for (int i = 0; i < 2000; ++i) euros += "\xE2\x82\xAC";
  const std::string cut = TruncateText(euros, kMaxWireMessageChars);
  EXPECT_EQ(cut.size(), 3u * kMaxWireMessageChars);
  EXPECT_NO_THROW(CheckText(cut, "message", kMaxWireMessageChars));
  // Where a byte substr would split the euro sign in two.
  const std::string mixed = std::string(1023, 'a') + "\xE2\x82\xAC" + "tail";
  EXPECT_EQ(TruncateText(mixed, 1024), mixed.substr(0, 1026));
  EXPECT_THROW(CheckText(mixed.substr(0, 1024), "message", 1024), WireError);
  EXPECT_EQ(TruncateText(std::string(3000, 'x'), 1024).size(), 1024u);
}

TEST(WireEnums, EveryValueRoundTripsAndOutOfRangeIsRefused) {
  for (int k = 0; k < storage::kMeasurementKindCount; ++k) {
    const auto kind = static_cast<storage::MeasurementKind>(k);
    EXPECT_EQ(FromWire(ToWire(kind), "kind"), kind);
  }
  for (int k = 0; k < storage::kResultKindCount; ++k) {
    const auto kind = static_cast<storage::ResultKind>(k);
    EXPECT_EQ(FromWire(ToWire(kind), "kind"), kind);
  }
  for (const auto scope : {storage::Scope::kDevice, storage::Scope::kUser,
                           storage::Scope::kApplication, storage::Scope::kUserApplication}) {
    EXPECT_EQ(FromWire(ToWire(scope), "scope"), scope);
  }
  for (const auto status : {storage::ResultStatus::kCandidate, storage::ResultStatus::kActive,
                            storage::ResultStatus::kRetired}) {
    EXPECT_EQ(FromWire(ToWire(status), "lifecycle"), status);
  }
  EXPECT_EQ(FromWire(ToWire(storage::Eye::kRight), "eye"), storage::Eye::kRight);
  EXPECT_THROW(FromWire(static_cast<ResultKindCode>(storage::kResultKindCount), "kind"), WireError);
  EXPECT_THROW(FromWire(static_cast<ScopeCode>(4), "scope"), WireError);
  EXPECT_THROW(FromWire(static_cast<LifecycleCode>(3), "lifecycle"), WireError);
  EXPECT_THROW(FromWire(static_cast<EyeCode>(2), "eye"), WireError);
  EXPECT_EQ(MeasurementKindFor(storage::ResultKind::kPhantom),
            storage::MeasurementKind::kPhantomGrid);
  EXPECT_EQ(MeasurementKindFor(storage::ResultKind::kTracker),
            storage::MeasurementKind::kTrackerLink);
  EXPECT_EQ(MeasurementKindFor(storage::ResultKind::kView),
            storage::MeasurementKind::kEyeAlignment);
  EXPECT_EQ(MeasurementKindFor(storage::ResultKind::kScreen), storage::MeasurementKind::kScreen);
}

}  // namespace
}  // namespace colocate::wire
