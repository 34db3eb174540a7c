// colocate-server refuses, before it reports ready, a database it must not serve: one another
// server already serves, one that fails `colocate db check`, one it cannot write. Each refusal
// is exit 1 with a message naming the file, and leaves the file as it was.
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <iterator>

#include "storage/reader.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate::server::testing {
namespace {

struct ServerRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// colocate-server on `db` as a process that is expected to exit by itself (bounded: a server
// that wrongly starts is stopped after 30 s and reported as exit 124).
ServerRun StartServer(const std::string& db, int domain, const std::string& partition,
                      const std::string& as_user_prefix = "", const std::string& extra_args = "") {
  const std::string command = as_user_prefix + "timeout 30 '" COLOCATE_SERVER_BINARY "' --db '" +
                              db + "' --domain " + std::to_string(domain) + " --partition '" +
                              partition + "' " + extra_args + " 2>&1 </dev/null";
  ServerRun run;
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[4096];
  while (pipe != nullptr && std::fgets(buffer, sizeof buffer, pipe) != nullptr)
    run.output += buffer;
  const int status = pipe != nullptr ? pclose(pipe) : -1;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class StartupChecksTest : public ::testing::Test {
 protected:
  StartupChecksTest()
      : dir_(TestDir()),
        db_((dir_ / "colocate.db").string()),
        domain_(dds::testing::TestDomainId()),
        partition_(dds::testing::TestPartition()) {}
  ~StartupChecksTest() override { std::filesystem::remove_all(dir_); }

  // A database with one recorded session, made by a server that then stopped cleanly.
  void MakeDatabase() {
    ServerProcess server(db_, domain_, partition_);
    server.Start();
    Clients c(dds::testing::TestParticipantOptions(domain_, "startup"));
    const auto ack = c.ingest.Call(Batch(Header("p", storage::MeasurementKind::kPivot, "tracker"),
                                         PivotMeasurements(SimulatedPivot(4))),
                                   20s);
    ASSERT_TRUE(ack && ack->status() == STATUS_OK);
    ASSERT_EQ(server.Terminate(), 0);
  }

  std::filesystem::path dir_;
  std::string db_;
  int domain_;
  std::string partition_;
};

TEST_F(StartupChecksTest, ASecondServerOnTheSameFileIsRefusedAndTheFirstKeepsServing) {
  ServerProcess first(db_, domain_, partition_);
  first.Start();
  const ServerRun second = StartServer(db_, domain_, partition_ + "-2");
  EXPECT_EQ(second.exit_code, 1) << second.output;
  EXPECT_NE(second.output.find(db_ + " is served by another colocate-server (pid "),
            std::string::npos)
      << second.output;
  EXPECT_EQ(second.output.find("ready"), std::string::npos) << second.output;
  // The first is undisturbed.
  Clients c(dds::testing::TestParticipantOptions(domain_, "still-there"));
  const auto ack = c.ingest.Call(Batch(Header("p", storage::MeasurementKind::kPivot, "tracker"),
                                       PivotMeasurements(SimulatedPivot(5))),
                                 20s);
  ASSERT_TRUE(ack.has_value());
  EXPECT_EQ(ack->status(), STATUS_OK) << ack->message();
  // Once it is gone (even killed), the file can be served again.
  first.Kill();
  ServerProcess third(db_, domain_, partition_);
  third.Start();
}

TEST_F(StartupChecksTest, ACorruptFileIsRefusedAndLeftAsItWas) {
  MakeDatabase();
  // Break the b-tree of the pivot samples (its cell pointers point past the page): nothing the
  // server reads at start touches that table, only the integrity check finds it.
  std::int64_t root_page = 0, page_size = 0;
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open_v2(db_.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    sqlite3_exec(db, "PRAGMA wal_checkpoint(TRUNCATE)", nullptr, nullptr, nullptr);
    auto query = [&](const char* sql) {
      sqlite3_stmt* statement = nullptr;
      sqlite3_prepare_v2(db, sql, -1, &statement, nullptr);
      std::int64_t value = 0;
      if (sqlite3_step(statement) == SQLITE_ROW) value = sqlite3_column_int64(statement, 0);
      sqlite3_finalize(statement);
      return value;
    };
    root_page = query("SELECT rootpage FROM sqlite_schema WHERE name = 'pivot_poses'");
    page_size = query("PRAGMA page_size");
    sqlite3_close(db);
  }
  ASSERT_GT(root_page, 1);
  {
    std::fstream file(db_, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(static_cast<std::streamoff>((root_page - 1) * page_size + 8));
    const std::string garbage(16, '\xff');
    file.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const std::string before = FileBytes(db_);
  const ServerRun run = StartServer(db_, domain_, partition_);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(db_), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("failed its integrity check"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("ready"), std::string::npos) << run.output;
  EXPECT_EQ(FileBytes(db_), before) << "the server wrote into a corrupt file";
}

TEST_F(StartupChecksTest, AFileTheServerCannotWriteIsRefusedBeforeItReportsReady) {
  MakeDatabase();
  std::string as_user;
  if (::geteuid() == 0) {
    // Root writes whatever the mode says: run the server as an unprivileged user instead, on a
    // directory it may enter and a file it may only read.
    ASSERT_EQ(std::system("command -v setpriv >/dev/null"), 0) << "setpriv (util-linux) needed";
    as_user = "setpriv --reuid=nobody --regid=nogroup --clear-groups ";
    std::filesystem::permissions(dir_, std::filesystem::perms::all);
  }
  for (const char* suffix : {"", "-wal", "-shm", ".server-lock"}) {
    const std::string path = db_ + suffix;
    if (std::filesystem::exists(path)) {
      ASSERT_EQ(::chmod(path.c_str(), 0444), 0) << path;
    }
  }
  ASSERT_EQ(::chmod(dir_.c_str(), 0555), 0);
  const std::string before = FileBytes(db_);
  const ServerRun run = StartServer(db_, domain_, partition_, as_user);
  ::chmod(dir_.c_str(), 0755);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(db_), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("ready"), std::string::npos) << run.output;
  EXPECT_EQ(FileBytes(db_), before);
}

// `--viewing-geometry FILE.json`: a malformed file is refused at start, naming the file, the key
// and the reason, before the server reports ready or touches the database.
TEST_F(StartupChecksTest, AMalformedViewingGeometryIsRefusedAtStartNamingTheKey) {
  const std::string geometry = (dir_ / "geometry.json").string();
  {
    std::ofstream out(geometry);
    out << R"({"p_screen_head_mm": [0, -150, 620], "p_screen_tip_mm": [0, 0, 30]})";
  }
  ServerRun run =
      StartServer(db_, domain_, partition_, "", "--viewing-geometry '" + geometry + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(geometry + ": p_screen_tip_mm: tips reach the screen"),
            std::string::npos)
      << run.output;
  EXPECT_EQ(run.output.find("ready"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(db_)) << "the server created its database first";
  {
    std::ofstream out(geometry);
    out << R"({"viewing_distance": 700})";
  }
  run = StartServer(db_, domain_, partition_, "", "--viewing-geometry '" + geometry + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(geometry + ": viewing_distance: unknown key"), std::string::npos)
      << run.output;
}

// `--noise-model FILE.json` (issue 12): the workbench's declared device noise, refused at start
// naming the file and the key, before the server reports ready or touches the database.
TEST_F(StartupChecksTest, AMalformedNoiseModelIsRefusedAtStartNamingTheKey) {
  const std::string noise = (dir_ / "noise.json").string();
  {
    std::ofstream out(noise);
    out << R"({"tracker_position_mm": 0.5, "tracker_position_in": 0.03})";
  }
  const ServerRun run = StartServer(db_, domain_, partition_, "", "--noise-model '" + noise + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(noise + ": tracker_position_in: unknown key"), std::string::npos)
      << run.output;
  EXPECT_EQ(run.output.find("ready"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(db_)) << "the server created its database first";
}

}  // namespace
}  // namespace colocate::server::testing
