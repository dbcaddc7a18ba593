#include "robot/sim/site_generator.hpp"

#include <cmath>
#include <random>

#include "robot/geometry/angles.hpp"

namespace we::sim {

namespace {

geometry::Polygon blob(std::mt19937_64& rng, const geometry::Vec2& c, double radius) {
  std::uniform_int_distribution<int> nverts(6, 11);
  std::uniform_real_distribution<double> jitter(0.65, 1.0);
  const int n = nverts(rng);
  geometry::Polygon poly;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * geometry::kPi * i / n;
    const double r = radius * jitter(rng);
    poly.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  return poly;
}

}  // namespace

site::Site generate_wetland_site(const WetlandSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> pos(2.0, spec.size_m - 2.0);
  site::Site s;
  s.name = "wetland_" + std::to_string(static_cast<int>(spec.size_m)) + "m_seed" +
           std::to_string(spec.seed);
  s.datum = {56.2295, 9.5810, 62.0};
  s.no_go_zones.push_back(
      {"boundary",
       site::NoGoKind::kBoundary,
       {{0.0, 0.0}, {spec.size_m, 0.0}, {spec.size_m, spec.size_m}, {0.0, spec.size_m}}});
  struct Disc {
    geometry::Vec2 c;
    double r;
  };
  std::vector<Disc> taken;
  std::uniform_real_distribution<double> pond_r(2.0, 6.0);
  for (int i = 0; i < spec.ponds; ++i) {
    const geometry::Vec2 c(pos(rng), pos(rng));
    const double r = pond_r(rng);
    s.no_go_zones.push_back(
        {"pond " + std::to_string(i + 1), site::NoGoKind::kPond, blob(rng, c, r)});
    taken.push_back({c, r});
  }
  std::uniform_real_distribution<double> clump_r(0.3, 1.5);
  for (int i = 0; i < spec.vegetation_clumps; ++i) {
    const geometry::Vec2 c(pos(rng), pos(rng));
    const double r = clump_r(rng);
    s.no_go_zones.push_back(
        {"clump " + std::to_string(i + 1), site::NoGoKind::kVegetation, blob(rng, c, r)});
    taken.push_back({c, r});
  }
  std::uniform_real_distribution<double> ring_pos(5.0, spec.size_m - 5.0);
  for (int tries = 0; static_cast<int>(s.rings.size()) < spec.collars && tries < 100000; ++tries) {
    const geometry::Vec2 c(ring_pos(rng), ring_pos(rng));
    bool clear = true;
    for (const auto& d : taken) clear = clear && (c - d.c).norm() > d.r + 2.0;
    if (!clear) continue;
    site::Ring ring;
    ring.name = "C" + std::to_string(s.rings.size() + 1);
    ring.p_map = c;
    s.rings.push_back(ring);
    taken.push_back({c, 0.2});
  }
  s.start_pose = {spec.size_m / 2, 1.5, geometry::kPi / 2};
  return s;
}

}  // namespace we::sim
