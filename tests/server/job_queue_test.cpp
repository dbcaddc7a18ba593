#include "server/api/job_queue.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace we::server {
namespace {

TEST(JobQueue, IsBoundedAndAClosedQueueRefusesNewJobsButGivesUpTheQueuedOnes) {
  JobQueue<int> q(2);
  EXPECT_TRUE(q.push(1));
  EXPECT_TRUE(q.push(2));
  EXPECT_FALSE(q.push(3));  // full
  EXPECT_EQ(q.pop(), 1);
  q.close();
  EXPECT_FALSE(q.push(4));
  q.wait();  // returns at once: closed
  EXPECT_EQ(q.pop(), 2);
  EXPECT_FALSE(q.pop());
}

TEST(JobQueue, AWaitingThreadWakesForAJobAndForTheClose) {
  JobQueue<int> q(4);
  std::thread worker([&] {
    q.wait();
    EXPECT_EQ(q.pop(), 7);
    q.wait();
    EXPECT_TRUE(q.closed());
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  q.push(7);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  q.close();
  worker.join();
  const auto t0 = std::chrono::steady_clock::now();
  JobQueue<int> idle(1);
  idle.wait_until(t0 + std::chrono::milliseconds(30));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(30));
}

}  // namespace
}  // namespace we::server
