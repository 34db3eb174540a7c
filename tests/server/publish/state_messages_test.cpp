// server/publish: the published UserProfile and DeviceState carry exactly the values the real
// calibrations produced, read back from a real SQLite store through storage's profile lookup.
#include "server/publish/state_messages.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "calib/geometry/rotation.hpp"
#include "clients/io/registration/registration_json.hpp"
#include "idl/colocatePubSubTypes.h"
#include "tests/server/publish/calibrated_workbench.hpp"

namespace colocate::server {
namespace {

using testing::CalibratedWorkbench;

CalibratedWorkbench& Bench() {
  static CalibratedWorkbench* bench = new CalibratedWorkbench();  // built once, seconds
  return *bench;
}

Eigen::Vector3d Vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

Eigen::Isometry3d PoseOf(const PoseMsg& pose) {
  const auto& q = pose.q_wxyz();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = calib::QuaternionFromWxyz(q[0], q[1], q[2], q[3], "pose").toRotationMatrix();
  X.translation() = Vec(pose.p_mm());
  return X;
}

// Values read back from JSON text are the calibrated doubles (nlohmann writes round-trip
// precision); poses pass through a quaternion, so their rotations agree to rounding.
void ExpectSameVector(const std::array<double, 3>& actual, const Eigen::Vector3d& expected) {
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(actual[i], expected[i]) << "component " << i;
}

void ExpectSamePose(const PoseMsg& actual, const Eigen::Isometry3d& expected) {
  const Eigen::Isometry3d X = PoseOf(actual);
  EXPECT_LT((X.translation() - expected.translation()).norm(), 1e-9);
  EXPECT_LT(calib::RotationAngleBetween(X.linear(), expected.linear()), 1e-12);
}

const ResultRefMsg* RefOf(const UserProfile& p, ResultKindCode kind, bool has_eye = false,
                          EyeCode eye = EYE_LEFT) {
  for (const auto& r : p.results()) {
    if (r.kind() == kind && r.has_eye() == has_eye && (!has_eye || r.eye() == eye)) return &r;
  }
  return nullptr;
}

TEST(UserProfileMessage, CarriesTheCalibratedEyesHeadHotspotsAndWorldFrame) {
  CalibratedWorkbench& b = Bench();
  const storage::Profile profile = b.Profile("ana", "surgery-sim");
  const UserProfile msg = ToWireProfile(profile, "bench-1", 3, 1'765'000'000'000'000);
  EXPECT_EQ(msg.user(), "ana");
  EXPECT_EQ(msg.application(), "surgery-sim");
  EXPECT_EQ(msg.workbench(), "bench-1");
  EXPECT_EQ(msg.revision(), 3);
  EXPECT_EQ(msg.updated_us(), 1'765'000'000'000'000);

  const EyeOffsetMsg* eyes[2] = {&msg.left_eye(), &msg.right_eye()};
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(k == 0 ? "left eye" : "right eye");
    EXPECT_TRUE(eyes[k]->present());
    ExpectSameVector(eyes[k]->p_receiver_eye_mm(), b.ana_eyes[k].p_receiver_eye);
    ExpectSameVector(eyes[k]->stddev_mm(), b.ana_eyes[k].eye_stddev_mm);
    EXPECT_EQ(eyes[k]->result_id(), b.ana_eye_ids[k]);
    const double error_mm = (Vec(eyes[k]->p_receiver_eye_mm()) - b.ana_true_eyes[k]).norm();
    std::printf("  published %s eye offset vs simulated truth: %.3f mm\n",
                k == 0 ? "left" : "right", error_mm);
    EXPECT_LT(error_mm, 5.0);
  }
  EXPECT_TRUE(msg.has_head_frame());
  ExpectSamePose(msg.X_receiver_head(), b.ana_head.X_receiver_head);
  EXPECT_DOUBLE_EQ(msg.eye_separation_mm(), b.ana_head.eye_separation_mm);

  ASSERT_EQ(msg.hotspots().size(), 2u);
  const HotspotMsg& pivot = msg.hotspots()[0];
  EXPECT_EQ(pivot.method(), RESULT_PIVOT);
  EXPECT_EQ(pivot.tool(), "tracker-1");  // a device result names its device
  ExpectSameVector(pivot.p_receiver_tip_mm(), b.pivot.p_receiver_tip);
  ExpectSameVector(pivot.stddev_mm(), b.pivot.tip_stddev_mm);
  EXPECT_EQ(pivot.result_id(), b.pivot_id);
  const HotspotMsg& touch = msg.hotspots()[1];
  EXPECT_EQ(touch.method(), RESULT_TOUCH);
  EXPECT_EQ(touch.tool(), "stylus");  // a user's result
  ExpectSameVector(touch.p_receiver_tip_mm(), b.touch.p_receiver_hotspot);
  ExpectSameVector(touch.stddev_mm(), b.touch.hotspot_stddev_mm);
  EXPECT_EQ(touch.result_id(), b.touch_id);

  const LocalFrameMsg& world = msg.world_frame();
  EXPECT_TRUE(world.present());
  EXPECT_FALSE(world.left_handed());
  ExpectSameVector(world.p_screen_origin_mm(), b.surgery_frame.origin());
  // The published axes are the stored ones projected onto the nearest rotation: the same to
  // rounding for a frame that was orthonormal already.
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(world.R_screen_local()[3 * r + c], b.surgery_frame.X_parent_local(r, c), 1e-12);
    }
  }
  EXPECT_EQ(world.result_id(), b.surgery_id);

  // One reference per profile entry, with the fallback level it came from.
  ASSERT_EQ(msg.results().size(), profile.entries.size());
  const ResultRefMsg* left = RefOf(msg, RESULT_VIEW, true, EYE_LEFT);
  ASSERT_NE(left, nullptr);
  EXPECT_EQ(left->result_id(), b.ana_eye_ids[0]);
  EXPECT_EQ(left->source(), SCOPE_USER);
  ASSERT_NE(RefOf(msg, RESULT_WORLD), nullptr);
  EXPECT_EQ(RefOf(msg, RESULT_WORLD)->source(), SCOPE_APPLICATION);
  ASSERT_NE(RefOf(msg, RESULT_PHANTOM), nullptr);
  EXPECT_EQ(RefOf(msg, RESULT_PHANTOM)->result_id(), b.phantom_id);  // not the candidate
  EXPECT_EQ(RefOf(msg, RESULT_PHANTOM)->source(), SCOPE_DEVICE);
  ASSERT_NE(RefOf(msg, RESULT_VIEW), nullptr);
  EXPECT_EQ(RefOf(msg, RESULT_VIEW)->result_id(), b.ana_head_id);
}

TEST(UserProfileMessage, AUserWithOneEyeGetsThatEyeAndNoHeadFrame) {
  CalibratedWorkbench& b = Bench();
  const UserProfile msg = ToWireProfile(b.Profile("ben", "surgery-sim"), "bench-1", 1, 0);
  EXPECT_TRUE(msg.left_eye().present());
  ExpectSameVector(msg.left_eye().p_receiver_eye_mm(), b.ben_left.p_receiver_eye);
  EXPECT_EQ(msg.left_eye().result_id(), b.ben_left_id);
  EXPECT_FALSE(msg.right_eye().present());
  EXPECT_EQ(msg.right_eye().result_id(), 0);
  EXPECT_FALSE(msg.has_head_frame());
  ASSERT_EQ(msg.hotspots().size(), 1u);  // the workbench's stylus; the glove is ana's
  EXPECT_EQ(msg.hotspots()[0].method(), RESULT_PIVOT);
}

TEST(UserProfileMessage, EachApplicationSeesItsOwnWorldFrame) {
  CalibratedWorkbench& b = Bench();
  const UserProfile sculpt = ToWireProfile(b.Profile("ana", "sculpt"), "bench-1", 1, 0);
  ASSERT_TRUE(sculpt.world_frame().present());
  EXPECT_TRUE(sculpt.world_frame().left_handed());
  EXPECT_EQ(sculpt.world_frame().result_id(), b.sculpt_id);
  const auto& R = sculpt.world_frame().R_screen_local();
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = R[i];
  EXPECT_NEAR(m.determinant(), -1.0, 1e-12);
  EXPECT_LT((m - b.sculpt_frame.X_parent_local.linear()).norm(), 1e-15);
  ExpectSameVector(sculpt.left_eye().p_receiver_eye_mm(), b.ana_eyes[0].p_receiver_eye);

  // An application never seen before: the user's own parameters, no world frame.
  const UserProfile fresh = ToWireProfile(b.Profile("ana", "never-seen"), "bench-1", 1, 0);
  EXPECT_FALSE(fresh.world_frame().present());
  EXPECT_TRUE(fresh.left_eye().present());
  EXPECT_TRUE(fresh.right_eye().present());
  EXPECT_EQ(fresh.application(), "never-seen");
}

std::vector<storage::ResultRecord> AllResults(CalibratedWorkbench& b) {
  storage::Reader reader(b.db_path);
  storage::HistoryFilter filter;
  filter.limit = 1000;
  return reader.History(filter).results;  // every status: the function picks the active ones
}

TEST(DeviceStateMessage, CarriesTheCalibratedTablesAndRegistrations) {
  CalibratedWorkbench& b = Bench();
  const DeviceState msg = ToWireDeviceState("bench-1", AllResults(b), 5, 77);
  EXPECT_EQ(msg.workbench(), "bench-1");
  EXPECT_EQ(msg.revision(), 5);
  EXPECT_EQ(msg.updated_us(), 77);

  const PhantomTableMsg& phantom = msg.phantom();
  EXPECT_TRUE(phantom.present());
  EXPECT_EQ(phantom.result_id(), b.phantom_id);
  EXPECT_FALSE(phantom.joint3_absolute());
  const calib::DhhParameters& table = b.phantom.fit.table;
  for (int j = 0; j < calib::kDhhRowCount; ++j) {
    SCOPED_TRACE("row " + std::to_string(j));
    const DhhRowMsg& row = phantom.rows()[static_cast<std::size_t>(j)];
    const calib::DhhRow expected = calib::RowOf(table, j);
    // MODEL.json keeps angles in degrees: one conversion there and back.
    EXPECT_DOUBLE_EQ(row.d_mm(), expected.d_mm);
    EXPECT_DOUBLE_EQ(row.a_mm(), expected.a_mm);
    EXPECT_NEAR(row.alpha_rad(), expected.alpha_rad, 1e-14);
    EXPECT_NEAR(row.beta_rad(), expected.beta_rad, 1e-14);
    EXPECT_NEAR(row.gamma_rad(), expected.gamma_rad, 1e-14);
  }

  const TrackerRegistrationMsg& reg = msg.tracker_registration();
  EXPECT_TRUE(reg.present());
  EXPECT_EQ(reg.result_id(), b.tracker_id);
  ExpectSamePose(reg.X_phantom_transmitter(), b.tracker.registration.X_phantom_transmitter);
  ExpectSamePose(reg.X_stylus_receiver(), b.tracker.registration.X_stylus_receiver);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(reg.std_dev_phantom_transmitter()[i],
                b.tracker.registration.std_dev_phantom_transmitter[i], 1e-15);
    EXPECT_NEAR(reg.std_dev_stylus_receiver()[i], b.tracker.registration.std_dev_stylus_receiver[i],
                1e-15);
  }
  EXPECT_GT(reg.std_dev_phantom_transmitter()[3], 0.0);

  const calib::CorrectionTable& expected = *b.tracker.table;
  const CorrectionTableMsg& correction = msg.tracker_correction();
  EXPECT_TRUE(correction.present());
  EXPECT_EQ(correction.result_id(), b.tracker_id);
  ExpectSameVector(correction.origin_mm(), expected.grid().origin_mm);
  EXPECT_DOUBLE_EQ(correction.spacing_mm(), expected.grid().spacing_mm);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(correction.dims()[a], expected.grid().dims[a]);
  ASSERT_EQ(correction.regions().size(), expected.regions().size());
  for (std::size_t r = 0; r < expected.regions().size(); ++r) {
    ExpectSameVector(correction.regions()[r].min_mm(), expected.regions()[r].min_mm);
    ExpectSameVector(correction.regions()[r].max_mm(), expected.regions()[r].max_mm);
  }
  ASSERT_EQ(correction.nodes().size(), expected.grid().NodeCount());
  std::size_t mismatches = 0, supported = 0;
  for (std::size_t n = 0; n < expected.nodes().size(); ++n) {
    const CorrectionNodeMsg& node = correction.nodes()[n];
    const calib::NodeCorrection& want = expected.nodes()[n];
    mismatches += Vec(node.dp_mm()) != want.dp_mm ||
                  Vec(node.rotation_vector_rad()) != want.rotation_vector_rad ||
                  node.support() != want.support || node.supported() != want.supported ||
                  node.predicted_error_mm() != want.predicted_error_mm;
    supported += node.supported();
  }
  EXPECT_EQ(mismatches, 0u) << "nodes differ from the calibrated table";
  // The evaluation policy travels with it: continuous, its margin and its far-field error.
  EXPECT_TRUE(correction.continuous());
  EXPECT_EQ(correction.margin_mm(), expected.trust().margin_mm);
  EXPECT_EQ(correction.far_error_mm(), expected.trust().far_error_mm);
  EXPECT_GT(correction.far_error_mm(), 0.0);
  EXPECT_EQ(supported, expected.SupportedNodeCount());
  EXPECT_GT(supported, 0u);

  const ScreenRegistrationMsg& screen = msg.screen_registration();
  EXPECT_TRUE(screen.present());
  EXPECT_EQ(screen.result_id(), b.screen_id);
  ExpectSamePose(screen.X_screen_phantom(), b.screen.X_screen_phantom);
  EXPECT_DOUBLE_EQ(screen.width_mm(), b.screen.width_mm);
  EXPECT_DOUBLE_EQ(screen.height_mm(), b.screen.height_mm);
}

TEST(DeviceStateMessage, OnlyTheWorkbenchsOwnActiveResults) {
  CalibratedWorkbench& b = Bench();
  const DeviceState other = ToWireDeviceState("bench-2", AllResults(b), 1, 0);
  EXPECT_TRUE(other.screen_registration().present());
  EXPECT_EQ(other.screen_registration().result_id(), b.screen_2_id);
  ExpectSamePose(other.screen_registration().X_screen_phantom(), b.screen_2.X_screen_phantom);
  EXPECT_FALSE(other.phantom().present());
  EXPECT_FALSE(other.tracker_registration().present());
  EXPECT_FALSE(other.tracker_correction().present());
  EXPECT_TRUE(other.tracker_correction().nodes().empty());

  const DeviceState none = ToWireDeviceState("bench-9", AllResults(b), 1, 0);
  EXPECT_FALSE(none.phantom().present());
  EXPECT_FALSE(none.screen_registration().present());
}

TEST(DeviceStateMessage, SurvivesCdrSerialisation) {
  DeviceState msg = ToWireDeviceState("bench-1", AllResults(Bench()), 5, 77);
  DeviceStatePubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&msg)());
  ASSERT_TRUE(type.serialize(&msg, &payload));
  std::printf("  device state with %zu correction nodes: %u bytes of CDR\n",
              msg.tracker_correction().nodes().size(), payload.length);
  DeviceState out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_TRUE(out == msg);
}

TEST(SameContent, IgnoresRevisionAndTimeAndSeesEveryOtherChange) {
  CalibratedWorkbench& b = Bench();
  const storage::Profile profile = b.Profile("ana", "surgery-sim");
  const UserProfile p1 = ToWireProfile(profile, "bench-1", 1, 100);
  const UserProfile p2 = ToWireProfile(profile, "bench-1", 2, 200);
  EXPECT_TRUE(SameContent(p1, p2));
  EXPECT_FALSE(p1 == p2);
  auto changed = [&](auto change) {
    UserProfile p = p2;
    change(p);
    return !SameContent(p1, p);
  };
  EXPECT_TRUE(changed([](UserProfile& p) { p.left_eye().p_receiver_eye_mm()[0] += 1e-9; }));
  EXPECT_TRUE(changed([](UserProfile& p) { p.right_eye().present(false); }));
  EXPECT_TRUE(changed([](UserProfile& p) { p.eye_separation_mm(p.eye_separation_mm() + 0.1); }));
  EXPECT_TRUE(changed([](UserProfile& p) { p.hotspots()[1].tool("glove"); }));
  EXPECT_TRUE(changed([](UserProfile& p) { p.world_frame().left_handed(true); }));
  EXPECT_TRUE(changed([](UserProfile& p) { p.results()[0].created_us(1); }));
  EXPECT_TRUE(changed([](UserProfile& p) { p.workbench("bench-2"); }));

  const auto all = AllResults(b);
  const DeviceState d1 = ToWireDeviceState("bench-1", all, 1, 100);
  DeviceState d2 = ToWireDeviceState("bench-1", all, 9, 900);
  EXPECT_TRUE(SameContent(d1, d2));
  d2.tracker_correction().nodes().back().support(d2.tracker_correction().nodes().back().support() +
                                                 1.0);
  EXPECT_FALSE(SameContent(d1, d2));
  DeviceState d3 = ToWireDeviceState("bench-1", all, 9, 900);
  d3.phantom().rows()[3].gamma_rad(d3.phantom().rows()[3].gamma_rad() + 1e-12);
  EXPECT_FALSE(SameContent(d1, d3));
}

TEST(StoredEstimates, ThatDoNotParseAreErrorsNamingTheResultAndKey) {
  CalibratedWorkbench& b = Bench();
  auto message_of = [](auto convert) {
    try {
      convert();
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  storage::ResultSlot eye;
  eye.kind = storage::ResultKind::kView;
  eye.scope = storage::Scope::kUser;
  eye.user = "cara";
  eye.eye = storage::Eye::kRight;
  const std::int64_t bad_eye = b.Store(eye, io::Json{{"kind", "view_eye"}, {"eye", "right"}});
  const std::string eye_error =
      message_of([&] { ToWireProfile(b.Profile("cara", "surgery-sim"), "bench-1", 1, 0); });
  EXPECT_NE(eye_error.find("result " + std::to_string(bad_eye)), std::string::npos) << eye_error;
  EXPECT_NE(eye_error.find("eye_offset_mm"), std::string::npos) << eye_error;

  storage::ResultSlot world;
  world.kind = storage::ResultKind::kWorld;
  world.scope = storage::Scope::kApplication;
  world.application = "tracker-app";
  const std::int64_t tracker_world = b.Store(
      world, estimates::WorldFrameToJson(b.surgery_frame, "tracker"));  // not the screen frame
  const std::string world_error =
      message_of([&] { ToWireProfile(b.Profile("ana", "tracker-app"), "bench-1", 1, 0); });
  EXPECT_NE(world_error.find("result " + std::to_string(tracker_world)), std::string::npos);
  EXPECT_NE(world_error.find(".parent"), std::string::npos) << world_error;

  // A screen registration whose matrix is not rigid, on a workbench of its own.
  b.store->AddWorkbench("bench-3");
  b.store->AddDevice("bench-3", storage::DeviceKind::kScreen, "screen-3");
  io::Json skewed = estimates::ScreenRegistrationToJson(b.screen);
  skewed["X_screen_phantom"][0][1] = 0.5;
  storage::ResultSlot screen;
  screen.kind = storage::ResultKind::kScreen;
  screen.workbench = "bench-3";
  screen.device = "screen-3";
  const std::int64_t bad_screen = b.Store(screen, skewed);
  const std::string screen_error =
      message_of([&] { ToWireDeviceState("bench-3", AllResults(b), 1, 0); });
  EXPECT_NE(screen_error.find("result " + std::to_string(bad_screen)), std::string::npos);
  EXPECT_NE(screen_error.find("X_screen_phantom"), std::string::npos) << screen_error;
  std::printf("  %s\n  %s\n  %s\n", eye_error.c_str(), world_error.c_str(), screen_error.c_str());
}

}  // namespace
}  // namespace colocate::server
