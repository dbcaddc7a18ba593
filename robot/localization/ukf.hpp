#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "robot/geometry/angles.hpp"

namespace we::localization {

/// Scaled unscented transform parameters (Julier and Uhlmann; Wan and van der
/// Merwe 2000). The defaults alpha = 1, beta = 2, kappa = 0 give lambda = 0:
/// the centre weight is 0 and every other weight 1/(2N), all non-negative,
/// so the sigma-point covariance is positive semi-definite by construction.
/// robot_localization's alpha = 0.001 gives a centre weight near -1e6 for
/// N = 15 and a sum of large terms of opposite sign (issues #780, PR #968);
/// with lambda = 0 the points sit at +-sqrt(N) sigma, which our mildly
/// nonlinear models (rotations by the heading) handle well.
struct UnscentedParams {
  double alpha = 1.0;
  double beta = 2.0;
  double kappa = 0.0;
};

struct UpdateResult {
  bool accepted = false;
  double mahalanobis2 = 0.0;  ///< squared Mahalanobis distance of the innovation
};

/// A generic unscented Kalman filter over a fixed-size state. Angles (state
/// indices in `angle_indices`) are averaged through their sines and cosines
/// and their residuals wrapped; the covariance is kept symmetric, and a
/// failed Cholesky factorisation is repaired with diagonal jitter.
template <int N>
class Ukf {
 public:
  using State = Eigen::Matrix<double, N, 1>;
  using Cov = Eigen::Matrix<double, N, N>;

  /// Throws std::invalid_argument for invalid parameters or an angle index out of range.
  Ukf(const UnscentedParams& params, const State& x0, const Cov& P0,
      std::vector<int> angle_indices = {})
      : x_(x0), P_(P0), angles_(std::move(angle_indices)) {
    if (!(params.alpha > 0.0 && params.alpha <= 1.0) || !(params.beta >= 0.0) ||
        !(N + params.kappa > 0.0)) {
      throw std::invalid_argument(
          "ukf: alpha must be in (0, 1], beta >= 0 and N + kappa > 0 (got alpha " +
          std::to_string(params.alpha) + ", beta " + std::to_string(params.beta) + ", kappa " +
          std::to_string(params.kappa) + ")");
    }
    for (int a : angles_) {
      if (a < 0 || a >= N)
        throw std::invalid_argument("ukf: angle index " + std::to_string(a) + " out of range");
    }
    lambda_ = params.alpha * params.alpha * (N + params.kappa) - N;
    wm0_ = lambda_ / (N + lambda_);
    wc0_ = wm0_ + (1.0 - params.alpha * params.alpha + params.beta);
    wi_ = 1.0 / (2.0 * (N + lambda_));
  }

  const State& x() const { return x_; }
  const Cov& P() const { return P_; }
  void set(const State& x, const Cov& P) {
    x_ = x;
    P_ = P;
  }
  double center_weight() const { return wm0_; }

  /// x = f(x) through the sigma points, P = cov + Q. `f` maps a State to a State.
  template <class F>
  void predict(F&& f, const Cov& Q) {
    sigma_points();
    for (int i = 0; i < 2 * N + 1; ++i) Y_[i] = f(X_[i]);
    x_ = mean(Y_);
    P_ = Q;
    for (int i = 0; i < 2 * N + 1; ++i) {
      const State d = residual(Y_[i], x_);
      P_.noalias() += weight_c(i) * d * d.transpose();
    }
    symmetrize();
  }

  /// Fuses measurement z = h(x) + v, v ~ N(0, R). Measurement components
  /// flagged in `z_angle` are wrapped. An innovation whose squared
  /// Mahalanobis distance exceeds `gate` (chi-square quantile; infinity to
  /// disable) is rejected and leaves the state alone.
  template <int M, class H>
  UpdateResult update(H&& h, const Eigen::Matrix<double, M, 1>& z,
                      const Eigen::Matrix<double, M, M>& R, const std::array<bool, M>& z_angle = {},
                      double gate = std::numeric_limits<double>::infinity()) {
    using Meas = Eigen::Matrix<double, M, 1>;
    sigma_points();
    std::array<Meas, 2 * N + 1> Z;
    for (int i = 0; i < 2 * N + 1; ++i) Z[i] = h(X_[i]);
    Meas z_mean = Meas::Zero();
    for (int i = 0; i < 2 * N + 1; ++i) z_mean += weight_m(i) * Z[i];
    for (int k = 0; k < M; ++k) {
      if (!z_angle[static_cast<std::size_t>(k)]) continue;
      double s = 0.0, c = 0.0;
      for (int i = 0; i < 2 * N + 1; ++i) {
        s += weight_m(i) * std::sin(Z[i](k));
        c += weight_m(i) * std::cos(Z[i](k));
      }
      z_mean(k) = std::atan2(s, c);
    }
    auto z_res = [&](Meas a, const Meas& b) {
      a -= b;
      for (int k = 0; k < M; ++k) {
        if (z_angle[static_cast<std::size_t>(k)]) a(k) = geometry::wrap_angle(a(k));
      }
      return a;
    };
    Eigen::Matrix<double, M, M> S = R;
    Eigen::Matrix<double, N, M> Pxz = Eigen::Matrix<double, N, M>::Zero();
    for (int i = 0; i < 2 * N + 1; ++i) {
      const Meas dz = z_res(Z[i], z_mean);
      S.noalias() += weight_c(i) * dz * dz.transpose();
      Pxz.noalias() += weight_c(i) * residual(X_[i], x_) * dz.transpose();
    }
    const Meas nu = z_res(z, z_mean);
    UpdateResult r;
    Eigen::Matrix<double, N, M> K;
    if constexpr (M == 1) {
      // Scalar innovation: a division (GCC 12 also misreads Eigen's 1x1 LDLT
      // solve as out of bounds under -Werror=array-bounds).
      r.mahalanobis2 = nu(0) * nu(0) / S(0, 0);
      if (!(r.mahalanobis2 <= gate)) return r;
      K = Pxz / S(0, 0);
    } else {
      const Eigen::LDLT<Eigen::Matrix<double, M, M>> S_ldlt(S);
      r.mahalanobis2 = nu.dot(S_ldlt.solve(nu));
      if (!(r.mahalanobis2 <= gate)) return r;
      K = S_ldlt.solve(Pxz.transpose()).transpose();
    }
    x_ += K * nu;
    for (int a : angles_) x_(a) = geometry::wrap_angle(x_(a));
    P_.noalias() -= K * S * K.transpose();
    symmetrize();
    r.accepted = true;
    return r;
  }

 private:
  double weight_m(int i) const { return i == 0 ? wm0_ : wi_; }
  double weight_c(int i) const { return i == 0 ? wc0_ : wi_; }

  State residual(State a, const State& b) const {
    a -= b;
    for (int k : angles_) a(k) = geometry::wrap_angle(a(k));
    return a;
  }

  State mean(const std::array<State, 2 * N + 1>& pts) const {
    State m = State::Zero();
    for (int i = 0; i < 2 * N + 1; ++i) m += weight_m(i) * pts[i];
    for (int k : angles_) {
      double s = 0.0, c = 0.0;
      for (int i = 0; i < 2 * N + 1; ++i) {
        s += weight_m(i) * std::sin(pts[i](k));
        c += weight_m(i) * std::cos(pts[i](k));
      }
      m(k) = std::atan2(s, c);
    }
    return m;
  }

  void symmetrize() { P_ = 0.5 * (P_ + P_.transpose()).eval(); }

  void sigma_points() {
    Cov A = (N + lambda_) * P_;
    Eigen::LLT<Cov> llt(A);
    // A covariance that lost definiteness to rounding gets a little jitter.
    for (double jitter = 1e-12; llt.info() != Eigen::Success && jitter < 1.0; jitter *= 10.0) {
      A.diagonal().array() += jitter;
      llt.compute(A);
    }
    if (llt.info() != Eigen::Success)
      throw std::runtime_error("ukf: covariance is not positive definite");
    const Cov L = llt.matrixL();
    X_[0] = x_;
    for (int i = 0; i < N; ++i) {
      X_[1 + i] = x_ + L.col(i);
      X_[1 + N + i] = x_ - L.col(i);
    }
  }

  State x_;
  Cov P_;
  std::vector<int> angles_;
  double lambda_ = 0.0, wm0_ = 0.0, wc0_ = 0.0, wi_ = 0.0;
  std::array<State, 2 * N + 1> X_;
  std::array<State, 2 * N + 1> Y_;
};

}  // namespace we::localization
