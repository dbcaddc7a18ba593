#include "robot/planning/ompl_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/StateCostIntegralObjective.h>
#include <ompl/base/samplers/InformedStateSampler.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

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
  // OMPL refuses (with an error on the console) a seed once any generator
  // exists; the first call wins.
  static std::once_flag once;
  std::call_once(once, [seed] { ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed)); });
}

namespace {

// The costmap objective: the integral along the path of 1 + p c / 252 (c
// the cost of the cell under the state), by the trapezoid rule over the
// motion's interpolated states, the same sum planning::measure() reports.
class CostmapObjective : public ob::StateCostIntegralObjective {
 public:
  CostmapObjective(const ob::SpaceInformationPtr& si, const mapping::Costmap& map,
                   double cost_penalty)
      : ob::StateCostIntegralObjective(si, /*enableMotionCostInterpolation=*/true),
        map_(map),
        cost_penalty_(cost_penalty) {
    // Each metre costs at least 1, so a curve's length lower-bounds its
    // cost: the Reeds-Shepp distance is an admissible heuristic.
    setCostToGoHeuristic(&ob::goalRegionCostToGo);
  }
  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& pdef,
                                                   unsigned int max_calls) const override;
  ob::Cost stateCost(const ob::State* s) const override {
    const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    int cx = 0, cy = 0;
    const double c = map_.world_to_cell(se2->getX(), se2->getY(), cx, cy) ? map_.cost(cx, cy)
                                                                          : mapping::kLethalCost;
    return ob::Cost(1.0 + cost_penalty_ * c / mapping::kMaxNonObstacleCost);
  }
  ob::Cost motionCostHeuristic(const ob::State* s1, const ob::State* s2) const override {
    return ob::Cost(si_->distance(s1, s2));
  }

 private:
  const mapping::Costmap& map_;
  double cost_penalty_;
};

// Rejection sampling on the objective's admissible heuristic (length from
// the start plus Reeds-Shepp distance to the goal), with a bound on the
// tries. OMPL's RejectionInfSampler and PathLengthDirectInfSampler were both
// seen looping without end under BIT*: BIT* asks for a sample in a cost band
// [c_min, c_max) with an unlimited number of calls, and with a cost that is
// not the length (1 + penalty per metre) the band can lie beyond every
// state's heuristic. Here a band that yields nothing in kMaxTries returns
// false with a uniform sample of the whole space, which stays valid for
// every planner (uniform sampling is what the uninformed planners do).
class BoundedRejectionSampler : public ob::InformedSampler {
 public:
  static constexpr unsigned int kMaxTries = 200;
  BoundedRejectionSampler(const ob::ProblemDefinitionPtr& pdef, unsigned int max_calls)
      : ob::InformedSampler(pdef, max_calls), base_(space_->allocDefaultStateSampler()) {}
  bool sampleUniform(ob::State* s, const ob::Cost& max_cost) override {
    return sample_band(s, opt_->infiniteCost(), max_cost, false);
  }
  bool sampleUniform(ob::State* s, const ob::Cost& min_cost, const ob::Cost& max_cost) override {
    return sample_band(s, min_cost, max_cost, true);
  }
  bool hasInformedMeasure() const override { return false; }
  double getInformedMeasure(const ob::Cost&) const override { return space_->getMeasure(); }

 private:
  bool sample_band(ob::State* s, const ob::Cost& min_cost, const ob::Cost& max_cost, bool has_min) {
    const unsigned int tries = std::min(numIters_, kMaxTries);
    for (unsigned int i = 0; i < tries; ++i) {
      base_->sampleUniform(s);
      const ob::Cost h = heuristicSolnCost(s);
      if (opt_->isCostBetterThan(h, max_cost) && (!has_min || !opt_->isCostBetterThan(h, min_cost)))
        return true;
    }
    base_->sampleUniform(s);
    return false;
  }
  ob::StateSamplerPtr base_;
};

// The motion check of every OMPL planner: the Reeds-Shepp curve cut into
// poses one step apart, the footprint swept between them by
// FootprintChecker::motion_collides (the test Hybrid-A* uses). OMPL's
// discrete validator checks states a fixed fraction of the curve apart in
// Reeds-Shepp distance; in a turn of 0.2 m radius a 5 cm step turns the
// body by 0.25 rad and its corners by more than a cell, so paths it passed
// clipped posts between the checked states.
class SweptMotionValidator : public ob::MotionValidator {
 public:
  SweptMotionValidator(const ob::SpaceInformationPtr& si, const mapping::FootprintChecker& checker,
                       double step_m)
      : ob::MotionValidator(si), checker_(checker), step_m_(step_m) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    std::pair<ob::State*, double> unused{nullptr, 0.0};
    return check(s1, s2, unused);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    return check(s1, s2, last_valid);
  }

 private:
  bool check(const ob::State* s1, const ob::State* s2,
             std::pair<ob::State*, double>& last_valid) const {
    const auto& space = *si_->getStateSpace()->as<ob::ReedsSheppStateSpace>();
    const int n = std::max(1, static_cast<int>(std::ceil(space.distance(s1, s2) / step_m_)));
    ob::ReedsSheppStateSpace::ReedsSheppPath path;
    bool first = true;
    ob::State* tmp = si_->allocState();
    auto pose_at = [&](double t) {
      space.interpolate(s1, s2, t, first, path, tmp);
      const auto* se2 = tmp->as<ob::SE2StateSpace::StateType>();
      return geometry::Pose2{se2->getX(), se2->getY(), se2->getYaw()};
    };
    geometry::Pose2 seg[2] = {pose_at(0.0), {}};
    bool ok = true;
    int i = 1;
    for (; i <= n; ++i) {
      seg[1] = pose_at(static_cast<double>(i) / n);
      if (checker_.motion_collides(seg, true)) {
        ok = false;
        break;
      }
      seg[0] = seg[1];
    }
    if (!ok && last_valid.first != nullptr) {
      last_valid.second = static_cast<double>(i - 1) / n;
      space.interpolate(s1, s2, last_valid.second, first, path, last_valid.first);
    }
    si_->freeState(tmp);
    if (ok) {
      ++valid_;
    } else {
      ++invalid_;
    }
    return ok;
  }
  const mapping::FootprintChecker& checker_;
  double step_m_;
};

ob::InformedSamplerPtr CostmapObjective::allocInformedStateSampler(
    const ob::ProblemDefinitionPtr& pdef, unsigned int max_calls) const {
  return std::make_shared<BoundedRejectionSampler>(pdef, max_calls);
}

}  // namespace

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
  impl_->si->setMotionValidator(
      std::make_shared<SweptMotionValidator>(impl_->si, checker, std::min(map.resolution(), 0.05)));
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
  const auto objective =
      std::make_shared<CostmapObjective>(im.si, im.checker.map(), im.params.cost_penalty);
  pdef->setOptimizationObjective(objective);
  ob::PlannerPtr planner;
  switch (im.params.type) {
    case OmplPlannerType::kRrtStar:
      planner = std::make_shared<og::RRTstar>(im.si);
      break;
    case OmplPlannerType::kBitStar: {
      auto bit = std::make_shared<og::BITstar>(im.si);
      // Debian 12's OMPL 1.5 can prune the goal vertex of the best solution
      // and then crash publishing it (ompl/ompl#949, fixed by #1070 in 1.6;
      // seen here in the benchmark's 1 s runs on the grid). Without pruning it cannot.
      bit->setPruning(false);
      planner = bit;
      break;
    }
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
  result.objective = path->cost(objective).value();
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
