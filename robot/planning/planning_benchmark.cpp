#include "robot/planning/planning_benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "robot/common/stats.hpp"
#include "robot/geometry/angles.hpp"
#include "robot/planning/ompl_planner.hpp"

namespace we::planning {

namespace {

using common::quantile;

struct Samples {
  std::vector<double> time_ms, length, cost;
  std::vector<double> cost_per_pair;  // NaN where the planner failed
  double min_clearance = std::numeric_limits<double>::max();
  int successes = 0;
  int runs = 0;
  void add(const PlanResult& r, const PathMetrics& m) {
    ++runs;
    time_ms.push_back(r.time_s * 1e3);
    cost_per_pair.push_back(r.ok() ? m.cost : std::numeric_limits<double>::quiet_NaN());
    if (!r.ok()) return;
    ++successes;
    length.push_back(m.length_m);
    cost.push_back(m.cost);
    min_clearance = std::min(min_clearance, m.min_clearance_m);
  }
  PlannerRow row(const std::string& name, double budget) const {
    PlannerRow r;
    r.name = name;
    r.budget_s = budget;
    r.runs = runs;
    r.successes = successes;
    r.time_ms_median = quantile(time_ms, 0.5);
    r.time_ms_p95 = quantile(time_ms, 0.95);
    r.length_m_median = quantile(length, 0.5);
    r.cost_median = quantile(cost, 0.5);
    r.min_clearance_m = successes > 0 ? min_clearance : std::numeric_limits<double>::quiet_NaN();
    return r;
  }
};

std::string describe(const PlannerRow& r) {
  std::ostringstream m;
  m << r.name << ": " << r.successes << "/" << r.runs << " found, median " << r.time_ms_median
    << " ms";
  return m.str();
}

}  // namespace

std::vector<std::pair<geometry::Pose2, geometry::Pose2>> sample_pairs(
    const mapping::FootprintChecker& checker, int count, double min_distance_m,
    std::uint64_t seed) {
  const auto& map = checker.map();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(map.origin_x(),
                                            map.origin_x() + map.width() * map.resolution());
  std::uniform_real_distribution<double> uy(map.origin_y(),
                                            map.origin_y() + map.height() * map.resolution());
  std::uniform_real_distribution<double> uyaw(-geometry::kPi, geometry::kPi);
  auto random_pose = [&](geometry::Pose2& p) {
    for (int tries = 0; tries < 100000; ++tries) {
      p = {ux(rng), uy(rng), uyaw(rng)};
      // Poses where every heading is free (as Nav2's benchmark keeps to
      // low-cost cells): a robot parked there can turn and leave.
      int cx = 0, cy = 0;
      if (map.world_to_cell(p.x, p.y, cx, cy) && map.cost(cx, cy) < map.possibly_inscribed_cost() &&
          !checker.collides(p.x, p.y, p.yaw)) {
        return true;
      }
    }
    return false;
  };
  std::vector<std::pair<geometry::Pose2, geometry::Pose2>> pairs;
  for (int tries = 0; static_cast<int>(pairs.size()) < count && tries < 100000; ++tries) {
    geometry::Pose2 a, b;
    if (!random_pose(a) || !random_pose(b)) break;
    if (std::hypot(a.x - b.x, a.y - b.y) < min_distance_m) continue;
    int ax = 0, ay = 0, bx = 0, by = 0;
    map.world_to_cell(a.x, a.y, ax, ay);
    map.world_to_cell(b.x, b.y, bx, by);
    if (map.component(ax, ay) != map.component(bx, by)) continue;
    pairs.emplace_back(a, b);
  }
  return pairs;
}

std::vector<MapRow> run_planning_benchmark(
    const std::vector<BenchmarkMap>& maps, const PlanningBenchmarkOptions& opt,
    const std::function<void(const std::string&)>& progress) {
  std::vector<MapRow> out;
  for (const auto& bm : maps) {
    MapRow row;
    row.name = bm.name;
    auto map = mapping::Costmap::from_site(bm.site, opt.costmap, opt.footprint);
    row.width_cells = map.width();
    row.height_cells = map.height();
    const auto t0 = std::chrono::steady_clock::now();
    map.inflate();
    row.inflate_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    HybridAStar hybrid(map, opt.hybrid);
    const auto pairs = sample_pairs(hybrid.checker(), opt.pairs, bm.min_pair_distance_m, opt.seed);
    Samples hs;
    for (const auto& [start, goal] : pairs) {
      const auto t1 = std::chrono::steady_clock::now();
      PlanResult r = hybrid.plan(start, goal);
      if (r.ok())
        r.path = smooth(r.path, hybrid.checker(), opt.hybrid.min_turning_radius_m, opt.smoother);
      r.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      hs.add(r, measure(r.path, hybrid.base_checker(), opt.hybrid.cost_penalty));
    }
    row.planners.push_back(hs.row("hybrid_astar", 0.0));
    row.planners.back().hybrid_cost_median_same_pairs = row.planners.back().cost_median;
    if (progress) progress(bm.name + " " + describe(row.planners.back()));

    if (opt.run_ompl) {
      const double scaled =
          std::max(0.001, row.planners.front().time_ms_median * 1e-3 * opt.ompl_time_factor);
      for (double budget : {scaled, opt.ompl_fixed_budget_s}) {
        for (auto type : {OmplPlannerType::kRrtStar, OmplPlannerType::kBitStar,
                          OmplPlannerType::kInformedRrtStar}) {
          OmplPlanner ompl(hybrid.checker(), {type, budget, opt.hybrid.min_turning_radius_m,
                                              opt.hybrid.cost_penalty});
          Samples os;
          for (const auto& [start, goal] : pairs) {
            PlanResult r = ompl.plan(start, goal);
            if (r.ok()) r.path = resample(r.path, opt.smoother.spacing_m);
            os.add(r, measure(r.path, hybrid.base_checker(), opt.hybrid.cost_penalty));
          }
          std::ostringstream name;
          name << to_string(type) << "@";
          if (budget == scaled) {
            name << opt.ompl_time_factor << "x";
          } else {
            name << opt.ompl_fixed_budget_s << "s";
          }
          row.planners.push_back(os.row(name.str(), budget));
          std::vector<double> same;
          for (std::size_t i = 0; i < os.cost_per_pair.size(); ++i) {
            if (std::isfinite(os.cost_per_pair[i]) && std::isfinite(hs.cost_per_pair[i]))
              same.push_back(hs.cost_per_pair[i]);
          }
          row.planners.back().hybrid_cost_median_same_pairs = quantile(same, 0.5);
          if (progress) progress(bm.name + " " + describe(row.planners.back()));
        }
      }
    }
    out.push_back(std::move(row));
  }
  return out;
}

}  // namespace we::planning
