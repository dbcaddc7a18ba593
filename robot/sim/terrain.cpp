#include "robot/sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/geometry/polygon.hpp"

namespace we::sim {

std::vector<std::string> TerrainParams::validate() const {
  std::vector<std::string> errors;
  if (!(bump_amplitude_m >= 0.0 && bump_amplitude_m <= 0.5))
    common::fail(errors, "bump_amplitude_m", "must be within [0, 0.5] m", bump_amplitude_m);
  common::require_positive(errors, "bump_wavelength_m", bump_wavelength_m);
  if (!(resolution_m >= 0.01 && resolution_m <= 1.0))
    common::fail(errors, "resolution_m", "must be within [0.01, 1] m", resolution_m);
  common::require_non_negative(errors, "margin_m", margin_m);
  return errors;
}

std::array<double, 4> site_extent(const site::Site& site) {
  auto e = site::extent(site);
  auto add = [&](const geometry::Vec2& p) {
    e = {std::min(e[0], p.x()), std::min(e[1], p.y()), std::max(e[2], p.x()),
         std::max(e[3], p.y())};
  };
  for (const auto& o : site.sim.obstacles) add(o.p_map);
  for (const auto& g : site.sim.ground) {
    for (const auto& v : g.polygon) add(v);
  }
  return e;
}

Terrain::Terrain(const TerrainParams& params, const site::Site& site, std::uint64_t seed)
    : params_(params),
      zones_(site.sim.ground),
      slope_east_(site.sim.slope_east),
      slope_north_(site.sim.slope_north) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("terrain", errors));
  const auto [min_x, min_y, max_x, max_y] = site_extent(site);
  const double res = params.resolution_m;
  x0_ = min_x - params.margin_m;
  y0_ = min_y - params.margin_m;
  nx_ = static_cast<int>(std::ceil((max_x + params.margin_m - x0_) / res)) + 1;
  ny_ = static_cast<int>(std::ceil((max_y + params.margin_m - y0_) / res)) + 1;
  heights_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), 0.0f);

  // Value noise: uniform values on a lattice of bump_wavelength_m spacing,
  // blended with the smoothstep weight (C1, so roll and pitch are continuous),
  // then scaled so the largest bump is exactly the amplitude.
  std::vector<double> bumps(heights_.size(), 0.0);
  if (params.bump_amplitude_m > 0.0) {
    const double w = params.bump_wavelength_m;
    const int lx = static_cast<int>(std::ceil(nx_ * res / w)) + 2;
    const int ly = static_cast<int>(std::ceil(ny_ * res / w)) + 2;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> lattice(static_cast<std::size_t>(lx) * static_cast<std::size_t>(ly));
    for (auto& v : lattice) v = u(rng);
    auto at = [&](int i, int j) {
      return lattice[static_cast<std::size_t>(j) * static_cast<std::size_t>(lx) +
                     static_cast<std::size_t>(i)];
    };
    auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
    double peak = 0.0;
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        const double gx = i * res / w, gy = j * res / w;
        const int ix = static_cast<int>(gx), iy = static_cast<int>(gy);
        const double tx = smooth(gx - ix), ty = smooth(gy - iy);
        const double a = at(ix, iy) + (at(ix + 1, iy) - at(ix, iy)) * tx;
        const double b = at(ix, iy + 1) + (at(ix + 1, iy + 1) - at(ix, iy + 1)) * tx;
        const double h = a + (b - a) * ty;
        bumps[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
              static_cast<std::size_t>(i)] = h;
        peak = std::max(peak, std::abs(h));
      }
    }
    const double scale = peak > 0.0 ? params.bump_amplitude_m / peak : 0.0;
    for (auto& h : bumps) h *= scale;
  }
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      const auto k = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                     static_cast<std::size_t>(i);
      heights_[k] = static_cast<float>(bumps[k] + slope_east_ * (x0_ + i * res) +
                                       slope_north_ * (y0_ + j * res));
    }
  }
}

double Terrain::height(double x, double y) const {
  const double res = params_.resolution_m;
  const double gx = (x - x0_) / res, gy = (y - y0_) / res;
  if (!(gx >= 0.0 && gy >= 0.0 && gx < nx_ - 1 && gy < ny_ - 1))
    return slope_east_ * x + slope_north_ * y;
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const double tx = gx - i, ty = gy - j;
  const double a = node(i, j) + (node(i + 1, j) - node(i, j)) * tx;
  const double b = node(i, j + 1) + (node(i + 1, j + 1) - node(i, j + 1)) * tx;
  return a + (b - a) * ty;
}

const site::GroundZone* Terrain::zone_at(double x, double y) const {
  for (const auto& z : zones_) {
    if (geometry::contains(z.polygon, geometry::Vec2(x, y))) return &z;
  }
  return nullptr;
}

}  // namespace we::sim
