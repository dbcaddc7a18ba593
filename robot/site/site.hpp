#pragma once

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

/// A sampling site: the datum of the `map` frame, the rings, the no-go zones,
/// where the robot starts and a scripted demo route used when no mission runs.
struct Site {
  std::string name;
  geometry::Wgs84 datum;
  std::vector<Ring> rings;
  std::vector<NoGoZone> no_go_zones;
  geometry::Pose2 start_pose;              ///< T_map_base at start [m, rad]
  std::vector<geometry::Vec2> demo_route;  ///< closed loop of map waypoints [m]

  /// Problems as "field: message (value)"; empty when valid.
  std::vector<std::string> validate() const;
};

}  // namespace we::site
