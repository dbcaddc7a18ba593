#include "robot/mission/ring_order.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace we::mission {

namespace {

constexpr double kEps = 1e-9;  // an order must beat another by more than this [m]

double cost_of(const TourCosts& c, int from, int to) {
  const double v = c[static_cast<std::size_t>(from)][static_cast<std::size_t>(to)];
  return v < kUnreachable ? v : kUnreachable;  // also inf and NaN
}

std::vector<int> held_karp(const TourCosts& c, int n, bool back) {
  const std::uint32_t full = (1u << n) - 1u;
  const double inf = std::numeric_limits<double>::infinity();
  // best[mask][j]: cheapest from the start through the rings of `mask`,
  // ending at ring j (in mask); from[][] the ring before j.
  std::vector<std::vector<double>> best(full + 1, std::vector<double>(n, inf));
  std::vector<std::vector<int>> from(full + 1, std::vector<int>(n, -1));
  for (int j = 0; j < n; ++j) best[1u << j][j] = cost_of(c, 0, j + 1);
  for (std::uint32_t mask = 1; mask <= full; ++mask) {
    for (int j = 0; j < n; ++j) {
      if (!(mask & (1u << j)) || best[mask][j] == inf) continue;
      for (int k = 0; k < n; ++k) {
        if (mask & (1u << k)) continue;
        const std::uint32_t next = mask | (1u << k);
        const double v = best[mask][j] + cost_of(c, j + 1, k + 1);
        if (v < best[next][k] - kEps) {
          best[next][k] = v;
          from[next][k] = j;
        }
      }
    }
  }
  int last = 0;
  double total = inf;
  for (int j = 0; j < n; ++j) {
    const double v = best[full][j] + (back ? cost_of(c, j + 1, 0) : 0.0);
    if (v < total - kEps) {
      total = v;
      last = j;
    }
  }
  std::vector<int> order;
  for (std::uint32_t mask = full; last >= 0;) {
    order.push_back(last);
    const int prev = from[mask][last];
    mask &= ~(1u << last);
    last = prev;
  }
  std::reverse(order.begin(), order.end());
  return order;
}

std::vector<int> heuristic(const TourCosts& c, int n, bool back) {
  std::vector<int> order;
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  int at = 0;  // node
  for (int step = 0; step < n; ++step) {
    int pick = -1;
    for (int k = 0; k < n; ++k)
      if (!used[static_cast<std::size_t>(k)] &&
          (pick < 0 || cost_of(c, at, k + 1) < cost_of(c, at, pick + 1) - kEps))
        pick = k;
    used[static_cast<std::size_t>(pick)] = true;
    order.push_back(pick);
    at = pick + 1;
  }
  // 2-opt (reverse a stretch) and or-opt (move one ring), full cost each
  // time: the costs are asymmetric, so a reversal changes every leg in it.
  double cost = tour_cost(c, order, back);
  for (bool better = true; better;) {
    better = false;
    for (int i = 0; i < n - 1; ++i) {
      for (int j = i + 1; j < n; ++j) {
        auto trial = order;
        std::reverse(trial.begin() + i, trial.begin() + j + 1);
        if (const double v = tour_cost(c, trial, back); v < cost - kEps) {
          order = std::move(trial);
          cost = v;
          better = true;
        }
      }
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (i == j) continue;
        auto trial = order;
        const int ring = trial[static_cast<std::size_t>(i)];
        trial.erase(trial.begin() + i);
        trial.insert(trial.begin() + j, ring);
        if (const double v = tour_cost(c, trial, back); v < cost - kEps) {
          order = std::move(trial);
          cost = v;
          better = true;
        }
      }
    }
  }
  return order;
}

}  // namespace

double tour_cost(const TourCosts& costs, const std::vector<int>& order, bool return_to_start) {
  double total = 0.0;
  int at = 0;
  for (const int ring : order) {
    total += cost_of(costs, at, ring + 1);
    at = ring + 1;
  }
  if (return_to_start && !order.empty()) total += cost_of(costs, at, 0);
  return total;
}

RingOrder best_ring_order(const TourCosts& costs, bool return_to_start, int exact_max) {
  const int nodes = static_cast<int>(costs.size());
  for (const auto& row : costs)
    if (static_cast<int>(row.size()) != nodes)
      throw std::invalid_argument("best_ring_order: the cost matrix must be square (" +
                                  std::to_string(nodes) + " rows, a row of " +
                                  std::to_string(row.size()) + ")");
  if (exact_max < 0 || exact_max > 16)
    throw std::invalid_argument("best_ring_order: exact_max must be within [0, 16] (got " +
                                std::to_string(exact_max) + ")");
  const int n = std::max(0, nodes - 1);
  RingOrder out;
  std::vector<int> given(static_cast<std::size_t>(n));
  std::iota(given.begin(), given.end(), 0);
  out.given_cost = tour_cost(costs, given, return_to_start);
  out.exact = n <= exact_max;
  std::vector<int> order;
  if (n > 0)
    order = out.exact ? held_karp(costs, n, return_to_start) : heuristic(costs, n, return_to_start);
  const double cost = tour_cost(costs, order, return_to_start);
  if (n == 0 || !(cost < out.given_cost - kEps)) {
    out.order = given;
    out.cost = out.given_cost;
  } else {
    out.order = std::move(order);
    out.cost = cost;
  }
  return out;
}

}  // namespace we::mission
