#include "robot/mapping/footprint.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace we::mapping {

double Footprint::inscribed_radius() const {
  const double front = 0.5 * length_m + center_offset_x_m;
  const double back = 0.5 * length_m - center_offset_x_m;
  return std::max(0.0, std::min({front, back, 0.5 * width_m}));
}

double Footprint::circumscribed_radius() const {
  const double x = 0.5 * length_m + std::abs(center_offset_x_m);
  return std::hypot(x, 0.5 * width_m);
}

std::vector<std::string> Footprint::validate() const {
  std::vector<std::string> errors;
  auto positive = [&](const char* name, double v) {
    if (!(v > 0.0 && v < 10.0)) {
      std::ostringstream m;
      m << name << ": must be within (0, 10) m (got " << v << ")";
      errors.push_back(m.str());
    }
  };
  positive("length_m", length_m);
  positive("width_m", width_m);
  if (!(std::abs(center_offset_x_m) < 0.5 * length_m)) {
    std::ostringstream m;
    m << "center_offset_x_m: base_link must lie inside the footprint (got " << center_offset_x_m
      << ")";
    errors.push_back(m.str());
  }
  return errors;
}

}  // namespace we::mapping
