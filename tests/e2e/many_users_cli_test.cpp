// 10,000 users and 100 applications (issue 13): the server used to publish a profile per user x
// (applications + 1), past its writer's 10,000 instances, and then could not start at all. Its
// keys now grow with users + applications + the pairs with results of their own, and a
// separate `colocate profile get` process gets any pair's profile, composed by the client
// library from the user's profile and the application's defaults.
#include <chrono>
#include <cstdio>

#include "storage/store.hpp"
#include "tests/clients/cli/cli_test_fixture.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate {
namespace {

using namespace std::chrono_literals;

constexpr int kUsers = 10'000;
constexpr int kApplications = 100;

std::string Numbered(const char* prefix, int i) {
  char name[32];
  std::snprintf(name, sizeof name, "%s-%05d", prefix, i);
  return name;
}

storage::ResultRecord Touch(storage::Scope scope, const std::string& user,
                            const std::string& application, double z_mm) {
  storage::ResultRecord r;
  r.slot.kind = storage::ResultKind::kTouch;
  r.slot.scope = scope;
  r.slot.user = user;
  r.slot.application = application;
  r.estimate = {{"hotspot_offset_mm", {0.0, 0.0, z_mm}}};
  r.status = storage::ResultStatus::kActive;
  r.requested_by = "many-users-test";
  return r;
}

storage::ResultRecord World(const std::string& application, double x_mm) {
  storage::ResultRecord r;
  r.slot.kind = storage::ResultKind::kWorld;
  r.slot.scope = storage::Scope::kApplication;
  r.slot.application = application;
  r.estimate = {{"parent", "screen"},        {"origin_mm", {x_mm, 0.0, 0.0}},
                {"x_axis", {1.0, 0.0, 0.0}}, {"y_axis", {0.0, 1.0, 0.0}},
                {"z_axis", {0.0, 0.0, 1.0}}, {"handedness", "right"}};
  r.status = storage::ResultStatus::kActive;
  r.requested_by = "many-users-test";
  return r;
}

class ManyUsersTest : public testing::CliTest {
 protected:
  // Every user with a touch hotspot of their own (z = 10 + i/1000 mm), every application with a
  // world frame (x = application number mm), and each application's first user with a
  // user+application hotspot (z = 500 + application number): one transaction.
  void Populate() {
    storage::Store store(Path("colocate.db"));
    std::vector<storage::ResultRecord> results;
    for (int i = 0; i < kUsers; ++i) {
      results.push_back(Touch(storage::Scope::kUser, Numbered("user", i), "", 10.0 + i / 1000.0));
    }
    for (int a = 0; a < kApplications; ++a) {
      results.push_back(World(Numbered("app", a), a));
      results.push_back(Touch(storage::Scope::kUserApplication, Numbered("user", a),
                              Numbered("app", a), 500.0 + a));
    }
    store.StoreResults(results, "many-users-test");
  }
  nlohmann::json Profile(const std::string& user, const std::string& application) {
    std::string out;
    EXPECT_EQ(Run("profile get --user " + user + " --app " + application + " --json --domain " +
                      std::to_string(domain_) + " --partition " + partition_ + " --timeout-s 60",
                  &out),
              0)
        << out;
    try {
      return nlohmann::json::parse(out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not JSON: " << e.what() << "\n" << out;
      return nlohmann::json();
    }
  }

  int domain_ = dds::testing::TestDomainId();
  std::string partition_ = dds::testing::TestPartition();
};

TEST_F(ManyUsersTest, TenThousandUsersAndAHundredApplicationsStartAndServeEveryPair) {
  Populate();
  server::testing::ServerProcess server(Path("colocate.db"), domain_, partition_);
  server.Start(300s);  // ready: every key composed and written
  ASSERT_TRUE(server.Running());

  // A pair without a key of its own: the user's hotspot and the application's world frame.
  nlohmann::json p = Profile("user-09999", "app-00042");
  ASSERT_EQ(p["hotspots"].size(), 1u) << p.dump();
  EXPECT_NEAR(p["hotspots"][0]["p_receiver_tip_mm"][2].get<double>(), 10.0 + 9.999, 1e-9);
  ASSERT_TRUE(p["world_frame"].is_object()) << p.dump();
  EXPECT_NEAR(p["world_frame"]["p_screen_origin_mm"][0].get<double>(), 42.0, 1e-9);
  EXPECT_EQ(p["application"], "app-00042");
  // A pair with a result of its own: its own key, the user+application hotspot.
  p = Profile("user-00042", "app-00042");
  ASSERT_EQ(p["hotspots"].size(), 1u) << p.dump();
  EXPECT_NEAR(p["hotspots"][0]["p_receiver_tip_mm"][2].get<double>(), 542.0, 1e-9);
  EXPECT_NEAR(p["world_frame"]["p_screen_origin_mm"][0].get<double>(), 42.0, 1e-9);
  // That user in another application: the user's own hotspot again.
  p = Profile("user-00042", "app-00007");
  EXPECT_NEAR(p["hotspots"][0]["p_receiver_tip_mm"][2].get<double>(), 10.042, 1e-9);
  EXPECT_NEAR(p["world_frame"]["p_screen_origin_mm"][0].get<double>(), 7.0, 1e-9);
  EXPECT_EQ(server.Terminate(), 0);
}

}  // namespace
}  // namespace colocate
