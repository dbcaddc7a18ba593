#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "robot/geometry/polygon.hpp"
#include "robot/mapping/footprint.hpp"
#include "robot/site/site.hpp"

namespace we::mapping {

// Cell costs as in Nav2's costmap_2d (cost_values.hpp).
inline constexpr std::uint8_t kFreeCost = 0;
inline constexpr std::uint8_t kMaxNonObstacleCost = 252;
inline constexpr std::uint8_t kInscribedCost = 253;
inline constexpr std::uint8_t kLethalCost = 254;

struct CostmapParams {
  double resolution_m = 0.05;  ///< cell size [m]
  double padding_m = 1.0;      ///< margin around the site's zones and rings [m]
  double inflation_radius_m =
      0.80;  ///< inflate lethal cells this far [m]; >= the footprint's circumscribed radius
  double cost_scaling_factor =
      3.0;  ///< k of 252 exp(-k (d - r_inscribed)) [1/m]; low and wide, as Smac wants
  double collar_radius_m = 0.15;  ///< every ring is a no-go disc of this radius (the collar) [m]
  /// A site mapped wider or taller than this (zones, rings and padding) is
  /// refused: 250 m at 5 cm is 25 M cells, about 0.3 GB of layers [m].
  double max_side_m = 250.0;

  /// Problems as "field: message (value)". Needs the footprint for the
  /// circumscribed-radius rule (Nav2 #4735: a smaller inflation radius lets
  /// paths cross lethal cells).
  std::vector<std::string> validate(const Footprint& footprint) const;
};

/// A 2D cost grid in the map frame with Nav2-style layers: static no-go
/// polygons from the site (by kind; a boundary marks everything outside it),
/// run-time obstacles (the perception layer will write these), and inflation
/// computed with a Euclidean distance transform. Cell (0, 0) has its lower
/// left corner at origin; cell (cx, cy) covers [origin + c*res, origin + (c+1)*res).
class Costmap {
 public:
  /// An empty map. Throws std::invalid_argument for invalid params or size.
  Costmap(double origin_x_m, double origin_y_m, int width_cells, int height_cells,
          const CostmapParams& params, const Footprint& footprint);
  /// Sized from the site's zones and rings plus padding, with every no-go
  /// zone and collar rasterised and inflated.
  static Costmap from_site(const site::Site& site, const CostmapParams& params,
                           const Footprint& footprint);
  /// Why from_site() would refuse the site's size (the limit and the
  /// site's sides), or empty.
  static std::string size_refusal(const site::Site& site, const CostmapParams& params);

  // Layers. Changes take effect at the next update().
  void add_no_go(const geometry::Polygon& polygon_map);
  void add_keep_inside(const geometry::Polygon& polygon_map);
  void add_no_go_disc(const geometry::Vec2& center_map, double radius_m);
  void add_obstacle_disc(const geometry::Vec2& center_map, double radius_m);  ///< run-time layer
  void clear_obstacles();
  /// Combines the layers, inflates and labels connected free space.
  void update();
  /// Recomputes costs from the current lethal cells (the inflation step of update()).
  void inflate();

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return params_.resolution_m; }
  double origin_x() const { return origin_x_; }
  double origin_y() const { return origin_y_; }
  const CostmapParams& params() const { return params_; }
  const Footprint& footprint() const { return footprint_; }

  bool in_bounds(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width_ && cy < height_; }
  /// Cell holding a map point; false outside the grid.
  bool world_to_cell(double x, double y, int& cx, int& cy) const;
  geometry::Vec2 cell_center(int cx, int cy) const;
  std::uint8_t cost(int cx, int cy) const { return costs_[index(cx, cy)]; }
  const std::vector<std::uint8_t>& costs() const { return costs_; }
  /// Distance from the cell centre to the nearest lethal cell [m] (large when none).
  double distance_to_lethal(int cx, int cy) const;
  /// The same for every cell, in cells (row-major, as costs()).
  const std::vector<float>& distance_cells() const { return distance_cells_; }
  /// Id of the 8-connected region of cells whose cost is below kInscribedCost
  /// (where the robot centre can be); -1 for blocked cells. Two cells with
  /// different ids are not connected for any heading.
  int component(int cx, int cy) const { return components_[index(cx, cy)]; }
  /// Cost at the circumscribed radius: below it no heading of the footprint
  /// can touch a lethal cell, so the full footprint check can be skipped.
  std::uint8_t possibly_inscribed_cost() const { return possibly_inscribed_; }
  /// Cost of a point at distance d [m] from the nearest lethal cell.
  std::uint8_t cost_at_distance(double d) const;

  std::size_t index(int cx, int cy) const {
    return static_cast<std::size_t>(cy) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(cx);
  }

 private:
  double origin_x_;
  double origin_y_;
  int width_;
  int height_;
  CostmapParams params_;
  Footprint footprint_;
  std::vector<std::uint8_t> static_lethal_;
  std::vector<std::uint8_t> obstacle_lethal_;
  std::vector<std::uint8_t> lethal_;
  std::vector<std::uint8_t> costs_;
  std::vector<float> distance_cells_;
  std::vector<std::int32_t> components_;
  std::uint8_t possibly_inscribed_ = 0;
};

}  // namespace we::mapping
