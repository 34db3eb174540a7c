// Crash safety with a real process: a child ingests in group commits and reports every
// acknowledged sequence number; it is SIGKILLed at random moments (fixed seed). After each kill
// the file passes PRAGMA integrity_check and holds every acknowledged sample, exactly once.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <random>

#include "storage/reader.hpp"
#include "storage/sqlite.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

using Clock = std::chrono::steady_clock;

// Runs the helper from `first_seq` and kills it with SIGKILL `lifetime` after its start, or
// after it reported ready (database open, session open) when `after_ready`, so that the kill
// lands during ingest even when start-up is slow (sanitizers, a loaded machine). Returns the
// highest sequence number it acknowledged (or -1). Concurrently reads the database.
std::int64_t RunAndKill(const std::string& db, std::int64_t first_seq, bool after_ready,
                        std::chrono::milliseconds lifetime, int& reader_queries) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    const std::string first = std::to_string(first_seq);
    ::execl(COLOCATE_INGEST_CHILD, COLOCATE_INGEST_CHILD, db.c_str(), "crash-session",
            first.c_str(), "50", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string received;
  auto drain = [&](int timeout_ms) {
    pollfd p{fds[0], POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    char buffer[4096];
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n <= 0) return false;
    received.append(buffer, static_cast<std::size_t>(n));
    return true;
  };
  if (after_ready) {
    const auto give_up = Clock::now() + std::chrono::seconds(10);
    while (received.find("ready\n") == std::string::npos && Clock::now() < give_up) drain(10);
    EXPECT_NE(received.find("ready\n"), std::string::npos) << "the helper never got ready";
  }
  const auto deadline = Clock::now() + lifetime;
  while (Clock::now() < deadline) {
    drain(2);
    try {  // a reader next to the writer: never blocks it, may see any committed state
      Reader reader(db);
      if (const auto s = reader.FindSession("crash-session")) ++reader_queries;
    } catch (const std::exception&) {
      // The file may not have its schema yet during the child's first start.
    }
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  while (drain(100)) {
  }
  ::close(fds[0]);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the helper ended by itself (status " << status << ")";
  std::int64_t acked = -1;
  std::size_t start = 0;
  for (std::size_t end; (end = received.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = received.substr(start, end - start);
    if (line == "ready") continue;
    EXPECT_EQ(line.rfind("ack ", 0), 0u) << line;
    const std::int64_t seq = std::stoll(line.substr(4));
    EXPECT_GT(seq, acked);
    acked = seq;
  }
  return acked;
}

TEST(CrashTest, SigkillDuringIngestLosesNoAcknowledgedSample) {
  testing::TempDir dir;
  const std::string db = dir.File("crash.db");
  std::mt19937 rng(20261215);
  std::uniform_int_distribution<int> lifetime_ms(5, 150);
  std::int64_t acked = -1;
  int reader_queries = 0;
  int rounds_with_acks = 0;
  for (int round = 0; round < 20; ++round) {
    // Every fourth kill counts from the process start, so some land during start-up (opening,
    // creating the schema); the others land during ingest.
    const bool after_ready = round % 4 != 0;
    // The client resends from the first unacknowledged sample: some of those may be stored
    // already (committed but killed before the ack), and must become duplicates, not conflicts.
    const std::int64_t got = RunAndKill(
        db, acked + 1, after_ready, std::chrono::milliseconds(lifetime_ms(rng)), reader_queries);
    if (got > acked) {
      acked = got;
      ++rounds_with_acks;
    }
    if (!std::filesystem::exists(db)) {
      ASSERT_LT(acked, 0);  // killed before it created the file
      continue;
    }
    {
      Connection connection(db, Connection::Mode::kReadOnly, 5000);
      Statement integrity(connection, "PRAGMA integrity_check");
      ASSERT_TRUE(integrity.Step());
      ASSERT_EQ(integrity.Text(0), "ok") << "round " << round;
    }
    if (acked < 0) continue;
    Reader reader(db);
    const auto session = reader.FindSession("crash-session");
    ASSERT_TRUE(session.has_value()) << "round " << round;
    const auto samples = reader.SessionSamples(session->id);
    // Every acknowledged sample is there; more may be (committed, ack not yet delivered), and
    // the stored sequence numbers have no holes and no repeats.
    ASSERT_GE(static_cast<std::int64_t>(samples.size()), acked + 1) << "round " << round;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      ASSERT_EQ(samples[i].seq, static_cast<std::int64_t>(i));
      ASSERT_TRUE(
          testing::Same(samples[i].data, testing::GridSampleFor(session->id, samples[i].seq).data));
    }
  }
  std::printf(
      "crash test: 20 SIGKILLs, %d rounds acknowledged samples, %lld acknowledged in "
      "total, %d concurrent reader queries\n",
      rounds_with_acks, static_cast<long long>(acked + 1), reader_queries);
  EXPECT_GE(rounds_with_acks, 10);  // most kills landed mid-ingest, not only at start-up
}

}  // namespace
}  // namespace colocate::storage
