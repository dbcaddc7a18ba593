#pragma once

#include <string>
#include <vector>

namespace we::mapping {

/// The robot's outline in base_link: a rectangle [m], centred `center_offset_x_m`
/// ahead of the base_link origin.
struct Footprint {
  double length_m = 0.90;          ///< along x
  double width_m = 0.70;           ///< along y
  double center_offset_x_m = 0.0;  ///< rectangle centre ahead of base_link

  double inscribed_radius() const;      ///< largest circle about base_link inside the rectangle [m]
  double circumscribed_radius() const;  ///< smallest circle about base_link containing it [m]
  std::vector<std::string> validate() const;
};

}  // namespace we::mapping
