#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/site/site.hpp"

namespace we::sim {

/// Peat microtopography: hummocks and hollows as smooth value noise, plus the
/// site's slope. The indoor profile sets the amplitude to 0 (a lab floor).
struct TerrainParams {
  double bump_amplitude_m = 0.0;   ///< largest |height| of the bumps [m] (outdoor: 0.10)
  double bump_wavelength_m = 0.8;  ///< spacing of the noise lattice [m]
  double resolution_m = 0.05;      ///< heightmap cell size [m]
  double margin_m = 3.0;           ///< heightmap beyond the site's extent [m]

  std::vector<std::string> validate() const;
};

/// The ground of the twin: a heightmap over the site's extent (bilinear
/// between cells; outside it only the slope), and the soft or wet zones.
/// Heights are in `map` metres above the datum.
class Terrain {
 public:
  /// Throws std::invalid_argument for invalid params.
  Terrain(const TerrainParams& params, const site::Site& site, std::uint64_t seed);

  double height(double x, double y) const;
  /// The ground zone containing (x, y), or null on firm ground.
  const site::GroundZone* zone_at(double x, double y) const;

  /// Heightmap layout, for the renderer: cell (i, j) has its corner at
  /// (x0 + i res, y0 + j res); heights are stored row by row (j major).
  double x0() const { return x0_; }
  double y0() const { return y0_; }
  double resolution() const { return params_.resolution_m; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  float node(int i, int j) const {
    return heights_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                    static_cast<std::size_t>(i)];
  }

 private:
  TerrainParams params_;
  std::vector<site::GroundZone> zones_;
  double slope_east_ = 0.0;
  double slope_north_ = 0.0;
  double x0_ = 0.0;
  double y0_ = 0.0;
  int nx_ = 0;
  int ny_ = 0;
  std::vector<float> heights_;  // bumps and slope at the grid nodes
};

/// site::extent grown by the twin-only obstacles and ground zones [m]:
/// {min_x, min_y, max_x, max_y}.
std::array<double, 4> site_extent(const site::Site& site);

}  // namespace we::sim
