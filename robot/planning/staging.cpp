#include "robot/planning/staging.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::planning {

std::vector<std::string> StagingParams::validate() const {
  std::vector<std::string> errors;
  auto bad = [&](const char* field, const char* rule, double v) {
    common::fail(errors, field, rule, v);
  };
  if (!(tcp_distance_m > 0.0 && tcp_distance_m < 5.0))
    bad("tcp_distance_m", "must be within (0, 5) m", tcp_distance_m);
  if (!(final_tcp_distance_m >= 0.0 && final_tcp_distance_m < tcp_distance_m)) {
    bad("final_tcp_distance_m", "must be within [0, tcp_distance_m)", final_tcp_distance_m);
  }
  if (headings < 4 || headings > 720) bad("headings", "must be within [4, 720]", headings);
  if (!(approach_step_m > 0.0)) bad("approach_step_m", "must be > 0 m", approach_step_m);
  if (!(heading_weight >= 0.0)) bad("heading_weight", "must be >= 0", heading_weight);
  return errors;
}

std::optional<StagingPose> staging_pose(const geometry::Vec2& ring_map,
                                        const mapping::FootprintChecker& checker,
                                        const StagingParams& params, double preferred_yaw) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument("staging: " + errors.front());
  const auto& map = checker.map();
  std::optional<StagingPose> best;
  double best_score = std::numeric_limits<double>::max();
  for (int k = 0; k < params.headings; ++k) {
    const double yaw =
        2.0 * geometry::kPi * k / params.headings;  // approach heading: facing the ring
    const double c = std::cos(yaw);
    const double s = std::sin(yaw);
    double max_cost = 0.0;
    bool blocked = false;
    for (double d = params.tcp_distance_m; d >= params.final_tcp_distance_m - 1e-9 && !blocked;
         d -= params.approach_step_m) {
      const double bx = ring_map.x() - (params.tcp_offset_x_m + d) * c;
      const double by = ring_map.y() - (params.tcp_offset_x_m + d) * s;
      int cx = 0, cy = 0;
      if (checker.collides(bx, by, yaw) || !map.world_to_cell(bx, by, cx, cy)) {
        blocked = true;
        break;
      }
      max_cost = std::max(max_cost, static_cast<double>(map.cost(cx, cy)));
    }
    if (blocked) continue;
    // Clearance against how far round the ring the robot must go.
    const double score =
        max_cost + params.heading_weight * std::abs(geometry::angle_diff(yaw, preferred_yaw));
    if (score < best_score) {
      best_score = score;
      const double d = params.tcp_offset_x_m + params.tcp_distance_m;
      best = StagingPose{{ring_map.x() - d * c, ring_map.y() - d * s, geometry::wrap_angle(yaw)},
                         max_cost};
    }
  }
  return best;
}

}  // namespace we::planning
