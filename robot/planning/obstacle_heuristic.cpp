#include "robot/planning/obstacle_heuristic.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace we::planning {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}

ObstacleHeuristic::ObstacleHeuristic(const mapping::Costmap& map, double cost_penalty)
    : map_(map), cost_penalty_(cost_penalty) {
  w_ = (map.width() + factor_ - 1) / factor_;
  h_ = (map.height() + factor_ - 1) / factor_;
  res_ = map.resolution() * factor_;
  const std::size_t n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
  cost_.assign(n, mapping::kLethalCost);
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      auto& c = cost_[static_cast<std::size_t>(y / factor_) * w_ + x / factor_];
      c = std::min(c, map.cost(x, y));
    }
  }
  g_.assign(n, kInf);
  stamp_.assign(n, 0);
  closed_.assign(n, 0);
}

float ObstacleHeuristic::focus(int cx, int cy) const {
  // Octile distance to the start: consistent with unit-cost 8-connected steps.
  const int dx = std::abs(cx - focus_x_);
  const int dy = std::abs(cy - focus_y_);
  return static_cast<float>((std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy)) * res_);
}

bool ObstacleHeuristic::reset(double goal_x, double goal_y, double start_x, double start_y) {
  ++generation_;
  if (generation_ == 0) {  // wrapped: clear the stamps once
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 1;
  }
  std::fill(closed_.begin(), closed_.end(), 0);
  open_.clear();
  settled_count_ = 0;
  int gx = 0;
  int gy = 0;
  int sx = 0;
  int sy = 0;
  if (!map_.world_to_cell(goal_x, goal_y, gx, gy)) return false;
  if (map_.world_to_cell(start_x, start_y, sx, sy)) {
    focus_x_ = sx / factor_;
    focus_y_ = sy / factor_;
  }
  gx /= factor_;
  gy /= factor_;
  const std::int32_t goal = gy * w_ + gx;
  if (cost_[static_cast<std::size_t>(goal)] >= mapping::kInscribedCost) return false;
  g_[static_cast<std::size_t>(goal)] = 0.0f;
  stamp_[static_cast<std::size_t>(goal)] = generation_;
  open_.push_back({focus(gx, gy), goal});
  return true;
}

void ObstacleHeuristic::expand_until(std::int32_t target) {
  static constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const float diag = static_cast<float>(std::sqrt(2.0));
  while (!open_.empty() && !closed_[static_cast<std::size_t>(target)]) {
    std::pop_heap(open_.begin(), open_.end(), std::greater<>());
    const QueueItem top = open_.back();
    open_.pop_back();
    const auto ci = static_cast<std::size_t>(top.cell);
    if (closed_[ci]) continue;
    closed_[ci] = 1;
    ++settled_count_;
    const int cx = top.cell % w_;
    const int cy = top.cell / w_;
    const float g = g_[ci];
    for (int k = 0; k < 8; ++k) {
      const int nx = cx + kDx[k];
      const int ny = cy + kDy[k];
      if (nx < 0 || ny < 0 || nx >= w_ || ny >= h_) continue;
      const auto ni = static_cast<std::size_t>(ny) * w_ + nx;
      const std::uint8_t c = cost_[ni];
      if (c >= mapping::kInscribedCost || closed_[ni]) continue;
      const float step =
          (k < 4 ? 1.0f : diag) * static_cast<float>(res_) *
          (1.0f + static_cast<float>(cost_penalty_) * c / mapping::kMaxNonObstacleCost);
      const float ng = g + step;
      if (stamp_[ni] != generation_ || ng < g_[ni]) {
        g_[ni] = ng;
        stamp_[ni] = generation_;
        open_.push_back({ng + focus(nx, ny), static_cast<std::int32_t>(ni)});
        std::push_heap(open_.begin(), open_.end(), std::greater<>());
      }
    }
  }
}

double ObstacleHeuristic::at(double x, double y) {
  int cx = 0;
  int cy = 0;
  if (!map_.world_to_cell(x, y, cx, cy)) return std::numeric_limits<double>::infinity();
  const std::int32_t cell = (cy / factor_) * w_ + cx / factor_;
  const auto ci = static_cast<std::size_t>(cell);
  if (!closed_[ci]) {
    if (cost_[ci] >= mapping::kInscribedCost) return std::numeric_limits<double>::infinity();
    expand_until(cell);
    if (!closed_[ci]) return std::numeric_limits<double>::infinity();
  }
  return g_[ci];
}

}  // namespace we::planning
