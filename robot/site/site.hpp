#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robot/geometry/geodesy.hpp"
#include "robot/geometry/polygon.hpp"
#include "robot/geometry/pose.hpp"

namespace we::site {

/// What a no-go polygon holds. `kBoundary` is the other way round: the
/// polygon is the area the robot must stay inside.
enum class NoGoKind { kVegetation, kPond, kCollar, kBoundary, kOther };

std::string_view to_string(NoGoKind kind);
std::optional<NoGoKind> no_go_kind_from_string(std::string_view s);

/// A PVC collar pressed into the peat. Position in `map` [m].
struct Ring {
  std::string name;
  geometry::Vec2 p_map = geometry::Vec2::Zero();
  double collar_height_m = 0.05;   ///< rim height above the ground [m]
  double inner_diameter_m = 0.20;  ///< PVC pipe inner diameter [m]
  double tilt_rad = 0.0;           ///< collar axis tilt from vertical [rad]
  /// Twin only: what the digital twin's soil emits under this collar
  /// (CO2 [umol m-2 s-1], CH4 and N2O [nmol m-2 s-1]). The robot core never
  /// reads these; they are the ground truth the flux estimates are checked against.
  double sim_flux_co2 = 2.0;
  double sim_flux_ch4 = 5.0;
  double sim_flux_n2o = 0.5;
};

struct NoGoZone {
  std::string name;
  NoGoKind kind = NoGoKind::kOther;
  geometry::Polygon polygon;  ///< vertices in `map` [m]
};

/// A vegetation clump is pushed through (it bends, the tracks slip); a post
/// is rigid and stops the robot.
enum class ObstacleKind { kVegetation, kPost };
std::string_view to_string(ObstacleKind kind);
std::optional<ObstacleKind> obstacle_kind_from_string(std::string_view s);

/// An upright obstacle modelled as a vertical cylinder.
struct Obstacle {
  std::string name;
  ObstacleKind kind = ObstacleKind::kVegetation;
  geometry::Vec2 p_map = geometry::Vec2::Zero();  ///< axis position [m]
  double radius_m = 0.15;
  double height_m = 0.6;
};

/// Soft peat and standing water: more track slip and the tracks sink in.
enum class GroundKind { kSoft, kWater };
std::string_view to_string(GroundKind kind);
std::optional<GroundKind> ground_kind_from_string(std::string_view s);

struct GroundZone {
  std::string name;
  GroundKind kind = GroundKind::kSoft;
  geometry::Polygon polygon;  ///< vertices in `map` [m]
  double slip_factor = 2.0;   ///< multiplies every slip term of the ground model (>= 1)
  double sinkage_m = 0.03;    ///< how far the tracks sink below the surface [m]
};

/// Twin only: the physical world beyond what the operator maps. The robot
/// core never reads it (it is not stored in the database); the digital twin
/// builds its terrain, collisions and rendering from it, so an unmapped post
/// is a real hazard in simulation as it would be in the fen.
struct SimWorld {
  std::vector<Obstacle> obstacles;
  std::vector<GroundZone> ground;
  double slope_east = 0.0;   ///< terrain rise per metre towards +x (east) [m/m]
  double slope_north = 0.0;  ///< terrain rise per metre towards +y (north) [m/m]
};

/// A sampling site: the datum of the `map` frame, the rings, the no-go zones,
/// where the robot starts and a scripted demo route used when no mission runs.
struct Site {
  std::string name;
  geometry::Wgs84 datum;
  /// IANA time zone of the site's local clock (schedules, windows), e.g.
  /// "Europe/Copenhagen"; checked against the system tzdata by the reader.
  std::string time_zone = "UTC";
  std::vector<Ring> rings;
  std::vector<NoGoZone> no_go_zones;
  geometry::Pose2 start_pose;              ///< T_map_base at start [m, rad]
  std::vector<geometry::Vec2> demo_route;  ///< closed loop of map waypoints [m]
  SimWorld sim;                            ///< twin only (see SimWorld)

  /// Problems as "field: message (value)"; empty when valid.
  std::vector<std::string> validate() const;
  /// The ring of that name, or null.
  const Ring* find_ring(std::string_view ring_name) const;
  Ring* find_ring(std::string_view ring_name);
};

/// The axis-aligned extent of what the operator maps (zone vertices, rings,
/// demo route, start pose) [m]: {min_x, min_y, max_x, max_y}. The twin-only
/// `sim` section is not included.
std::array<double, 4> extent(const Site& site);

}  // namespace we::site
