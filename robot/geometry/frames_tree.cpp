#include "robot/geometry/frames_tree.hpp"

#include <stdexcept>

namespace we::geometry {

void FramesTree::set_static(const std::string& parent, const std::string& child,
                            const Isometry3& T_parent_child) {
  set_edge(parent, child, T_parent_child, true);
}

void FramesTree::set_dynamic(const std::string& parent, const std::string& child,
                             const Isometry3& T_parent_child) {
  set_edge(parent, child, T_parent_child, false);
}

void FramesTree::set_edge(const std::string& parent, const std::string& child, const Isometry3& T,
                          bool is_static) {
  if (parent.empty() || child.empty() || parent == child) {
    throw std::invalid_argument("frames: bad edge '" + parent + "' -> '" + child + "'");
  }
  if (auto it = edges_.find(child); it != edges_.end()) {
    if (it->second.parent != parent) {
      throw std::invalid_argument("frames: '" + child + "' already has parent '" +
                                  it->second.parent + "', cannot reparent to '" + parent + "'");
    }
    if (it->second.is_static != is_static) {
      throw std::invalid_argument("frames: edge '" + parent + "' -> '" + child +
                                  "' cannot change between static and dynamic");
    }
    it->second.T_parent_child = T;
    return;
  }
  // Walking up from the parent must not reach the child (no cycles).
  for (std::string f = parent;;) {
    if (f == child) {
      throw std::invalid_argument("frames: edge '" + parent + "' -> '" + child + "' makes a cycle");
    }
    auto it = edges_.find(f);
    if (it == edges_.end()) break;
    f = it->second.parent;
  }
  edges_.emplace(child, Edge{parent, T, is_static});
}

bool FramesTree::has_frame(const std::string& frame) const {
  if (edges_.contains(frame)) return true;
  for (const auto& [child, edge] : edges_) {
    if (edge.parent == frame) return true;
  }
  return false;
}

std::pair<std::string, Isometry3> FramesTree::to_root(const std::string& frame) const {
  Isometry3 T_root_frame = Isometry3::Identity();
  std::string f = frame;
  for (auto it = edges_.find(f); it != edges_.end(); it = edges_.find(f)) {
    T_root_frame = it->second.T_parent_child * T_root_frame;
    f = it->second.parent;
  }
  return {f, T_root_frame};
}

std::optional<Isometry3> FramesTree::lookup(const std::string& target,
                                            const std::string& source) const {
  if (!has_frame(target) || !has_frame(source)) return std::nullopt;
  const auto [root_t, T_root_target] = to_root(target);
  const auto [root_s, T_root_source] = to_root(source);
  if (root_t != root_s) return std::nullopt;
  return T_root_target.inverse() * T_root_source;
}

}  // namespace we::geometry
