#pragma once

#include <map>
#include <optional>
#include <string>

#include "robot/geometry/pose.hpp"

namespace we::geometry {

/// A tree of named frames (REP-105 names: map, odom, base_link, imu, gps_main,
/// gps_aux, camera_target, tcp). Each frame but a root has one parent and the
/// transform T_parent_child. Static edges come from config and never change;
/// dynamic edges (map -> odom, odom -> base_link) are updated by the robot loop.
/// Not thread-safe: it lives on the robot loop.
class FramesTree {
 public:
  /// Adds or replaces a static edge. Throws std::invalid_argument if it would
  /// reparent an existing frame, create a cycle, or overwrite a dynamic edge.
  void set_static(const std::string& parent, const std::string& child,
                  const Isometry3& T_parent_child);
  /// Adds or updates a dynamic edge (same rules; a dynamic edge may be updated).
  void set_dynamic(const std::string& parent, const std::string& child,
                   const Isometry3& T_parent_child);

  bool has_frame(const std::string& frame) const;
  /// T_target_source: maps points in `source` into `target`. Empty when either
  /// frame is unknown or the two are not connected.
  std::optional<Isometry3> lookup(const std::string& target, const std::string& source) const;

 private:
  struct Edge {
    std::string parent;
    Isometry3 T_parent_child;
    bool is_static;
  };
  void set_edge(const std::string& parent, const std::string& child, const Isometry3& T,
                bool is_static);
  /// T_root_frame and the root's name.
  std::pair<std::string, Isometry3> to_root(const std::string& frame) const;

  std::map<std::string, Edge> edges_;  // keyed by child
};

}  // namespace we::geometry
