#include "robot/planning/ompl_planner.hpp"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>

namespace we::planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

const char* to_string(OmplPlannerType type) {
  switch (type) {
    case OmplPlannerType::kRrtStar:
      return "ompl_rrtstar";
    case OmplPlannerType::kBitStar:
      return "ompl_bitstar";
    case OmplPlannerType::kInformedRrtStar:
      return "ompl_informed_rrtstar";
  }
  return "ompl";
}

void set_ompl_seed(std::uint64_t seed) {
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed));
}

struct OmplPlanner::Impl {
  const mapping::FootprintChecker& checker;
  OmplParams params;
  std::shared_ptr<ob::ReedsSheppStateSpace> space;
  std::shared_ptr<ob::SpaceInformation> si;
  Impl(const mapping::FootprintChecker& c, const OmplParams& p) : checker(c), params(p) {}
};

OmplPlanner::OmplPlanner(const mapping::FootprintChecker& checker, const OmplParams& params)
    : impl_(std::make_unique<Impl>(checker, params)) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  const auto& map = checker.map();
  impl_->space = std::make_shared<ob::ReedsSheppStateSpace>(params.turning_radius_m);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, map.origin_x());
  bounds.setLow(1, map.origin_y());
  bounds.setHigh(0, map.origin_x() + map.width() * map.resolution());
  bounds.setHigh(1, map.origin_y() + map.height() * map.resolution());
  impl_->space->setBounds(bounds);
  impl_->si = std::make_shared<ob::SpaceInformation>(impl_->space);
  const auto* chk = &checker;
  impl_->si->setStateValidityChecker([chk](const ob::State* s) {
    const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    return !chk->collides(se2->getX(), se2->getY(), se2->getYaw());
  });
  // Check motions every cell along the curve.
  impl_->si->setStateValidityCheckingResolution(map.resolution() /
                                                impl_->space->getMaximumExtent());
  impl_->si->setup();
}

OmplPlanner::~OmplPlanner() = default;

PlanResult OmplPlanner::plan(const geometry::Pose2& start, const geometry::Pose2& goal) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result;
  auto& im = *impl_;
  if (im.checker.collides(start.x, start.y, start.yaw)) {
    result.status = PlanStatus::kStartInCollision;
    return result;
  }
  if (im.checker.collides(goal.x, goal.y, goal.yaw)) {
    result.status = PlanStatus::kGoalInCollision;
    return result;
  }
  ob::ScopedState<ob::SE2StateSpace> s(im.space);
  s->setXY(start.x, start.y);
  s->setYaw(start.yaw);
  ob::ScopedState<ob::SE2StateSpace> g(im.space);
  g->setXY(goal.x, goal.y);
  g->setYaw(goal.yaw);
  auto pdef = std::make_shared<ob::ProblemDefinition>(im.si);
  pdef->setStartAndGoalStates(s, g, im.checker.map().resolution());
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(im.si));
  ob::PlannerPtr planner;
  switch (im.params.type) {
    case OmplPlannerType::kRrtStar:
      planner = std::make_shared<og::RRTstar>(im.si);
      break;
    case OmplPlannerType::kBitStar:
      planner = std::make_shared<og::BITstar>(im.si);
      break;
    case OmplPlannerType::kInformedRrtStar:
      planner = std::make_shared<og::InformedRRTstar>(im.si);
      break;
  }
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerStatus st =
      planner->solve(ob::timedPlannerTerminationCondition(im.params.time_budget_s));
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (st != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
    result.status =
        st == ob::PlannerStatus::TIMEOUT || st == ob::PlannerStatus::APPROXIMATE_SOLUTION
            ? PlanStatus::kTimeout
            : PlanStatus::kNoPath;
    result.message = st.asString();
    return result;
  }
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  const double length = path->length();
  path->interpolate(static_cast<unsigned>(std::ceil(length / im.checker.map().resolution())) + 2);
  for (std::size_t i = 0; i < path->getStateCount(); ++i) {
    const auto* se2 = path->getState(i)->as<ob::SE2StateSpace::StateType>();
    result.path.push_back({se2->getX(), se2->getY(), se2->getYaw(), false, 0.0});
  }
  // Direction of travel from the motion against the heading.
  for (std::size_t i = 1; i < result.path.size(); ++i) {
    auto& p = result.path[i];
    const auto& q = result.path[i - 1];
    p.reverse = (p.x - q.x) * std::cos(q.yaw) + (p.y - q.y) * std::sin(q.yaw) < 0.0;
  }
  if (result.path.size() > 1) result.path[0].reverse = result.path[1].reverse;
  result.status = PlanStatus::kFound;
  result.message = "found";
  return result;
}

}  // namespace we::planning
