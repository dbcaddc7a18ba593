#pragma once

#include <cstdint>

#include "robot/site/site.hpp"

namespace we::sim {

/// A synthetic wetland for benchmarks and the twin: a square site with a
/// boundary, vegetation clumps (irregular polygons of 0.3-1.5 m radius),
/// ponds (2-6 m) and collars placed in open ground at least 2 m from each
/// other and from every clump or pond. Deterministic for a seed.
struct WetlandSpec {
  double size_m = 100.0;
  int collars = 30;
  int vegetation_clumps = 150;
  int ponds = 12;
  std::uint64_t seed = 1;
};
site::Site generate_wetland_site(const WetlandSpec& spec);

}  // namespace we::sim
