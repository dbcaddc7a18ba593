#pragma once

#include <memory>

#include "robot/geometry/pose.hpp"

namespace GeographicLib {
class LocalCartesian;
}

namespace we::geometry {

/// A geodetic position on the WGS84 ellipsoid: degrees and metres above the
/// ellipsoid (not above mean sea level).
struct Wgs84 {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;
};

/// The `map` frame: a local ENU tangent plane at the site datum (REP-105).
/// Wraps GeographicLib::LocalCartesian (exact ECEF-based conversion, not a
/// flat-earth approximation).
class LocalTangentPlane {
 public:
  /// Throws std::invalid_argument for a datum outside [-90, 90] x [-180, 180].
  explicit LocalTangentPlane(const Wgs84& datum);
  ~LocalTangentPlane();
  LocalTangentPlane(const LocalTangentPlane& other);
  LocalTangentPlane& operator=(const LocalTangentPlane& other);

  const Wgs84& datum() const { return datum_; }
  /// p_map [m], x east, y north, z up.
  Vec3 to_map(const Wgs84& geo) const;
  Wgs84 to_wgs84(const Vec3& p_map) const;

 private:
  Wgs84 datum_;
  std::unique_ptr<GeographicLib::LocalCartesian> lc_;
};

}  // namespace we::geometry
