// BoundedQueue: the server's request queues refuse rather than wait, by count and by bytes.
#include "server/core/bounded_queue.hpp"

#include <gtest/gtest.h>

#include <string>
#include <thread>

namespace colocate::server {
namespace {

TEST(BoundedQueueTest, RefusesBeyondItsCountAndHandsOutInOrder) {
  BoundedQueue<int> queue(2);
  EXPECT_TRUE(queue.TryPush(1));
  EXPECT_TRUE(queue.TryPush(2));
  EXPECT_FALSE(queue.TryPush(3));
  EXPECT_EQ(queue.Pop(), 1);
  EXPECT_TRUE(queue.TryPush(3));
  EXPECT_EQ(queue.PopUpTo(10), (std::vector<int>{2, 3}));
}

// Issue 13: a flood of the largest requests the transport lets through was queued by count
// alone (256 batches of up to 1 MiB each).
TEST(BoundedQueueTest, RefusesBeyondItsBytesAndFreesThemWhenTaken) {
  BoundedQueue<std::string> queue(/*capacity=*/100, /*max_bytes=*/1000);
  EXPECT_TRUE(queue.TryPush("a", 600));
  EXPECT_TRUE(queue.TryPush("b", 400));
  EXPECT_FALSE(queue.TryPush("c", 1)) << "1001 bytes queued";
  EXPECT_EQ(queue.bytes(), 1000u);
  EXPECT_EQ(queue.Pop(), "a");
  EXPECT_EQ(queue.bytes(), 400u);
  EXPECT_TRUE(queue.TryPush("c", 600));
  EXPECT_EQ(queue.PopUpTo(10).size(), 2u);
  EXPECT_EQ(queue.bytes(), 0u);
  // One item heavier than the whole bound still goes through an empty queue (else a legal
  // request could never be served), and nothing beside it.
  EXPECT_TRUE(queue.TryPush("huge", 5000));
  EXPECT_FALSE(queue.TryPush("d", 1));
}

TEST(BoundedQueueTest, CloseWakesAConsumerAfterTheQueueIsDrained) {
  BoundedQueue<int> queue(4);
  ASSERT_TRUE(queue.TryPush(7));
  std::optional<int> first, second;
  std::thread consumer([&] {
    first = queue.Pop();
    second = queue.Pop();  // blocks until Close
  });
  queue.Close();
  consumer.join();
  EXPECT_EQ(first, 7);
  EXPECT_FALSE(second.has_value());
  EXPECT_FALSE(queue.TryPush(8)) << "a closed queue took an item";
}

}  // namespace
}  // namespace colocate::server
