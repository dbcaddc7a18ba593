#include "server/api/login_throttle.hpp"

#include <gtest/gtest.h>

namespace we::server {
namespace {

TEST(LoginThrottle, AnAccountWaitsLongerAfterEveryFailureUpToTheCapAndASuccessClearsIt) {
  LoginThrottle t({.per_minute = 1000, .burst = 1000, .first_delay_s = 1.0, .max_delay_s = 8.0});
  double now = 100.0;
  EXPECT_FALSE(t.admit("a", "ana", now));
  t.failed("ana", now);
  ASSERT_TRUE(t.admit("a", "ana", now + 0.5));
  EXPECT_NEAR(*t.admit("a", "ana", now + 0.5), 0.5, 1e-9);
  EXPECT_FALSE(t.admit("b", "bo", now + 0.5));  // another account is not held up
  now += 1.0;
  EXPECT_FALSE(t.admit("a", "ana", now));
  t.failed("ana", now);  // second failure: 2 s
  EXPECT_NEAR(*t.admit("a", "ana", now + 1.0), 1.0, 1e-9);
  for (int i = 0; i < 10; ++i) t.failed("ana", now);
  EXPECT_NEAR(*t.admit("a", "ana", now), 8.0, 1e-9);  // capped
  t.succeeded("ana");
  EXPECT_FALSE(t.admit("a", "ana", now));
}

TEST(LoginThrottle, AnAddressHasABucketOfBurstRefilledPerMinute) {
  LoginThrottle t({.per_minute = 6, .burst = 2, .first_delay_s = 0.0, .max_delay_s = 0.0});
  EXPECT_FALSE(t.admit("10.0.0.9", "x", 0.0));
  EXPECT_FALSE(t.admit("10.0.0.9", "y", 0.0));
  const auto wait = t.admit("10.0.0.9", "z", 0.0);
  ASSERT_TRUE(wait);
  EXPECT_NEAR(*wait, 10.0, 1e-9);               // one token per 10 s
  EXPECT_FALSE(t.admit("10.0.0.8", "z", 0.0));  // another address has its own
  EXPECT_FALSE(t.admit("10.0.0.9", "z", 10.0));
  EXPECT_TRUE(t.admit("10.0.0.9", "z", 10.0));
}

TEST(LoginThrottle, MadeUpNamesCannotGrowItsMemoryWithoutBound) {
  LoginThrottle t({.per_minute = 1e6,
                   .burst = 1000000,
                   .first_delay_s = 60,
                   .max_delay_s = 60,
                   .max_entries = 100});
  for (int i = 0; i < 1000; ++i) t.failed("user" + std::to_string(i), i);
  // The newest are remembered, the oldest forgotten.
  EXPECT_TRUE(t.admit("a", "user999", 999.5));
  EXPECT_FALSE(t.admit("a", "user0", 999.5));
}

TEST(LoginThrottle, ParamsAreChecked) {
  LoginThrottleParams p;
  EXPECT_TRUE(p.validate().empty());
  p.per_minute = 0;
  p.burst = 0;
  EXPECT_EQ(p.validate().size(), 2u);
}

}  // namespace
}  // namespace we::server
