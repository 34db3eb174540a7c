// `colocate db init|check|backup|export` run as a real process: exit codes and messages.
#include <sys/wait.h>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "storage/store.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

struct CliRun {
  int exit_code;
  std::string out, err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class DbCliTest : public ::testing::Test {
 protected:
  // Runs `colocate db <arguments>`; arguments are temporary paths without quotes or spaces.
  CliRun Db(const std::string& arguments) {
    const std::string out = dir_.File("stdout"), err = dir_.File("stderr");
    const std::string command =
        std::string(COLOCATE_CLI) + " db " + arguments + " >" + out + " 2>" + err;
    const int status = std::system(command.c_str());
    return CliRun{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
  }
  testing::TempDir dir_;
};

TEST_F(DbCliTest, InitCheckBackupAndExportAHealthyDatabase) {
  const std::string db = dir_.File("cli.db");
  CliRun run = Db("init --db " + db);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("(created)"), std::string::npos) << run.out;
  {
    Store store(db);
    testing::AddWorkbench(store);
    store.AddUser("alice");
  }
  run = Db("check --db " + db);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("ok"), std::string::npos);
  run = Db("backup --db " + db + " --out " + dir_.File("copy.db"));
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(Db("check --db " + dir_.File("copy.db")).exit_code, 0);
  run = Db("export --db " + dir_.File("copy.db") + " --user alice --out " + dir_.File("e.json"));
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const auto json = nlohmann::json::parse(Slurp(dir_.File("e.json")));
  EXPECT_EQ(json["users"], nlohmann::json({"alice"}));
  EXPECT_EQ(json["devices"].size(), 3u);
  EXPECT_EQ(Db("export --db " + db + " --user nobody --out " + dir_.File("x.json")).exit_code, 1);
  EXPECT_EQ(Db("check").exit_code, 2);  // usage error: --db is required
  EXPECT_EQ(Db("frobnicate --db " + db).exit_code, 2);
}

TEST_F(DbCliTest, CheckFailsClearlyOnNonSqliteForeignTooNewAndCorruptFiles) {
  const std::string text = dir_.File("text.db");
  std::ofstream(text) << "not a database at all" << std::string(4096, '!');
  CliRun run = Db("check --db " + text);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("not an SQLite database"), std::string::npos) << run.err;
  EXPECT_EQ(Db("init --db " + text).exit_code, 1);

  const std::string empty = dir_.File("empty.db");
  std::ofstream{empty};
  run = Db("check --db " + empty);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("not yet a Colocate database"), std::string::npos) << run.err;

  const std::string foreign = dir_.File("foreign.db");
  sqlite3* handle = nullptr;
  sqlite3_open(foreign.c_str(), &handle);
  sqlite3_exec(handle, "CREATE TABLE t (x)", nullptr, nullptr, nullptr);
  sqlite3_close(handle);
  run = Db("check --db " + foreign);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("not a Colocate database"), std::string::npos) << run.err;

  const std::string newer = dir_.File("newer.db");
  { Store store(newer); }
  sqlite3_open(newer.c_str(), &handle);
  sqlite3_exec(handle, "PRAGMA user_version = 42", nullptr, nullptr, nullptr);
  sqlite3_close(handle);
  run = Db("check --db " + newer);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("schema version 42 is newer"), std::string::npos) << run.err;

  const std::string corrupt = dir_.File("corrupt.db");
  {
    Store store(corrupt);
    testing::AddWorkbench(store);
    const auto session = store.OpenSession(testing::Spec("g", MeasurementKind::kPhantomGrid));
    std::vector<Sample> batch;
    for (int seq = 0; seq < 3000; ++seq) batch.push_back(testing::GridSampleFor(session, seq));
    store.RecordBatch(batch);
  }
  std::string bytes = Slurp(corrupt);
  for (std::size_t i = 3 * 4096; i + 4096 < bytes.size(); i += 11) bytes[i] ^= 0x5A;
  std::ofstream(corrupt, std::ios::binary | std::ios::trunc) << bytes;
  run = Db("check --db " + corrupt);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(corrupt), std::string::npos) << run.err;
}

}  // namespace
}  // namespace colocate::storage
