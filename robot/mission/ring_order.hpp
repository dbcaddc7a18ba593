#pragma once

#include <vector>

namespace we::mission {

/// Travel costs of a tour [m of planned path, turns and cusps priced in
/// metres]: costs[i][j] from node i to node j, node 0 the mission's start,
/// node k (1..n) its k-th ring as given. Need not be symmetric (a staging
/// pose's heading depends on the approach). A pair without a path costs
/// kUnreachable, so a tour through it is last resort, never a crash.
using TourCosts = std::vector<std::vector<double>>;
inline constexpr double kUnreachable = 1.0e6;

struct RingOrder {
  std::vector<int> order;   ///< ring indices (0-based, into the given list) in visit order
  double cost = 0.0;        ///< of `order`, the return included when asked [m]
  double given_cost = 0.0;  ///< of the given order [m]
  bool exact = false;       ///< Held-Karp (n <= exact_max), else nearest neighbour + 2-opt
};

/// The cost of visiting rings in `order` from the start (and back when
/// `return_to_start`).
double tour_cost(const TourCosts& costs, const std::vector<int>& order, bool return_to_start);

/// The cheapest order: exact by dynamic programming over subsets
/// (Held-Karp, O(2^n n^2)) for up to `exact_max` rings, else nearest
/// neighbour improved by 2-opt and or-opt moves until none helps. The
/// given order is kept unless another is strictly cheaper. Throws
/// std::invalid_argument when `costs` is not square or exact_max > 16.
RingOrder best_ring_order(const TourCosts& costs, bool return_to_start, int exact_max = 10);

}  // namespace we::mission
