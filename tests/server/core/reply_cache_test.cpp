// ReplyCache: at-most-once execution of state-changing requests (server/core/reply_cache.hpp).

#include "server/core/reply_cache.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace colocate::server {
namespace {

using Cache = ReplyCache<std::string>;
using Seen = Cache::Seen;

const char* const kUntouched = "untouched";

// Begin with a sentinel in *cached; returns the outcome and what *cached holds afterwards.
struct Outcome {
  Seen seen;
  std::string cached;
};
Outcome BeginWith(Cache& cache, const std::string& client, std::uint64_t request) {
  std::string cached = kUntouched;
  const Seen seen = cache.Begin(client, request, &cached);
  return {seen, cached};
}

TEST(ReplyCacheTest, ANewRequestIsNew) {
  Cache cache;
  EXPECT_EQ(BeginWith(cache, "client", 1).seen, Seen::kNew);
  EXPECT_EQ(BeginWith(cache, "client", 2).seen, Seen::kNew);
}

TEST(ReplyCacheTest, ARepeatWhileInProgressIsInProgressAndNotRunAgain) {
  Cache cache;
  ASSERT_EQ(BeginWith(cache, "client", 1).seen, Seen::kNew);
  for (int resend = 0; resend < 3; ++resend) {
    const Outcome again = BeginWith(cache, "client", 1);
    EXPECT_EQ(again.seen, Seen::kInProgress) << "resend " << resend;
    EXPECT_EQ(again.cached, kUntouched) << "no reply exists yet";
  }
}

TEST(ReplyCacheTest, ARepeatAfterFinishIsAnsweredWithTheSameReply) {
  Cache cache;
  ASSERT_EQ(BeginWith(cache, "client", 1).seen, Seen::kNew);
  cache.Finish("client", 1, "solved: estimate 42");
  for (int resend = 0; resend < 3; ++resend) {
    const Outcome again = BeginWith(cache, "client", 1);
    EXPECT_EQ(again.seen, Seen::kAnswered) << "resend " << resend;
    EXPECT_EQ(again.cached, "solved: estimate 42") << "resend " << resend;
  }
}

TEST(ReplyCacheTest, ClientsWithTheSameRequestIdAreIndependent) {
  Cache cache;
  ASSERT_EQ(BeginWith(cache, "alice", 7).seen, Seen::kNew);
  EXPECT_EQ(BeginWith(cache, "bob", 7).seen, Seen::kNew) << "bob's 7 is not alice's 7";
  cache.Finish("alice", 7, "for alice");
  EXPECT_EQ(BeginWith(cache, "bob", 7).seen, Seen::kInProgress) << "alice's reply is not bob's";
  cache.Finish("bob", 7, "for bob");
  EXPECT_EQ(BeginWith(cache, "alice", 7).cached, "for alice");
  EXPECT_EQ(BeginWith(cache, "bob", 7).cached, "for bob");
  // And one client's request ids are independent of each other.
  EXPECT_EQ(BeginWith(cache, "alice", 8).seen, Seen::kNew);
  EXPECT_EQ(BeginWith(cache, "alice", 7).seen, Seen::kAnswered);
}

TEST(ReplyCacheTest, OverCapacityTheOldestAnsweredEntryGoesFirst) {
  Cache cache(3);
  for (std::uint64_t r : {1, 2, 3}) ASSERT_EQ(BeginWith(cache, "c", r).seen, Seen::kNew);
  // 1 stays in progress; 3 is answered before 2, but 2 was begun first: "oldest" is by Begin.
  cache.Finish("c", 3, "three");
  cache.Finish("c", 2, "two");
  ASSERT_EQ(BeginWith(cache, "c", 4).seen, Seen::kNew);  // one too many: 2 goes
  EXPECT_EQ(BeginWith(cache, "c", 1).seen, Seen::kInProgress) << "in progress, older, kept";
  EXPECT_EQ(BeginWith(cache, "c", 3).cached, "three");
  EXPECT_EQ(BeginWith(cache, "c", 4).seen, Seen::kInProgress);
  EXPECT_EQ(BeginWith(cache, "c", 2).seen, Seen::kNew) << "2 should have been dropped";
}

TEST(ReplyCacheTest, AnInProgressEntryIsNeverDroppedWhileAnAnsweredOneExists) {
  Cache cache(3);
  for (std::uint64_t r : {1, 2, 3}) ASSERT_EQ(BeginWith(cache, "c", r).seen, Seen::kNew);
  cache.Finish("c", 3, "three");  // the youngest, but the only answered entry
  ASSERT_EQ(BeginWith(cache, "c", 4).seen, Seen::kNew);
  EXPECT_EQ(BeginWith(cache, "c", 1).seen, Seen::kInProgress);
  EXPECT_EQ(BeginWith(cache, "c", 2).seen, Seen::kInProgress);
  EXPECT_EQ(BeginWith(cache, "c", 4).seen, Seen::kInProgress);
  EXPECT_EQ(BeginWith(cache, "c", 3).seen, Seen::kNew) << "3 should have been dropped";
}

TEST(ReplyCacheTest, WhenAllAreInProgressTheOldestGoes) {
  Cache cache(2);
  for (std::uint64_t r : {1, 2, 3}) ASSERT_EQ(BeginWith(cache, "c", r).seen, Seen::kNew);
  EXPECT_EQ(BeginWith(cache, "c", 2).seen, Seen::kInProgress);
  EXPECT_EQ(BeginWith(cache, "c", 3).seen, Seen::kInProgress);
  EXPECT_EQ(BeginWith(cache, "c", 1).seen, Seen::kNew) << "1 should have been dropped";
}

TEST(ReplyCacheTest, FinishAfterTheEntryWasDroppedIsIgnored) {
  Cache cache(2);
  for (std::uint64_t r : {1, 2, 3}) ASSERT_EQ(BeginWith(cache, "c", r).seen, Seen::kNew);
  cache.Finish("c", 1, "late");  // 1 was dropped: neither stored nor evicting anything
  EXPECT_EQ(BeginWith(cache, "c", 2).seen, Seen::kInProgress);
  EXPECT_EQ(BeginWith(cache, "c", 3).seen, Seen::kInProgress);
  const Outcome one = BeginWith(cache, "c", 1);
  EXPECT_EQ(one.seen, Seen::kNew);
  EXPECT_EQ(one.cached, kUntouched);
}

TEST(ReplyCacheTest, FinishOfARequestNeverBegunIsIgnored) {
  Cache cache(1);
  ASSERT_EQ(BeginWith(cache, "c", 1).seen, Seen::kNew);
  cache.Finish("c", 2, "stray");
  cache.Finish("other", 1, "stray");
  EXPECT_EQ(BeginWith(cache, "c", 1).seen, Seen::kInProgress);
}

TEST(ReplyCacheTest, AbandonForgetsTheRequestSoAResendRunsIt) {
  Cache cache;
  ASSERT_EQ(BeginWith(cache, "alice", 1).seen, Seen::kNew);
  ASSERT_EQ(BeginWith(cache, "bob", 1).seen, Seen::kNew);
  cache.Abandon("alice", 1);   // answered BUSY
  cache.Abandon("alice", 99);  // unknown: no effect
  EXPECT_EQ(BeginWith(cache, "bob", 1).seen, Seen::kInProgress) << "only alice's 1 is forgotten";
  EXPECT_EQ(BeginWith(cache, "alice", 1).seen, Seen::kNew);
  EXPECT_EQ(BeginWith(cache, "alice", 1).seen, Seen::kInProgress);
}

TEST(ReplyCacheTest, AbandonFreesItsPlace) {
  Cache cache(2);
  for (std::uint64_t r : {1, 2}) ASSERT_EQ(BeginWith(cache, "c", r).seen, Seen::kNew);
  cache.Abandon("c", 1);
  ASSERT_EQ(BeginWith(cache, "c", 3).seen, Seen::kNew);  // fits: nothing is dropped
  EXPECT_EQ(BeginWith(cache, "c", 2).seen, Seen::kInProgress);
  EXPECT_EQ(BeginWith(cache, "c", 3).seen, Seen::kInProgress);
}

TEST(ReplyCacheTest, DefaultCapacityIs128) {
  Cache cache;
  for (std::uint64_t r = 0; r < 128; ++r) {
    ASSERT_EQ(BeginWith(cache, "c", r).seen, Seen::kNew);
    cache.Finish("c", r, "reply " + std::to_string(r));
  }
  EXPECT_EQ(BeginWith(cache, "c", 0).cached, "reply 0") << "128 entries fit";
  ASSERT_EQ(BeginWith(cache, "c", 128).seen, Seen::kNew);  // the 129th drops the oldest
  for (std::uint64_t r = 1; r < 128; ++r) {
    EXPECT_EQ(BeginWith(cache, "c", r).cached, "reply " + std::to_string(r));
  }
  EXPECT_EQ(BeginWith(cache, "c", 0).seen, Seen::kNew);
}

TEST(ReplyCacheTest, ConcurrentResendsRunEachRequestExactlyOnce) {
  constexpr int kClients = 4, kRequests = 50, kThreads = 6, kPasses = 20;
  constexpr int kKeys = kClients * kRequests;
  Cache cache(kKeys);  // room for every key: nothing is dropped, so kNew means "run"
  std::array<std::atomic<int>, kKeys> runs{};
  std::atomic<int> wrong_replies{0};
  auto client = [](int key) { return "client-" + std::to_string(key / kRequests); };
  auto request = [](int key) { return static_cast<std::uint64_t>(key % kRequests); };
  auto reply = [](int key) { return "reply " + std::to_string(key); };

  // All threads start together and walk the keys in the same order in the first pass, so they
  // race to Begin each key while it is new; later passes are shuffled per thread.
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng(static_cast<unsigned>(t));
      std::vector<int> keys(kKeys);
      for (int k = 0; k < kKeys; ++k) keys[k] = k;
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();
      for (int pass = 0; pass < kPasses; ++pass) {
        if (pass > 0) std::shuffle(keys.begin(), keys.end(), rng);
        for (const int key : keys) {
          std::string cached;
          switch (cache.Begin(client(key), request(key), &cached)) {
            case Seen::kNew:
              runs[key].fetch_add(1);
              cache.Finish(client(key), request(key), reply(key));
              break;
            case Seen::kAnswered:
              if (cached != reply(key)) wrong_replies.fetch_add(1);
              break;
            case Seen::kInProgress:
              break;
          }
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();

  for (int key = 0; key < kKeys; ++key) {
    EXPECT_EQ(runs[key].load(), 1) << client(key) << " request " << request(key);
    const Outcome after = BeginWith(cache, client(key), request(key));
    EXPECT_EQ(after.seen, Seen::kAnswered);
    EXPECT_EQ(after.cached, reply(key));
  }
  EXPECT_EQ(wrong_replies.load(), 0);
}

// Bounded by bytes as well as entries (issue 13: client ids and replies of megabytes were
// cached without limit): the oldest answered replies go first, an in-progress entry stays.
TEST(ReplyCacheTest, TheCacheIsBoundedByBytesDroppingTheOldestAnsweredFirst) {
  Cache cache(/*capacity=*/100, /*max_bytes=*/1000);
  const std::string big(300, 'r');
  EXPECT_EQ(BeginWith(cache, "slow", 99).seen, Seen::kNew);  // in progress throughout
  for (std::uint64_t id = 1; id <= 10; ++id) {
    ASSERT_EQ(BeginWith(cache, "client", id).seen, Seen::kNew);
    cache.Finish("client", id, big + std::to_string(id));
  }
  // About 1000 bytes hold three replies of ~306 bytes: requests 8, 9 and 10.
  for (std::uint64_t id = 8; id <= 10; ++id) {
    const Outcome o = BeginWith(cache, "client", id);
    EXPECT_EQ(o.seen, Seen::kAnswered) << id;
    EXPECT_EQ(o.cached, big + std::to_string(id));
  }
  EXPECT_EQ(BeginWith(cache, "slow", 99).seen, Seen::kInProgress) << "an in-progress entry went";
  EXPECT_EQ(BeginWith(cache, "client", 1).seen, Seen::kNew) << "the oldest reply was kept";
  // One reply larger than the whole bound still fits alone.
  Cache tiny(/*capacity=*/100, /*max_bytes=*/10);
  EXPECT_EQ(BeginWith(tiny, "c", 1).seen, Seen::kNew);
  tiny.Finish("c", 1, big);
  EXPECT_EQ(BeginWith(tiny, "c", 1).seen, Seen::kAnswered);
}

}  // namespace
}  // namespace colocate::server
