#pragma once

#include <string>

namespace we::mapping {
class Costmap;
}

namespace we::server {

/// The costmap as an 8-bit greyscale PNG, one pixel per cell, the pixel the
/// cell's cost (0 free ... 253 inscribed, 254 lethal, as Nav2's costmap_2d),
/// north up: the image's top row is the map's largest y and its first
/// column the map's smallest x. Throws std::runtime_error when libpng fails.
std::string encode_costmap_png(const mapping::Costmap& costmap);

}  // namespace we::server
