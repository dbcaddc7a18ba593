#include "robot/planning/hybrid_a_star.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <span>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"
#include "robot/planning/obstacle_heuristic.hpp"
#include "robot/planning/steering_curve.hpp"

namespace we::planning {

std::vector<std::string> HybridAStarParams::validate() const {
  std::vector<std::string> errors;
  auto bad = [&](const char* field, const char* rule, double v) {
    common::fail(errors, field, rule, v);
  };
  if (angle_bins < 8 || angle_bins > 360) bad("angle_bins", "must be within [8, 360]", angle_bins);
  if (!(min_turning_radius_m > 0.0 && min_turning_radius_m < 50.0)) {
    bad("min_turning_radius_m", "must be within (0, 50) m", min_turning_radius_m);
  }
  if (!(cost_penalty >= 0.0)) bad("cost_penalty", "must be >= 0", cost_penalty);
  if (!(reverse_penalty >= 1.0)) bad("reverse_penalty", "must be >= 1", reverse_penalty);
  if (!(non_straight_penalty >= 1.0))
    bad("non_straight_penalty", "must be >= 1", non_straight_penalty);
  if (!(change_penalty >= 0.0)) bad("change_penalty", "must be >= 0", change_penalty);
  if (!(retrospective_penalty >= 0.0 && retrospective_penalty < 0.5)) {
    bad("retrospective_penalty", "must be within [0, 0.5)", retrospective_penalty);
  }
  if (max_iterations < 1) bad("max_iterations", "must be >= 1", max_iterations);
  if (!(max_planning_time_s > 0.0))
    bad("max_planning_time_s", "must be > 0 s", max_planning_time_s);
  if (!(analytic_expansion_ratio > 0.0))
    bad("analytic_expansion_ratio", "must be > 0", analytic_expansion_ratio);
  if (!(analytic_expansion_max_length_m > 0.0)) {
    bad("analytic_expansion_max_length_m", "must be > 0 m", analytic_expansion_max_length_m);
  }
  if (!(lookup_table_half_window_m > 0.0 && lookup_table_half_window_m <= 10.0)) {
    bad("lookup_table_half_window_m", "must be within (0, 10] m", lookup_table_half_window_m);
  }
  if (!(goal_tolerance_m >= 0.0)) bad("goal_tolerance_m", "must be >= 0 m", goal_tolerance_m);
  if (!(footprint_margin_m >= 0.0 && footprint_margin_m < 0.5)) {
    bad("footprint_margin_m", "must be within [0, 0.5) m", footprint_margin_m);
  }
  if (relax_after_iterations < 0)
    bad("relax_after_iterations", "must be >= 0", relax_after_iterations);
  if (!(relaxed_heuristic_weight >= 1.0 && relaxed_heuristic_weight <= 5.0)) {
    bad("relaxed_heuristic_weight", "must be within [1, 5]", relaxed_heuristic_weight);
  }
  return errors;
}

namespace {

constexpr int kMotions = 6;      // forward straight/left/right, reverse straight/left/right
constexpr int kMaxSamples = 72;  // poses per primitive (an arc has one per bin it turns)
bool is_reverse(int motion) { return motion >= 3; }
bool is_straight(int motion) { return motion % 3 == 0; }

struct Node {
  float x;
  float y;
  float g;
  float h;
  std::int32_t parent;
  std::int16_t bin;
  std::int8_t motion;  // how this node was reached; -1 for the start
  bool closed;
};

// Open addressing with linear probing from a 64-bit key (cell * bins + bin)
// to a node index. std::unordered_map allocates a list node per entry, which
// dominated the search time; this keeps one flat array.
class NodeMap {
 public:
  void clear(std::size_t expected) {
    std::size_t cap = 1024;
    while (cap < expected * 2) cap <<= 1;
    keys_.assign(cap, kEmpty);
    values_.assign(cap, -1);
    size_ = 0;
  }
  std::int32_t* find_or_insert(std::uint64_t key, bool& inserted) {
    if ((size_ + 1) * 2 > keys_.size()) grow();
    std::size_t i = hash(key) & (keys_.size() - 1);
    while (keys_[i] != kEmpty && keys_[i] != key) i = (i + 1) & (keys_.size() - 1);
    inserted = keys_[i] == kEmpty;
    if (inserted) {
      keys_[i] = key;
      ++size_;
    }
    return &values_[i];
  }

 private:
  static constexpr std::uint64_t kEmpty = std::numeric_limits<std::uint64_t>::max();
  static std::size_t hash(std::uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return static_cast<std::size_t>(k);
  }
  void grow() {
    std::vector<std::uint64_t> old_keys = std::move(keys_);
    std::vector<std::int32_t> old_values = std::move(values_);
    keys_.assign(old_keys.size() * 2, kEmpty);
    values_.assign(old_keys.size() * 2, -1);
    size_ = 0;
    for (std::size_t j = 0; j < old_keys.size(); ++j) {
      if (old_keys[j] == kEmpty) continue;
      bool ins = false;
      *find_or_insert(old_keys[j], ins) = old_values[j];
    }
  }
  std::vector<std::uint64_t> keys_;
  std::vector<std::int32_t> values_;
  std::size_t size_ = 0;
};

struct OpenItem {
  float f;
  std::int32_t node;
  bool operator>(const OpenItem& o) const { return f > o.f || (f == o.f && node > o.node); }
};

}  // namespace

struct HybridAStar::Impl {
  Impl(const mapping::Costmap& map, const HybridAStarParams& p,
       const mapping::FootprintChecker& checker)
      : obstacle(map, p.cost_penalty),
        // Forward only: the analytic shot and the distance heuristic are Dubins.
        curve(p.allow_reverse ? CurveKind::kReedsShepp : CurveKind::kDubins,
              p.min_turning_radius_m),
        table(p.allow_reverse ? CurveKind::kReedsShepp : CurveKind::kDubins, p.min_turning_radius_m,
              p.lookup_table_half_window_m, map.resolution() * 2.0, p.angle_bins) {
    const double res = map.resolution();
    const double r = p.min_turning_radius_m;
    const double bin_size = 2.0 * geometry::kPi / p.angle_bins;
    // Shortest arc whose chord leaves the cell (at least sqrt(2) cells),
    // rounded up to whole heading bins so every expansion lands on a bin.
    const double raw = 2.0 * std::asin(std::min(1.0, std::sqrt(2.0) * res / (2.0 * r)));
    bins_per_turn = std::max(1, static_cast<int>(std::ceil(raw / bin_size - 1e-9)));
    const double dtheta = bins_per_turn * bin_size;
    arc_length = r * dtheta;
    straight_length = std::max(2.0 * r * std::sin(0.5 * dtheta), std::sqrt(2.0) * res);
    // Displacements in the robot frame: (dx, dy, dbins, length).
    const double ax = r * std::sin(dtheta);
    const double ay = r * (1.0 - std::cos(dtheta));
    const double local[kMotions][3] = {
        {straight_length, 0.0, 0},  {ax, ay, 1.0},   {ax, -ay, -1.0},
        {-straight_length, 0.0, 0}, {-ax, ay, -1.0}, {-ax, -ay, 1.0},
    };
    motions.resize(static_cast<std::size_t>(p.angle_bins) * kMotions);
    for (int b = 0; b < p.angle_bins; ++b) {
      const double th = b * bin_size;
      const double c = std::cos(th);
      const double s = std::sin(th);
      for (int m = 0; m < kMotions; ++m) {
        auto& mo = motions[static_cast<std::size_t>(b) * kMotions + m];
        mo.dx = c * local[m][0] - s * local[m][1];
        mo.dy = s * local[m][0] + c * local[m][1];
        const int db = static_cast<int>(local[m][2]) * bins_per_turn;
        mo.bin = ((b + db) % p.angle_bins + p.angle_bins) % p.angle_bins;
        mo.length = is_straight(m) ? straight_length : arc_length;
        // Poses along the primitive for the swept-footprint check: every
        // heading bin of an arc (5 deg), the middle and end of a straight.
        mo.first_sample = samples.size();
        const int n = is_straight(m) ? 2 : std::min(bins_per_turn, kMaxSamples);
        const double sign = is_reverse(m) ? -1.0 : 1.0;
        for (int k = 1; k <= n; ++k) {
          const double f = static_cast<double>(k) / n;
          double lx = 0.0, ly = 0.0, dyaw = 0.0;
          if (is_straight(m)) {
            lx = sign * straight_length * f;
          } else {
            const double phi = dtheta * f;
            const double turn = (m % 3 == 1) ? 1.0 : -1.0;  // left or right
            lx = sign * r * std::sin(phi);
            ly = turn * r * (1.0 - std::cos(phi));
            dyaw = sign * turn * phi;
          }
          samples.push_back({c * lx - s * ly, s * lx + c * ly, th + dyaw});
        }
        mo.samples = n;
        std::vector<geometry::Pose2> sweep{{0.0, 0.0, th}};
        for (int k = 0; k < n; ++k) sweep.push_back(samples[mo.first_sample + k]);
        mo.travel = checker.travel(sweep);
      }
    }
  }

  struct Motion {
    double dx;
    double dy;
    int bin;
    double length;
    std::size_t first_sample;  // into samples
    int samples;
    double travel;  // the farthest any point of the body moves along it [m]
  };
  ObstacleHeuristic obstacle;
  SteeringCurve curve;
  DistanceTable table;
  std::vector<Motion> motions;
  /// Displacement and heading of each primitive's intermediate poses from
  /// its parent (the heading absolute), per heading bin.
  std::vector<geometry::Pose2> samples;
  int bins_per_turn = 1;
  double arc_length = 0.0;
  double straight_length = 0.0;
  std::vector<Node> nodes;
  NodeMap index;
  std::vector<OpenItem> open;
  std::vector<geometry::Pose2> shot_poses;
};

HybridAStar::HybridAStar(const mapping::Costmap& map, const HybridAStarParams& params)
    : map_(map),
      params_(params),
      checker_(map, params.angle_bins,
               params.footprint_margin_m >= 0.0 && params.footprint_margin_m < 1.0
                   ? params.footprint_margin_m
                   : 0.0),
      base_checker_(map, params.angle_bins),
      strict_checker_(map, params.angle_bins, -0.5 * map.resolution()) {
  auto errors = params.validate();
  if (params.min_turning_radius_m < map.resolution()) {
    errors.push_back("min_turning_radius_m: must be at least one cell (" +
                     std::to_string(map.resolution()) + " m)");
  }
  if (!errors.empty()) throw std::invalid_argument(common::join_errors("hybrid A*", errors));
  impl_ = std::make_unique<Impl>(map, params, checker_);
}

HybridAStar::~HybridAStar() = default;

PlanResult HybridAStar::plan(const geometry::Pose2& start, const geometry::Pose2& goal,
                             const std::atomic<bool>* cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result;
  auto finish = [&](PlanStatus st, std::string msg) {
    result.status = st;
    result.message = std::move(msg);
    result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  };
  auto& im = *impl_;
  const int bins = params_.angle_bins;
  const double bin_size = 2.0 * geometry::kPi / bins;

  // A robot that stopped within half a cell of an obstacle (the padding)
  // may still leave: near the start it is held to the strict test.
  const bool start_near_contact = base_checker_.collides(start.x, start.y, start.yaw);
  if (start_near_contact && strict_checker_.collides(start.x, start.y, start.yaw)) {
    return finish(PlanStatus::kStartInCollision, "the start pose collides or is outside the map");
  }
  if (base_checker_.collides(goal.x, goal.y, goal.yaw)) {
    return finish(PlanStatus::kGoalInCollision, "the goal pose collides or is outside the map");
  }
  // A start or goal closer to an obstacle than the margin (a robot that
  // stopped near one, a goal given beside one) is left or reached with the
  // margin relaxed within kMarginEscape of it; everywhere else the plan
  // keeps the margin.
  constexpr double kMarginEscape = 0.3;  // [m]
  // The search starts on the nearest heading bin: the turn there is part of the path.
  const int start_bin = checker_.bin_of(start.yaw);
  const geometry::Pose2 start_turn[2] = {start, {start.x, start.y, start_bin * bin_size}};
  const bool start_in_margin = checker_.motion_collides(start_turn, false);
  const bool goal_in_margin = checker_.collides(goal.x, goal.y, goal.yaw);
  auto checker_at = [&](double x, double y) -> const mapping::FootprintChecker& {
    if (start_in_margin && std::hypot(x - start.x, y - start.y) < kMarginEscape)
      return start_near_contact ? strict_checker_ : base_checker_;
    if (goal_in_margin && std::hypot(x - goal.x, y - goal.y) < kMarginEscape) return base_checker_;
    return checker_;
  };
  int sx = 0, sy = 0, gx = 0, gy = 0;
  map_.world_to_cell(start.x, start.y, sx, sy);
  map_.world_to_cell(goal.x, goal.y, gx, gy);
  // Connected free space is labelled with the costmap: an unreachable goal
  // is known at once, not after exhausting the search.
  if (map_.component(sx, sy) != map_.component(gx, gy)) {
    return finish(PlanStatus::kNoPath, "start and goal are in regions that do not connect");
  }
  if (!im.obstacle.reset(goal.x, goal.y, start.x, start.y)) {
    return finish(PlanStatus::kGoalInCollision, "the goal cell is blocked");
  }
  const int goal_bin = checker_.bin_of(goal.yaw);
  const double cg = std::cos(-goal.yaw);
  const double sg = std::sin(-goal.yaw);
  auto heuristic = [&](double x, double y, int bin) {
    const double h2d = im.obstacle.at(x, y);
    const double dx = x - goal.x;
    const double dy = y - goal.y;
    const double hrs = im.table.lookup(cg * dx - sg * dy, sg * dx + cg * dy, bin - goal_bin);
    return std::max(h2d, hrs);
  };

  im.nodes.clear();
  im.open.clear();
  im.index.clear(4096);
  if ((start_near_contact ? strict_checker_ : base_checker_).motion_collides(start_turn, true)) {
    return finish(PlanStatus::kStartInCollision, "turning the start onto its heading bin collides");
  }
  auto key_of = [&](int cx, int cy, int bin) {
    return (static_cast<std::uint64_t>(map_.index(cx, cy)) * static_cast<std::uint64_t>(bins)) +
           static_cast<std::uint64_t>(bin);
  };
  {
    bool ins = false;
    *im.index.find_or_insert(key_of(sx, sy, start_bin), ins) = 0;
    const auto h0 = static_cast<float>(heuristic(start.x, start.y, start_bin));
    im.nodes.push_back({static_cast<float>(start.x), static_cast<float>(start.y), 0.0f, h0, -1,
                        static_cast<std::int16_t>(start_bin), -1, false});
    im.open.push_back({h0, 0});
  }

  // Poses along one primitive from its parent pose, at fraction t in (0, 1]:
  // the exact straight segment or arc, so the path keeps the turning radius.
  const double r_turn = params_.min_turning_radius_m;
  const double dtheta = im.bins_per_turn * bin_size;
  auto along = [&](const Node& from, int motion, double t, bool rev) {
    const double th = from.bin * bin_size;
    double lx = 0.0, ly = 0.0, dyaw = 0.0;
    const double phi = dtheta * t;
    const double sign = is_reverse(motion) ? -1.0 : 1.0;
    switch (motion % 3) {
      case 0:
        lx = sign * im.straight_length * t;
        break;
      case 1:
        lx = sign * r_turn * std::sin(phi);
        ly = r_turn * (1.0 - std::cos(phi));
        dyaw = sign * phi;
        break;
      default:
        lx = sign * r_turn * std::sin(phi);
        ly = -r_turn * (1.0 - std::cos(phi));
        dyaw = -sign * phi;
        break;
    }
    return PathPose{from.x + std::cos(th) * lx - std::sin(th) * ly,
                    from.y + std::sin(th) * lx + std::cos(th) * ly, geometry::wrap_angle(th + dyaw),
                    rev, 0.0};
  };
  auto reconstruct = [&](std::int32_t last, const Path& tail) {
    std::vector<std::int32_t> chain;
    for (std::int32_t n = last; n >= 0; n = im.nodes[static_cast<std::size_t>(n)].parent)
      chain.push_back(n);
    std::reverse(chain.begin(), chain.end());
    Path path;
    path.push_back({start.x, start.y, start.yaw, false, 0.0});
    constexpr int kSamplesPerPrimitive = 4;
    for (std::size_t i = 1; i < chain.size(); ++i) {
      const Node& parent = im.nodes[static_cast<std::size_t>(chain[i - 1])];
      const Node& nd = im.nodes[static_cast<std::size_t>(chain[i])];
      for (int k = 1; k <= kSamplesPerPrimitive; ++k) {
        path.push_back(along(parent, nd.motion, static_cast<double>(k) / kSamplesPerPrimitive,
                             is_reverse(nd.motion)));
      }
    }
    if (path.size() > 1) path.front().reverse = path[1].reverse;
    path.insert(path.end(), tail.begin(), tail.end());
    if (tail.empty()) {
      path.push_back({goal.x, goal.y, goal.yaw, path.back().reverse, 0.0});
    } else {
      path.back().x = goal.x;
      path.back().y = goal.y;
      path.back().yaw = goal.yaw;
    }
    return path;
  };

  const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(params_.max_planning_time_s));
  const double res = map_.resolution();
  int countdown = 0;
  int iterations = 0;
  const auto& costs = map_.costs();
  const int motions_used = params_.allow_reverse ? kMotions : 3;
  double weight = 1.0;
  while (!im.open.empty()) {
    std::pop_heap(im.open.begin(), im.open.end(), std::greater<>());
    const OpenItem top = im.open.back();
    im.open.pop_back();
    Node cur = im.nodes[static_cast<std::size_t>(top.node)];
    if (cur.closed) continue;
    im.nodes[static_cast<std::size_t>(top.node)].closed = true;
    result.iterations = ++iterations;
    if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) {
      return finish(PlanStatus::kCancelled, "cancelled");
    }
    if ((iterations & 255) == 0 && std::chrono::steady_clock::now() > deadline) {
      return finish(PlanStatus::kTimeout,
                    "no path within " + std::to_string(params_.max_planning_time_s) + " s");
    }
    if (iterations == params_.relax_after_iterations && weight < params_.relaxed_heuristic_weight) {
      // A long search: weight the heuristic from here on and re-key the open list.
      weight = params_.relaxed_heuristic_weight;
      for (auto& item : im.open) {
        const Node& n = im.nodes[static_cast<std::size_t>(item.node)];
        item.f = static_cast<float>(n.g + weight * n.h);
      }
      std::make_heap(im.open.begin(), im.open.end(), std::greater<>());
    }
    if (iterations > params_.max_iterations) {
      return finish(PlanStatus::kIterationLimit,
                    "no path within " + std::to_string(params_.max_iterations) + " expansions");
    }

    // Reached the goal cell with the goal heading (or within tolerance).
    int cx = 0, cy = 0;
    map_.world_to_cell(cur.x, cur.y, cx, cy);
    const double to_goal = std::hypot(cur.x - goal.x, cur.y - goal.y);
    if (cur.bin == goal_bin && ((cx == gx && cy == gy) || to_goal <= params_.goal_tolerance_m)) {
      // The path ends on the exact goal: the last small move there is checked too.
      const geometry::Pose2 snap[2] = {{cur.x, cur.y, cur.bin * bin_size}, goal};
      if (!checker_at(cur.x, cur.y).motion_collides(snap, true)) {
        result.path = reconstruct(top.node, {});
        return finish(PlanStatus::kFound, "found");
      }
    }

    // Analytic expansion: a collision-free Reeds-Shepp (Dubins without
    // reverse) shot to the goal, tried more often as the heuristic says the
    // goal is nearer; the body's whole sweep along it is checked.
    if (--countdown <= 0) {
      countdown = std::max(1, static_cast<int>(cur.h / res / params_.analytic_expansion_ratio));
      const geometry::Pose2 from{cur.x, cur.y, cur.bin * bin_size};
      if (to_goal <= params_.analytic_expansion_max_length_m &&
          im.curve.distance(from, goal) <= params_.analytic_expansion_max_length_m) {
        Path shot = im.curve.sample(from, goal, 0.25 * res);
        std::vector<geometry::Pose2>& poses = im.shot_poses;
        poses.assign(1, from);
        for (const auto& p : shot) poses.push_back({p.x, p.y, p.yaw});
        const auto& shot_checker = goal_in_margin ? base_checker_ : checker_at(cur.x, cur.y);
        if (!shot_checker.motion_collides(poses, true)) {
          result.path = reconstruct(top.node, shot);
          return finish(PlanStatus::kFound, "found");
        }
      }
    }

    geometry::Pose2 sweep[kMaxSamples + 1];
    sweep[0] = {cur.x, cur.y, cur.bin * bin_size};
    // How far the body may move from this node and stay free, for every primitive at once.
    const auto& chk = checker_at(cur.x, cur.y);
    const double free_here = chk.free_travel(sweep[0]);
    for (int m = 0; m < motions_used; ++m) {
      const auto& mo = im.motions[static_cast<std::size_t>(cur.bin) * kMotions + m];
      const double nx = cur.x + mo.dx;
      const double ny = cur.y + mo.dy;
      int ncx = 0, ncy = 0;
      if (!map_.world_to_cell(nx, ny, ncx, ncy)) continue;
      // The footprint swept along the primitive, not only its end pose: a
      // 25 deg turn of the body reaches well outside both end footprints.
      if (mo.travel >= free_here) {
        for (int k = 0; k < mo.samples; ++k) {
          const auto& d = im.samples[mo.first_sample + static_cast<std::size_t>(k)];
          sweep[k + 1] = {cur.x + d.x, cur.y + d.y, d.yaw};
        }
        if (chk.motion_collides(std::span(sweep, static_cast<std::size_t>(mo.samples) + 1), true,
                                free_here))
          continue;
      }
      const double c =
          costs[map_.index(ncx, ncy)] / static_cast<double>(mapping::kMaxNonObstacleCost);
      // Smac's traversal cost, plus the change penalty on a change of gear.
      double mult = 1.0;
      const int parent_motion = cur.motion < 0 ? m : cur.motion;
      if (!is_straight(m)) {
        mult = (m == parent_motion) ? params_.non_straight_penalty
                                    : params_.non_straight_penalty + params_.change_penalty;
      }
      if (is_reverse(m)) mult *= params_.reverse_penalty;
      if (is_reverse(m) != is_reverse(parent_motion)) mult *= 1.0 + params_.change_penalty;
      const double ng =
          cur.g +
          mo.length * (1.0 - params_.retrospective_penalty + params_.cost_penalty * c) * mult;

      bool inserted = false;
      std::int32_t* slot = im.index.find_or_insert(key_of(ncx, ncy, mo.bin), inserted);
      if (inserted) {
        *slot = static_cast<std::int32_t>(im.nodes.size());
        im.nodes.push_back({static_cast<float>(nx), static_cast<float>(ny),
                            std::numeric_limits<float>::infinity(), 0.0f, top.node,
                            static_cast<std::int16_t>(mo.bin), static_cast<std::int8_t>(m), false});
      }
      Node& child = im.nodes[static_cast<std::size_t>(*slot)];
      if (child.closed || ng >= child.g) continue;
      const double h = heuristic(nx, ny, mo.bin);
      if (!std::isfinite(h)) continue;
      child.x = static_cast<float>(nx);
      child.y = static_cast<float>(ny);
      child.g = static_cast<float>(ng);
      child.h = static_cast<float>(h);
      child.parent = top.node;
      child.motion = static_cast<std::int8_t>(m);
      im.open.push_back({static_cast<float>(ng + weight * h), *slot});
      std::push_heap(im.open.begin(), im.open.end(), std::greater<>());
    }
  }
  return finish(PlanStatus::kNoPath, "search space exhausted");
}

}  // namespace we::planning
