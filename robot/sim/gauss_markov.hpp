#pragma once

#include <algorithm>
#include <cmath>
#include <random>

namespace we::sim {

/// A first-order Gauss-Markov process with exact discretisation
/// (fidelity.md §2): x <- phi x + sigma sqrt(1 - phi^2) w, w ~ N(0, 1), so
/// its stationary standard deviation is `sigma` at any step size. phi is
/// exp(-dt / tau) for a process correlated in time; an error that also
/// decorrelates as the sensor moves (multipath: the geometry to the
/// reflectors changes) passes exp(-dt / tau - ds / length).
class GaussMarkov {
 public:
  GaussMarkov() = default;
  /// Starts from a draw of the stationary distribution.
  GaussMarkov(double sigma, std::mt19937_64& rng) : sigma_(sigma) {
    x_ = sigma_ * std::normal_distribution<double>(0.0, 1.0)(rng);
  }
  double step(double phi, std::mt19937_64& rng) {
    const double w = std::normal_distribution<double>(0.0, 1.0)(rng);
    x_ = phi * x_ + sigma_ * std::sqrt(std::max(0.0, 1.0 - phi * phi)) * w;
    return x_;
  }
  /// Back to zero (a process that restarts, as the float solution's wander).
  void reset() { x_ = 0.0; }

 private:
  double sigma_ = 0.0;
  double x_ = 0.0;
};

}  // namespace we::sim
