#include "robot/geometry/geodesy.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <sstream>
#include <stdexcept>

namespace we::geometry {

LocalTangentPlane::LocalTangentPlane(const Wgs84& datum) : datum_(datum) {
  if (!(datum.lat_deg >= -90.0 && datum.lat_deg <= 90.0) ||
      !(datum.lon_deg >= -180.0 && datum.lon_deg <= 180.0)) {
    std::ostringstream msg;
    msg << "geodesy: datum out of range (lat " << datum.lat_deg << ", lon " << datum.lon_deg << ")";
    throw std::invalid_argument(msg.str());
  }
  lc_ = std::make_unique<GeographicLib::LocalCartesian>(datum.lat_deg, datum.lon_deg, datum.alt_m);
}

LocalTangentPlane::~LocalTangentPlane() = default;

LocalTangentPlane::LocalTangentPlane(const LocalTangentPlane& other)
    : datum_(other.datum_), lc_(std::make_unique<GeographicLib::LocalCartesian>(*other.lc_)) {}

LocalTangentPlane& LocalTangentPlane::operator=(const LocalTangentPlane& other) {
  if (this != &other) {
    datum_ = other.datum_;
    lc_ = std::make_unique<GeographicLib::LocalCartesian>(*other.lc_);
  }
  return *this;
}

Vec3 LocalTangentPlane::to_map(const Wgs84& geo) const {
  Vec3 p;
  lc_->Forward(geo.lat_deg, geo.lon_deg, geo.alt_m, p.x(), p.y(), p.z());
  return p;
}

Wgs84 LocalTangentPlane::to_wgs84(const Vec3& p_map) const {
  Wgs84 g;
  lc_->Reverse(p_map.x(), p_map.y(), p_map.z(), g.lat_deg, g.lon_deg, g.alt_m);
  return g;
}

}  // namespace we::geometry
