#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "robot/mapping/costmap.hpp"
#include "robot/planning/hybrid_a_star.hpp"
#include "robot/planning/smoother.hpp"
#include "robot/site/site.hpp"

namespace we::planning {

/// One planner on one map over all start/goal pairs.
struct PlannerRow {
  std::string name;
  double budget_s = 0.0;  ///< OMPL time budget; 0 for Hybrid-A*
  int runs = 0;
  int successes = 0;
  double time_ms_median = 0.0;
  double time_ms_p95 = 0.0;
  double length_m_median = 0.0;  ///< successful runs
  double cost_median = 0.0;      ///< PathMetrics::cost, successful runs
  /// Hybrid-A*'s median cost on the pairs this planner solved: the paired
  /// comparison (a planner that solves only the easy pairs has a low median).
  double hybrid_cost_median_same_pairs = 0.0;
  double min_clearance_m = 0.0;  ///< smallest clearance over every successful path
};

struct MapRow {
  std::string name;
  int width_cells = 0;
  int height_cells = 0;
  double inflate_ms = 0.0;  ///< one inflation of the whole map
  std::vector<PlannerRow> planners;
};

struct BenchmarkMap {
  std::string name;
  site::Site site;
  double min_pair_distance_m = 1.0;
};

struct PlanningBenchmarkOptions {
  int pairs = 50;
  std::uint64_t seed = 1;
  bool run_ompl = true;
  double ompl_time_factor = 10.0;  ///< OMPL budget as a multiple of Hybrid-A*'s median time
  double ompl_fixed_budget_s = 1.0;
  mapping::CostmapParams costmap;
  mapping::Footprint footprint;
  HybridAStarParams hybrid;
  SmootherParams smoother;
};

/// Runs Hybrid-A* (search + smoothing) and, if asked, RRT*, BIT* and
/// Informed RRT* on seeded start/goal pairs of each map. `progress` gets a
/// line per finished planner.
std::vector<MapRow> run_planning_benchmark(
    const std::vector<BenchmarkMap>& maps, const PlanningBenchmarkOptions& opt,
    const std::function<void(const std::string&)>& progress = {});

/// Seeded start/goal pairs in one connected region, at least
/// `min_distance_m` apart, each where the footprint is free at any heading.
std::vector<std::pair<geometry::Pose2, geometry::Pose2>> sample_pairs(
    const mapping::FootprintChecker& checker, int count, double min_distance_m, std::uint64_t seed);

}  // namespace we::planning
