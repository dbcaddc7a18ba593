#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace we::common {

/// The q-quantile (0 <= q <= 1) of `v`, linear between order statistics
/// (q = 0.5: the median, 0.95: p95); NaN for no values. For benchmark tables.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double idx = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(idx));
  const auto hi = static_cast<std::size_t>(std::ceil(idx));
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

}  // namespace we::common
