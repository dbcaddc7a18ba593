#include "robot/geometry/geodesy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "robot/geometry/angles.hpp"

namespace we::geometry {
namespace {

TEST(LocalTangentPlane, DatumIsTheOrigin) {
  const LocalTangentPlane ltp({56.2295, 9.5810, 62.0});
  const Vec3 p = ltp.to_map({56.2295, 9.5810, 62.0});
  EXPECT_NEAR(p.norm(), 0.0, 1e-9);
}

TEST(LocalTangentPlane, RoundTripsWithinAMicrometreOverASite) {
  const LocalTangentPlane ltp({56.2295, 9.5810, 62.0});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-500.0, 500.0);
  std::uniform_real_distribution<double> z(-5.0, 5.0);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p(xy(rng), xy(rng), z(rng));
    const Vec3 back = ltp.to_map(ltp.to_wgs84(p));
    EXPECT_NEAR((back - p).norm(), 0.0, 1e-6) << "at " << p.transpose();
  }
}

// Independent reference: for small offsets the ENU axes follow the WGS84
// radii of curvature, east = N cos(lat) dlon and north = M dlat, with
// M = a (1 - e^2) / (1 - e^2 sin^2 lat)^1.5 and N = a / sqrt(1 - e^2 sin^2 lat).
TEST(LocalTangentPlane, MatchesWgs84RadiiOfCurvature) {
  const double a = 6378137.0;
  const double f = 1.0 / 298.257223563;
  const double e2 = f * (2 - f);
  const double lat = 56.2295;
  const double s = std::sin(deg_to_rad(lat));
  const double M = a * (1 - e2) / std::pow(1 - e2 * s * s, 1.5);
  const double N = a / std::sqrt(1 - e2 * s * s);
  const LocalTangentPlane ltp({lat, 9.5810, 0.0});

  const double dlat = 1e-4;  // about 11 m
  const Vec3 north = ltp.to_map({lat + dlat, 9.5810, 0.0});
  EXPECT_NEAR(north.y(), M * deg_to_rad(dlat), 1e-3);
  EXPECT_NEAR(north.x(), 0.0, 1e-6);

  const double dlon = 1e-4;
  const Vec3 east = ltp.to_map({lat, 9.5810 + dlon, 0.0});
  EXPECT_NEAR(east.x(), N * std::cos(deg_to_rad(lat)) * deg_to_rad(dlon), 1e-3);
  EXPECT_NEAR(east.y(), 0.0, 1e-3);

  const Vec3 up = ltp.to_map({lat, 9.5810, 10.0});
  EXPECT_NEAR(up.z(), 10.0, 1e-6);
}

// The worked example of GeographicLib's CartConvert(1) manual page:
// `CartConvert -l 33 44 20 <<< "33.3 44.4 6000"` prints 37288.97 33374.29 5783.64.
TEST(LocalTangentPlane, KnownReferencePoint) {
  const LocalTangentPlane ltp({33.0, 44.0, 20.0});
  const Vec3 p = ltp.to_map({33.3, 44.4, 6000.0});
  EXPECT_NEAR(p.x(), 37288.97, 0.01);
  EXPECT_NEAR(p.y(), 33374.29, 0.01);
  EXPECT_NEAR(p.z(), 5783.64, 0.01);
  const Wgs84 back = ltp.to_wgs84(Vec3(37288.97, 33374.29, 5783.64));
  EXPECT_NEAR(back.lat_deg, 33.3, 1e-6);
  EXPECT_NEAR(back.lon_deg, 44.4, 1e-6);
  EXPECT_NEAR(back.alt_m, 6000.0, 0.01);
}

TEST(LocalTangentPlane, RejectsADatumOutOfRange) {
  EXPECT_THROW(LocalTangentPlane({91.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(LocalTangentPlane({0.0, 181.0, 0.0}), std::invalid_argument);
}

TEST(Angles, WrapIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi + 0.1), -kPi + 0.1, 1e-12);
  EXPECT_NEAR(angle_diff(deg_to_rad(350), deg_to_rad(10)), deg_to_rad(-20), 1e-12);
}

}  // namespace
}  // namespace we::geometry
