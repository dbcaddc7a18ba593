#pragma once

#include <cstdint>
#include <vector>

#include "robot/mapping/costmap.hpp"

namespace we::planning {

/// The 2D obstacle-aware part of the Hybrid-A* heuristic (Smac's obstacle
/// heuristic): cost-aware 8-connected distance to the goal on a 2x
/// downsampled costmap, each step costing length x (1 + cost_penalty x
/// cost / 252), cells at or above the inscribed cost blocked. Computed as a
/// Reverse Resumable A* (Silver 2005): an A* from the goal towards the start
/// that is resumed on demand, so only cells the search actually asks about
/// are settled instead of the whole map.
class ObstacleHeuristic {
 public:
  ObstacleHeuristic(const mapping::Costmap& map, double cost_penalty);

  /// Starts a new goal; `start_x/y` focus the search. Returns false if the
  /// goal cell is blocked.
  bool reset(double goal_x, double goal_y, double start_x, double start_y);
  /// Heuristic value [m] at a map point; +inf when unreachable.
  double at(double x, double y);
  std::size_t settled() const { return settled_count_; }

 private:
  struct QueueItem {
    float f;
    std::int32_t cell;
    bool operator>(const QueueItem& o) const { return f > o.f; }
  };
  float focus(int cx, int cy) const;
  void expand_until(std::int32_t cell);

  const mapping::Costmap& map_;
  double cost_penalty_;
  int factor_ = 2;
  int w_ = 0;
  int h_ = 0;
  double res_ = 0.0;
  std::vector<std::uint8_t> cost_;  // downsampled: min of the fine cells (optimistic, admissible)
  std::vector<float> g_;
  std::vector<std::uint32_t> stamp_;  // g_ is valid when stamp_ == generation_
  std::vector<std::uint8_t> closed_;
  std::uint32_t generation_ = 0;
  std::vector<QueueItem> open_;
  int focus_x_ = 0;
  int focus_y_ = 0;
  std::size_t settled_count_ = 0;
};

}  // namespace we::planning
