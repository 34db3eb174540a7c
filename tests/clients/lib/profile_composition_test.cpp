// ComposeProfile: a pair without a key of its own gets what the server's fallback chain would
// have given it (storage::ProfileQuery): the user's own results, then the application's
// defaults, then the workbench's device results, slot by slot.
#include "clients/lib/profile_composition.hpp"

#include <gtest/gtest.h>

namespace colocate::client {
namespace {

ResultRef Ref(ResultKindCode kind, ScopeCode source, std::int64_t id,
              std::optional<EyeCode> eye = std::nullopt) {
  ResultRef r;
  r.kind = kind;
  r.eye = eye;
  r.source = source;
  r.result_id = id;
  return r;
}

EyeOffset Eye(double x_mm, std::int64_t id) {
  EyeOffset e;
  e.p_receiver_eye = Eigen::Vector3d(x_mm, -40.0, 20.0);
  e.result_id = id;
  return e;
}

Hotspot Tip(ResultKindCode method, double z_mm, std::int64_t id) {
  Hotspot h;
  h.tool = "stylus";
  h.method = method;
  h.p_receiver_tip = Eigen::Vector3d(0.0, 0.0, z_mm);
  h.result_id = id;
  return h;
}

PredictedColocation Predicted(double rms_mm) {
  PredictedColocation p;
  p.rms_mm = rms_mm;
  p.p95_mm = 2.0 * rms_mm;
  return p;
}

// alice: her own left eye (user) and the workbench's pivot hotspot (device), revision 7.
Profile Own() {
  Profile p;
  p.user = "alice";
  p.left_eye = Eye(-31.0, 10);
  p.hotspots = {Tip(RESULT_PIVOT, 150.0, 1)};
  p.results = {Ref(RESULT_PIVOT, SCOPE_DEVICE, 1), Ref(RESULT_VIEW, SCOPE_USER, 10, EYE_LEFT)};
  p.predicted_colocation = Predicted(1.5);
  p.applications = {"paint"};
  p.revision = 7;
  p.updated_us = 700;
  return p;
}

// sculpt's defaults: a pivot and a touch hotspot and a world frame (application scope), and
// the same device pivot the user's profile has underneath. No eyes: view results belong to a
// user.
Profile Defaults() {
  Profile p;
  p.application = "sculpt";
  p.hotspots = {Tip(RESULT_PIVOT, 160.0, 22), Tip(RESULT_TOUCH, 12.0, 23)};
  LocalFrame world;
  world.X_screen_local.translation() = Eigen::Vector3d(250.0, 0.0, 0.0);
  world.result_id = 24;
  p.world_frame = world;
  p.results = {Ref(RESULT_PIVOT, SCOPE_APPLICATION, 22), Ref(RESULT_TOUCH, SCOPE_APPLICATION, 23),
               Ref(RESULT_WORLD, SCOPE_APPLICATION, 24)};
  p.predicted_colocation = Predicted(3.0);
  p.revision = 9;
  p.updated_us = 900;
  return p;
}

const ResultRef* Slot(const Profile& p, ResultKindCode kind, std::optional<EyeCode> eye = {}) {
  for (const ResultRef& r : p.results) {
    if (r.kind == kind && r.eye == eye) return &r;
  }
  return nullptr;
}

TEST(ProfileCompositionTest, TheUsersOwnResultWinsThenTheApplicationsThenTheDevices) {
  Profile own = Own();
  own.hotspots.push_back(Tip(RESULT_TOUCH, 11.0, 12));  // alice's own touch hotspot
  own.results.push_back(Ref(RESULT_TOUCH, SCOPE_USER, 12));
  const Profile defaults = Defaults();
  const Profile p = ComposeProfile(own, &defaults, "sculpt");
  EXPECT_EQ(p.user, "alice");
  EXPECT_EQ(p.application, "sculpt");
  EXPECT_DOUBLE_EQ(p.left_eye->p_receiver_eye.x(), -31.0);  // alice's own, untouched
  // Touch: alice's own beats the application's default.
  EXPECT_EQ(Slot(p, RESULT_TOUCH)->source, SCOPE_USER);
  EXPECT_EQ(Slot(p, RESULT_TOUCH)->result_id, 12);
  // Pivot: the application's default beats the workbench's device result (one pivot hotspot).
  EXPECT_EQ(Slot(p, RESULT_PIVOT)->source, SCOPE_APPLICATION);
  // World frame: only the application has one.
  ASSERT_TRUE(p.world_frame.has_value());
  EXPECT_EQ(p.world_frame->result_id, 24);
  // Hotspots in the server's order, pivot then touch: FindHotspot("stylus") is the pivot tip,
  // as from a pair's own key (the user's touch appended last would have won).
  ASSERT_EQ(p.hotspots.size(), 2u);
  EXPECT_EQ(p.hotspots[0].result_id, 22);
  EXPECT_EQ(p.hotspots[1].result_id, 12);
  EXPECT_EQ(p.FindHotspot("stylus")->result_id, 22);
  EXPECT_EQ(p.results.size(), 4u);  // one per slot: pivot, touch, view left, world
  // The larger revision of the two keys, the defaults' own; the user's list of pair keys.
  EXPECT_EQ(p.revision, 9);
  EXPECT_EQ(p.defaults_revision, 9);
  EXPECT_EQ(p.updated_us, 900);
  EXPECT_EQ(p.applications, std::vector<std::string>{"paint"});
  // The prediction is the user's: view and device results decide it, never the defaults.
  ASSERT_TRUE(p.predicted_colocation.has_value());
  EXPECT_DOUBLE_EQ(p.predicted_colocation->rms_mm, 1.5);
}

TEST(ProfileCompositionTest, DefaultsHoldingAViewResultAreRefused) {
  Profile defaults = Defaults();
  defaults.right_eye = Eye(33.0, 21);
  defaults.results.push_back(Ref(RESULT_VIEW, SCOPE_APPLICATION, 21, EYE_RIGHT));
  EXPECT_THROW(ComposeProfile(Own(), &defaults, "sculpt"), std::invalid_argument);
}

TEST(ProfileCompositionTest, WithoutDefaultsItIsTheUsersProfileUnderTheApplicationsName) {
  const Profile own = Own();
  const Profile p = ComposeProfile(own, nullptr, "never-seen");
  EXPECT_EQ(p.application, "never-seen");
  EXPECT_EQ(p.results.size(), own.results.size());
  EXPECT_EQ(p.revision, own.revision);
  EXPECT_DOUBLE_EQ(p.predicted_colocation->rms_mm, 1.5);
}

TEST(ProfileCompositionTest, KeysOfTheWrongKindAreRefusedByName) {
  const Profile own = Own(), defaults = Defaults();
  Profile not_own = own;
  not_own.application = "paint";
  EXPECT_THROW(ComposeProfile(not_own, &defaults, "sculpt"), std::invalid_argument);
  EXPECT_THROW(ComposeProfile(own, &defaults, "paint"), std::invalid_argument);  // sculpt's
  Profile not_defaults = defaults;
  not_defaults.user = "bob";
  EXPECT_THROW(ComposeProfile(own, &not_defaults, "sculpt"), std::invalid_argument);
}

// One hotspot per tool, as storage composes (issue 13, audit: a workbench with two trackers
// each with a device pivot). alice's own pivot is for tracker-2's tool; sculpt's defaults hold an
// application pivot for each tool. Composed slot by slot per tool: tracker-1 gets sculpt's (it
// outranks that tool's device default), tracker-2 keeps alice's own.
Hotspot ToolTip(const std::string& tool, ResultKindCode method, double z_mm, std::int64_t id) {
  Hotspot h = Tip(method, z_mm, id);
  h.tool = tool;
  return h;
}

TEST(ProfileCompositionTest, HotspotsAreComposedPerToolAndAUsersPivotOutranksItsToolsOnly) {
  Profile own;  // the server's (alice, ""): tracker-1's device pivot, alice's own for tracker-2
  own.user = "alice";
  own.hotspots = {ToolTip("tracker-1", RESULT_PIVOT, 150.0, 1),
                  ToolTip("tracker-2", RESULT_PIVOT, 170.0, 12),
                  ToolTip("tracker-1", RESULT_TOUCH, 11.0, 13)};
  own.results = {Ref(RESULT_PIVOT, SCOPE_DEVICE, 1), Ref(RESULT_PIVOT, SCOPE_USER, 12),
                 Ref(RESULT_TOUCH, SCOPE_USER, 13)};
  own.revision = 7;

  Profile device_only;  // ("", viewer): the two trackers' device pivots alone
  device_only.application = "viewer";
  device_only.hotspots = {ToolTip("tracker-1", RESULT_PIVOT, 150.0, 1),
                          ToolTip("tracker-2", RESULT_PIVOT, 160.0, 2)};
  device_only.results = {Ref(RESULT_PIVOT, SCOPE_DEVICE, 1), Ref(RESULT_PIVOT, SCOPE_DEVICE, 2)};
  const Profile viewer = ComposeProfile(own, &device_only, "viewer");
  ASSERT_EQ(viewer.hotspots.size(), 3u);  // both tools' pivots, alice's for tracker-2
  EXPECT_EQ(viewer.FindHotspot("tracker-2")->result_id, 12);

  Profile sculpt;  // ("", sculpt): an application pivot for each tool
  sculpt.application = "sculpt";
  sculpt.hotspots = {ToolTip("tracker-1", RESULT_PIVOT, 160.0, 21),
                     ToolTip("tracker-2", RESULT_PIVOT, 165.0, 22)};
  sculpt.results = {Ref(RESULT_PIVOT, SCOPE_APPLICATION, 21),
                    Ref(RESULT_PIVOT, SCOPE_APPLICATION, 22)};
  sculpt.revision = 9;
  const Profile p = ComposeProfile(own, &sculpt, "sculpt");
  // The server's order: pivots by tool, then touch; one per (method, tool).
  std::vector<std::pair<std::string, std::int64_t>> tips;
  for (const Hotspot& h : p.hotspots) tips.emplace_back(h.tool, h.result_id);
  EXPECT_EQ(tips, (std::vector<std::pair<std::string, std::int64_t>>{
                      {"tracker-1", 21}, {"tracker-2", 12}, {"tracker-1", 13}}));
  std::vector<std::pair<std::int64_t, ScopeCode>> refs;
  for (const ResultRef& r : p.results) refs.emplace_back(r.result_id, r.source);
  EXPECT_EQ(refs, (std::vector<std::pair<std::int64_t, ScopeCode>>{
                      {21, SCOPE_APPLICATION}, {12, SCOPE_USER}, {13, SCOPE_USER}}));
  // FindHotspot: a tool's pivot before its touch hotspot.
  EXPECT_EQ(p.FindHotspot("tracker-1")->result_id, 21);
  EXPECT_EQ(p.FindHotspot("tracker-2")->result_id, 12);
}

}  // namespace
}  // namespace colocate::client
