#include "robot/mission/ring_order.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace we::mission {
namespace {

// Asymmetric costs of points on a plane plus a per-direction surcharge (a
// staging heading that suits one approach and not the other).
TourCosts random_costs(int rings, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> at(0.0, 20.0), extra(0.0, 4.0);
  std::vector<std::pair<double, double>> p(static_cast<std::size_t>(rings + 1));
  for (auto& q : p) q = {at(rng), at(rng)};
  TourCosts c(p.size(), std::vector<double>(p.size(), 0.0));
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j)
      if (i != j)
        c[i][j] = std::hypot(p[i].first - p[j].first, p[i].second - p[j].second) + extra(rng);
  return c;
}

double brute_force(const TourCosts& c, bool back) {
  std::vector<int> order(c.size() - 1);
  std::iota(order.begin(), order.end(), 0);
  double best = tour_cost(c, order, back);
  while (std::next_permutation(order.begin(), order.end()))
    best = std::min(best, tour_cost(c, order, back));
  return best;
}

TEST(RingOrder, ExactOrderMatchesEveryPermutationTried) {
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    for (const bool back : {true, false}) {
      const auto c = random_costs(7, seed);
      const auto r = best_ring_order(c, back);
      EXPECT_TRUE(r.exact);
      EXPECT_NEAR(r.cost, brute_force(c, back), 1e-9) << "seed " << seed << " back " << back;
      EXPECT_NEAR(r.cost, tour_cost(c, r.order, back), 1e-9);
      auto sorted = r.order;
      std::sort(sorted.begin(), sorted.end());
      EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
      EXPECT_LE(r.cost, r.given_cost);
    }
  }
}

TEST(RingOrder, HeuristicBeyondTheExactLimitIsCloseToExact) {
  // The same 10-ring problems solved both ways: the heuristic within 10 %.
  double worst = 0.0;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const auto c = random_costs(10, seed);
    const auto exact = best_ring_order(c, true, 10);
    const auto approx = best_ring_order(c, true, 0);
    EXPECT_FALSE(approx.exact);
    EXPECT_GE(approx.cost, exact.cost - 1e-9);
    worst = std::max(worst, approx.cost / exact.cost - 1.0);
  }
  EXPECT_LT(worst, 0.10);
}

TEST(RingOrder, KeepsTheGivenOrderUnlessAnotherIsCheaperAndPutsUnreachableRingsLast) {
  // Symmetric line: 0 - a - b - c; given order a, b, c is already best.
  TourCosts line = {{0, 1, 2, 3}, {1, 0, 1, 2}, {2, 1, 0, 1}, {3, 2, 1, 0}};
  EXPECT_EQ(best_ring_order(line, true).order, (std::vector<int>{0, 1, 2}));
  // Ring b has no path from anywhere but the last ring.
  TourCosts blocked = line;
  for (int i = 0; i < 4; ++i) blocked[static_cast<std::size_t>(i)][2] = kUnreachable;
  blocked[3][2] = 1.0;
  const auto r = best_ring_order(blocked, false);
  EXPECT_EQ(r.order, (std::vector<int>{0, 2, 1}));
  EXPECT_LT(r.cost, kUnreachable);
  EXPECT_THROW(best_ring_order({{0, 1}, {1}}, true), std::invalid_argument);
  EXPECT_TRUE(best_ring_order({{0}}, true).order.empty());
}

}  // namespace
}  // namespace we::mission
