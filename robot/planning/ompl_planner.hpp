#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "robot/mapping/footprint_checker.hpp"
#include "robot/planning/path.hpp"

namespace we::planning {

enum class OmplPlannerType { kRrtStar, kBitStar, kInformedRrtStar };
const char* to_string(OmplPlannerType type);

struct OmplParams {
  OmplPlannerType type = OmplPlannerType::kRrtStar;
  double time_budget_s = 1.0;      ///< anytime planners use all of it [s]
  double turning_radius_m = 0.20;  ///< Reeds-Shepp radius, as Hybrid-A* [m]
  double cost_penalty = 3.0;  ///< of the objective: each metre costs 1 + this x cell cost / 252
};

/// The same problem through OMPL: a ReedsSheppStateSpace over the map, a
/// validity checker on the same costmap and footprint, and the objective
/// Hybrid-A* minimises and the benchmark scores (planning::measure's cost):
/// the integral of 1 + cost_penalty x cell cost / 252 along the path. For
/// comparison with Hybrid-A*, not for driving.
class OmplPlanner {
 public:
  OmplPlanner(const mapping::FootprintChecker& checker, const OmplParams& params);
  ~OmplPlanner();
  /// Exact solutions only; the path is interpolated at the map resolution.
  PlanResult plan(const geometry::Pose2& start, const geometry::Pose2& goal);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// OMPL draws every random number from one generator seeded once per
/// process; call this before the first OmplPlanner for repeatable runs.
/// Only the first call in a process takes effect.
void set_ompl_seed(std::uint64_t seed);

}  // namespace we::planning
