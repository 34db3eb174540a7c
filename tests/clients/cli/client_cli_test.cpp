// The service commands as a user runs them: --help, usage errors, the no-server error within
// the timeout, and `colocate record --simulate` / `--samples` against a real Ingest endpoint
// hosted by this test process (the CLI is a separate process on the same domain and partition).
#include <gtest/gtest.h>

#include "tests/clients/cli/cli_test_fixture.hpp"
#include "tests/clients/lib/service_test_support.hpp"

namespace colocate::client {
namespace {

using ServiceCliTest = colocate::testing::CliTest;

// The options that put the CLI on this test's domain and partition.
std::string Where(int domain) {
  return " --domain " + std::to_string(domain) + " --partition '" + dds::testing::TestPartition() +
         "'";
}

TEST_F(ServiceCliTest, EveryCommandHasHelpWithItsForm) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"record --help",
       "--kind phantom-grid|tracker-link|pivot|touch|eye-alignment|world|screen|projector-grid"},
      {"solve --help",
       "--kind phantom|tracker|pivot|touch|view|world|screen|projector --session NAME"},
      {"profile get --help", "colocate profile get --user U --app A"},
      {"state --help", "colocate state [--json]"},
      {"projector warp --help", "colocate projector warp --out WARP.csv"},
      {"history --help", "colocate history [--user U] [--app A] [--kind K] [--json]"},
      {"activate --help", "colocate activate RESULT_ID"},
      {"rollback --help", "colocate rollback --kind K [--user U] [--app A] [--eye left|right]"},
  };
  for (const auto& [arguments, form] : cases) {
    std::string out;
    EXPECT_EQ(Run(arguments, &out), 0) << arguments << "\n" << out;
    EXPECT_NE(out.find(form), std::string::npos) << arguments << "\n" << out;
    for (const char* option :
         {"--domain N", "--timeout-s T", "--profiles FILE", "--partition NAME", "--workbench ID"}) {
      EXPECT_NE(out.find(option), std::string::npos) << arguments << " lacks " << option;
    }
  }
}

TEST_F(ServiceCliTest, UsageErrorsNameTheOption) {
  std::string out;
  EXPECT_EQ(Run("record --kind eye-alignment --simulate --session s", &out), 2);
  EXPECT_NE(out.find("--eye left|right is required"), std::string::npos) << out;
  EXPECT_EQ(Run("record --kind shoe --simulate --session s", &out), 2);
  EXPECT_NE(out.find("shoe"), std::string::npos) << out;
  EXPECT_EQ(Run("record --kind pivot --simulate --session s --out-model MODEL.json", &out), 2);
  EXPECT_NE(out.find("--out-model needs --kind phantom-grid --simulate"), std::string::npos) << out;
  EXPECT_EQ(Run("solve --kind view", &out), 2);
  EXPECT_NE(out.find("--session is required"), std::string::npos) << out;
  EXPECT_EQ(Run("solve --kind view --session s --mode offsets", &out), 2);
  EXPECT_EQ(Run("activate twelve", &out), 2);
  EXPECT_NE(out.find("RESULT_ID must be a positive integer"), std::string::npos) << out;
  EXPECT_EQ(Run("history --timeout-s -1", &out), 2);
  EXPECT_NE(out.find("--timeout-s"), std::string::npos) << out;
  // The domain range in --help is the one that works: 232's RTPS ports exceed 65535.
  EXPECT_EQ(Run("profile get --help", &out), 0);
  EXPECT_NE(out.find("0..231"), std::string::npos) << out;
  EXPECT_EQ(Run("profile get --user a --app b --domain 232", &out), 2) << out;
  EXPECT_NE(out.find("--domain must be 0..231"), std::string::npos) << out;
  EXPECT_EQ(Run("history --domain 231 --timeout-s 0.2", &out), 1) << out;  // valid: no server
}

TEST_F(ServiceCliTest, NoServerIsAClearErrorWithinTheTimeout) {
  const int domain = dds::testing::TestDomainId();
  const std::string expected =
      "no Colocate server answered on domain " + std::to_string(domain) + " within 0.5 s";
  for (const std::string command :
       {"record --kind pivot --simulate --session s", "solve --kind pivot --session s",
        "profile get --user alice --app sculpt", "history", "activate 3",
        "rollback --kind view --user alice --eye left"}) {
    std::string out;
    EXPECT_EQ(Run(command + Where(domain) + " --timeout-s 0.5", &out), 1) << command << "\n" << out;
    EXPECT_NE(out.find(expected), std::string::npos) << command << "\n" << out;
  }
}

TEST_F(ServiceCliTest, RecordExitsZeroOnlyWhenEverySampleIsDurable) {
  const int domain = dds::testing::TestDomainId();
  testing::IngestStore store;
  testing::TestService<dds::IngestService> server(
      domain, [&](const MeasurementBatch& b) { return testing::IngestInto(store, b); },
      dds::MeasurementReaderQos());
  std::string out;
  ASSERT_EQ(Run("record --kind tracker-link --simulate --seed 2 --session link-1" + Where(domain) +
                    " --timeout-s 20",
                &out),
            0)
      << out;
  const std::size_t count = store.Count();
  EXPECT_GT(count, 5000u);  // the simulator's default data set (about 5,300 samples)
  EXPECT_NE(out.find(std::to_string(count) + " samples: " + std::to_string(count) + " durable"),
            std::string::npos)
      << out;

  // A file: every row durable; recording the same file again is a resume that stores nothing
  // twice (the rows carry the file's modification time, so they are identical duplicates).
  Write("POSES.csv",
        "qw,qx,qy,qz,px_mm,py_mm,pz_mm\n"
        "1,0,0,0,1,2,3\n"
        "1,0,0,0,4,5,6\n");
  ASSERT_EQ(Run("record --kind pivot --samples POSES.csv --session pivot-1 --user alice" +
                    Where(domain) + " --timeout-s 20",
                &out),
            0)
      << out;
  EXPECT_EQ(store.Count(), count + 2);
  ASSERT_EQ(Run("record --kind pivot --samples POSES.csv --session pivot-1 --user alice --json" +
                    Where(domain) + " --timeout-s 20",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("\"duplicates\": 2"), std::string::npos) << out;
  EXPECT_EQ(store.Count(), count + 2);

  // A workbench this server does not serve: refused as a whole, exit 1 with the reason.
  EXPECT_EQ(Run("record --kind pivot --samples POSES.csv --session pivot-2 --workbench bench-9" +
                    Where(domain) + " --timeout-s 20",
                &out),
            1)
      << out;
  EXPECT_NE(out.find("header.workbench"), std::string::npos) << out;
}

TEST_F(ServiceCliTest, RecordReadsWorldAndScreenFiles) {
  const int domain = dds::testing::TestDomainId();
  testing::IngestStore store;
  testing::TestService<dds::IngestService> server(
      domain, [&](const MeasurementBatch& b) { return testing::IngestInto(store, b); },
      dds::MeasurementReaderQos());
  Write("WORLD.csv",
        "ox_mm,oy_mm,oz_mm,xx_mm,xy_mm,xz_mm,yx_mm,yy_mm,yz_mm,left_handed\n"
        "10,20,0,310,20,0,10,220,0,1\n");
  std::string out;
  ASSERT_EQ(Run("record --kind world --samples WORLD.csv --session world-1 --app sculpt" +
                    Where(domain) + " --timeout-s 20",
                &out),
            0)
      << out;
  {
    std::lock_guard<std::mutex> lock(store.mutex);
    const auto& w = std::get<storage::WorldPoints>(store.samples.at({"world-1", 0}).data);
    EXPECT_TRUE(w.axes_are_points);
    EXPECT_TRUE(w.left_handed);
    EXPECT_EQ(w.x_axis[0], 310.0);
    EXPECT_EQ(w.y_axis[1], 220.0);
  }
  // Corner labels need the screen size; rows with explicit sx_mm,sy_mm do not.
  Write("CORNERS.csv",
        "corner,px_mm,py_mm,pz_mm\n"
        "lower_left,1,2,3\nlower_right,4,5,6\nupper_right,7,8,9\n");
  EXPECT_EQ(Run("record --kind screen --samples CORNERS.csv --session screen-1" + Where(domain) +
                    " --timeout-s 20",
                &out),
            1)
      << out;
  EXPECT_NE(out.find("--width-mm and --height-mm are required"), std::string::npos) << out;
  ASSERT_EQ(Run("record --kind screen --samples CORNERS.csv --session screen-1 --width-mm 1200 "
                "--height-mm 900" +
                    Where(domain) + " --timeout-s 20",
                &out),
            0)
      << out;
  std::lock_guard<std::mutex> lock(store.mutex);
  const auto& p = std::get<storage::ScreenPoint>(store.samples.at({"screen-1", 1}).data);
  EXPECT_EQ(p.index, 1);
  EXPECT_EQ(p.p_phantom_mm[2], 6.0);
  EXPECT_EQ(p.p_screen_mm[0], 600.0);  // lower_right: (width / 2, -height / 2), centre origin
  EXPECT_EQ(p.p_screen_mm[1], -450.0);
}

}  // namespace
}  // namespace colocate::client
