#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/mapping/costmap.hpp"
#include "robot/mapping/footprint_checker.hpp"
#include "robot/planning/path.hpp"

namespace we::planning {

/// Hybrid-A* on SE2 in the manner of Nav2's Smac planner (Macenski et al.,
/// arXiv 2401.13078; Dolgov et al. 2008). Defaults are the paper's.
struct HybridAStarParams {
  int angle_bins = 72;                 ///< heading bins (5 deg)
  double min_turning_radius_m = 0.20;  ///< the paper's minimum turn radius [m]
  double cost_penalty = 3.0;           ///< weight of cell cost in the traversal cost
  double reverse_penalty = 2.0;        ///< multiplier on reversing steps
  double non_straight_penalty = 1.0;   ///< multiplier on turning steps
  double change_penalty = 5.0;  ///< added to the turning multiplier when the turn (or gear) changes
  double retrospective_penalty =
      0.015;                  ///< Smac's: g counts each metre as (1 - this), favouring deeper nodes
  bool allow_reverse = true;  ///< Reeds-Shepp (true) or Dubins-like forward-only primitives
  int max_iterations = 1'000'000;    ///< expansions before giving up
  double max_planning_time_s = 2.0;  ///< wall-clock limit [s]
  double analytic_expansion_ratio =
      3.5;  ///< try a Reeds-Shepp shot about every h / ratio expansions
  double analytic_expansion_max_length_m = 3.0;  ///< longest accepted analytic shot [m]
  double lookup_table_half_window_m = 1.5;  ///< half size of the Reeds-Shepp distance table [m]
  /// Clearance the plans keep beyond the footprint (and the half cell every
  /// check adds), for the tracking and localisation errors of the robot that
  /// follows them [m].
  double footprint_margin_m = 0.05;
  double goal_tolerance_m =
      0.0;  ///< also accept an expansion this close to the goal [m] (0: exact)
  /// A search still running after this many expansions goes on as weighted
  /// A* (f = g + w h) with the weight below: on the 100 m wetland the slow
  /// tenth of the pairs took 0.1-2 s, for paths that the weighted search
  /// finds within 1 % of their cost (0 = never).
  int relax_after_iterations = 20'000;
  double relaxed_heuristic_weight = 1.1;  ///< w: about at most w times the search's optimum

  std::vector<std::string> validate() const;
};

/// Plans on a costmap that must outlive the planner. Not thread-safe: one
/// planner per thread. Expected failures come back as a status.
class HybridAStar {
 public:
  /// Throws std::invalid_argument for invalid params (all problems listed).
  HybridAStar(const mapping::Costmap& map, const HybridAStarParams& params);
  ~HybridAStar();

  /// Plans from `start` to `goal` (map frame). `cancel` may be set from
  /// another thread to stop early.
  PlanResult plan(const geometry::Pose2& start, const geometry::Pose2& goal,
                  const std::atomic<bool>* cancel = nullptr);
  /// The checker with the footprint margin (what the plans keep clear of).
  const mapping::FootprintChecker& checker() const { return checker_; }
  /// The same without the margin: what a collision is.
  const mapping::FootprintChecker& base_checker() const { return base_checker_; }
  const HybridAStarParams& params() const { return params_; }

 private:
  struct Impl;
  const mapping::Costmap& map_;
  HybridAStarParams params_;
  mapping::FootprintChecker checker_;
  mapping::FootprintChecker base_checker_;
  mapping::FootprintChecker strict_checker_;  // no padding: leaving a near-contact
  std::unique_ptr<Impl> impl_;
};

}  // namespace we::planning
