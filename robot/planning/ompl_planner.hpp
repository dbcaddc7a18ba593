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
};

/// The same problem through OMPL: a ReedsSheppStateSpace over the map, a
/// validity checker on the same costmap and footprint, a path-length
/// objective. For comparison with Hybrid-A*, not for driving.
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
void set_ompl_seed(std::uint64_t seed);

}  // namespace we::planning
