#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/site/site.hpp"
#include "robot/time/clock.hpp"

namespace we::sim {

/// A ground-truth contact: the chassis touched an obstacle or a collar, or
/// entered a no-go zone (or left the boundary).
struct ContactEvent {
  enum class Kind { kCollision, kNoGoEntry };
  Kind kind = Kind::kCollision;
  time::Time stamp{0};
  std::string what;  ///< "post 'fence post'", "collar 'R1'", "pond 'pond'", "boundary 'site'"
};

/// Watches the true chassis rectangle against the twin's world. Each contact
/// counts once, when it begins (a robot resting against a post is one
/// collision, not one per physics step).
class ContactMonitor {
 public:
  /// `length_m` x `width_m` rectangle centred on base_link [m].
  ContactMonitor(const site::Site& world, double length_m, double width_m);

  /// Checks the pose; returns the contacts that began at it. `pressing` is
  /// the post (from blocking()) the chassis is pushing against, if any.
  std::vector<ContactEvent> update(const geometry::Pose2& T_map_base, time::Time stamp,
                                   std::optional<std::size_t> pressing = std::nullopt);
  /// The post the chassis would run into moving from `from` to `to` (one it
  /// does not already overlap at `from`): such a move is blocked. Vegetation
  /// bends and a 5 cm collar is driven over (and damaged); both only count.
  std::optional<std::size_t> blocking(const geometry::Pose2& from, const geometry::Pose2& to) const;

  /// Adds an obstacle that appeared in the world (tests, fault injection).
  void add_obstacle(const site::Obstacle& o);
  int collisions() const { return collisions_; }
  int no_go_entries() const { return no_go_entries_; }

 private:
  struct Circle {
    std::string what;
    geometry::Vec2 c;
    double r;
    bool rigid;
  };
  struct Zone {
    std::string what;
    geometry::Polygon polygon;
    std::array<double, 4> box;  // min x, min y, max x, max y
    bool boundary;
  };
  std::array<geometry::Vec2, 4> corners(const geometry::Pose2& p) const;
  bool touches(const geometry::Pose2& p, const Circle& c) const;
  bool touches(const std::array<geometry::Vec2, 4>& rect, const Zone& z) const;

  double half_length_;
  double half_width_;
  std::vector<Circle> circles_;
  std::vector<Zone> zones_;
  std::vector<bool> circle_contact_;
  std::vector<bool> zone_contact_;
  int collisions_ = 0;
  int no_go_entries_ = 0;
};

}  // namespace we::sim
