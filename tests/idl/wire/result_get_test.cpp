// idl/wire: a stored result whole (service ResultGet) survives CDR serialisation with every
// field, its estimate, uncertainty and audit entries; a malformed reply is refused naming the
// field.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "idl/colocatePubSubTypes.h"
#include "idl/wire/wire.hpp"

namespace colocate::wire {
namespace {

storage::ResultRecord Record() {
  storage::ResultRecord r;
  r.id = 12;
  r.slot.kind = storage::ResultKind::kView;
  r.slot.scope = storage::Scope::kUserApplication;
  r.slot.user = "ana";
  r.slot.application = "surgery-sim";
  r.slot.eye = storage::Eye::kRight;
  r.estimate = {{"eye_offset_mm", {27.3, -40.9, 19.3}}, {"kind", "view_eye"}, {"version", 1}};
  r.uncertainty = {{"eye_offset_stddev_mm", {0.3, 0.4, 0.8}}};
  r.metrics = {{"chi2_per_dof", 0.27}};
  r.solver_options = {{"min_alignments", 6}};
  r.rms_mm = 1.36;
  r.sample_count = 12;
  r.source_sessions = {"eyes-ana-right"};
  r.requested_by = "operator";
  r.created_us = 1'765'000'000'000'000;
  r.status = storage::ResultStatus::kRetired;
  r.status_reason = "replaced by result 14";
  r.replaced_id = 7;
  r.inputs = {{storage::ResultKind::kPhantom, 3}, {storage::ResultKind::kTracker, 5}};
  r.stale = true;
  r.lifecycle_actor = "O=Colocate, OU=admin, CN=admin (as 'ann')";
  return r;
}

std::vector<storage::AuditEntry> Audit() {
  return {{31, 1'765'000'000'500'000, "admin", "retire", 12, std::nullopt, "replaced"},
          {30, 1'765'000'000'100'000, "admin", "activate", 12, 7, "better fit"}};
}

ResultGetReply ThroughCdr(const ResultGetReply& in) {
  ResultGetReplyPubSubType type;
  auto* data = const_cast<ResultGetReply*>(&in);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(data)());
  EXPECT_TRUE(type.serialize(data, &payload));
  ResultGetReply out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

TEST(WireResultGet, ARecordAndItsAuditSurviveTheWire) {
  const storage::ResultRecord r = Record();
  const FullResult got = FromWire(ThroughCdr(ToWireResult(r, Audit())));
  const storage::ResultRecord& g = got.record;
  EXPECT_EQ(g.id, 12);
  EXPECT_EQ(g.slot.kind, storage::ResultKind::kView);
  EXPECT_EQ(g.slot.scope, storage::Scope::kUserApplication);
  EXPECT_EQ(g.slot.user, "ana");
  EXPECT_EQ(g.slot.application, "surgery-sim");
  EXPECT_EQ(g.slot.eye, storage::Eye::kRight);
  EXPECT_EQ(g.estimate, r.estimate);
  EXPECT_EQ(g.uncertainty, r.uncertainty);
  EXPECT_EQ(g.metrics, r.metrics);
  EXPECT_EQ(g.solver_options, r.solver_options);
  EXPECT_EQ(g.rms_mm, r.rms_mm);
  EXPECT_EQ(g.sample_count, 12);
  EXPECT_EQ(g.source_sessions, r.source_sessions);
  EXPECT_EQ(g.requested_by, "operator");
  EXPECT_EQ(g.created_us, r.created_us);
  EXPECT_EQ(g.status, storage::ResultStatus::kRetired);
  EXPECT_EQ(g.status_reason, "replaced by result 14");
  EXPECT_EQ(g.replaced_id, 7);
  EXPECT_EQ(g.inputs, r.inputs);
  EXPECT_TRUE(g.stale);
  EXPECT_EQ(g.lifecycle_actor, r.lifecycle_actor);
  ASSERT_EQ(got.audit.size(), 2u);
  EXPECT_EQ(got.audit[0].action, "retire");
  EXPECT_FALSE(got.audit[0].previous_result_id.has_value());
  EXPECT_EQ(got.audit[1].previous_result_id, 7);
  EXPECT_EQ(got.audit[1].reason, "better fit");
  EXPECT_EQ(got.audit[1].at_us, 1'765'000'000'100'000);
}

// The WireError FromWire throws for `reply` (fails the test when it does not throw).
std::string FieldOf(const ResultGetReply& reply) {
  try {
    FromWire(reply);
  } catch (const WireError& e) {
    return e.field();
  }
  ADD_FAILURE() << "FromWire accepted a malformed reply";
  return "";
}

TEST(WireResultGet, AMalformedReplyIsRefusedNamingTheField) {
  const ResultGetReply good = ToWireResult(Record(), Audit());
  ResultGetReply r = good;
  r.result().clear();
  EXPECT_EQ(FieldOf(r), "result");
  r = good;
  r.result()[0].kind(static_cast<ResultKindCode>(99));
  EXPECT_EQ(FieldOf(r), "kind");
  r = good;
  r.result()[0].result_id(0);
  EXPECT_EQ(FieldOf(r), "result_id");
  r = good;
  r.result()[0].rms_mm(std::nan(""));
  EXPECT_EQ(FieldOf(r), "rms_mm");
  r = good;
  r.result()[0].user(std::string("an\x01a"));
  EXPECT_EQ(FieldOf(r), "user");
  r = good;
  r.result()[0].lifecycle_actor(std::string("adm\xFFn"));  // not UTF-8
  EXPECT_EQ(FieldOf(r), "lifecycle_actor");
  r = good;
  r.result()[0].metrics_json("[1, 2]");
  EXPECT_EQ(FieldOf(r), "metrics_json");
  r = good;
  r.estimate_json("{\"links\": ");
  EXPECT_EQ(FieldOf(r), "estimate_json");
  r = good;
  r.result()[0].inputs()[1].result_id(-5);
  EXPECT_EQ(FieldOf(r), "inputs[1].result_id");
  r = good;
  r.audit()[1].action("erase");
  EXPECT_EQ(FieldOf(r), "audit[1].action");
}

}  // namespace
}  // namespace colocate::wire
