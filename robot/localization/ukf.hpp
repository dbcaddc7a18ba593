#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <span>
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
/// indices in `angle_indices`) are averaged in the tangent space at the
/// centre point and their residuals wrapped; the covariance is kept symmetric, and a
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
    wm_.setConstant(1.0 / (2.0 * (N + lambda_)));
    wc_ = wm_;
    wm_(0) = wm0_;
    wc_(0) = wm0_ + (1.0 - params.alpha * params.alpha + params.beta);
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
    for (int i = 0; i < kPoints; ++i) Y_.col(i) = f(State(X_.col(i)));
    x_ = mean(Y_, angles_);
    const Points D = residuals(Y_, x_, angles_);
    P_ = Q;
    P_.noalias() += D * wc_.asDiagonal() * D.transpose();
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
    using MeasPoints = Eigen::Matrix<double, M, kPoints>;
    std::array<int, M> z_angle_rows{};
    std::size_t n_angles = 0;
    for (int k = 0; k < M; ++k) {
      if (z_angle[static_cast<std::size_t>(k)]) z_angle_rows[n_angles++] = k;
    }
    const std::span<const int> z_angles(z_angle_rows.data(), n_angles);
    sigma_points();
    MeasPoints Z;
    for (int i = 0; i < kPoints; ++i) Z.col(i) = h(State(X_.col(i)));
    const Meas z_mean = mean(Z, z_angles);
    const MeasPoints Dz = residuals(Z, z_mean, z_angles);
    const Points Dx = residuals(X_, x_, angles_);
    Eigen::Matrix<double, M, M> S = R;
    S.noalias() += Dz * wc_.asDiagonal() * Dz.transpose();
    const Eigen::Matrix<double, N, M> Pxz = Dx * wc_.asDiagonal() * Dz.transpose();
    Meas nu = z - z_mean;
    for (int k : z_angles) nu(k) = geometry::wrap_angle(nu(k));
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
  static constexpr int kPoints = 2 * N + 1;
  using Points = Eigen::Matrix<double, N, kPoints>;  // one sigma point per column

  // Columns of `pts` minus `m`, the rows in `angles` wrapped.
  template <int Rows>
  static Eigen::Matrix<double, Rows, kPoints> residuals(
      const Eigen::Matrix<double, Rows, kPoints>& pts, const Eigen::Matrix<double, Rows, 1>& m,
      std::span<const int> angles) {
    Eigen::Matrix<double, Rows, kPoints> d = pts.colwise() - m;
    for (int k : angles)
      d.row(k) = d.row(k).unaryExpr([](double a) { return geometry::wrap_angle(a); });
    return d;
  }

  // The weighted mean of the columns. An angle row is averaged as residuals
  // from the centre point (the mean in the tangent space there), wrapped:
  // for spreads well under pi this equals the circular mean of sines and
  // cosines to second order, without a sine or cosine per point.
  template <int Rows>
  Eigen::Matrix<double, Rows, 1> mean(const Eigen::Matrix<double, Rows, kPoints>& pts,
                                      std::span<const int> angles) const {
    Eigen::Matrix<double, Rows, 1> m = pts * wm_;
    for (int k : angles) {
      const double ref = pts(k, 0);
      double d = 0.0;
      for (int i = 0; i < kPoints; ++i) d += wm_(i) * geometry::wrap_angle(pts(k, i) - ref);
      m(k) = geometry::wrap_angle(ref + d);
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
    X_.col(0) = x_;
    X_.template middleCols<N>(1) = L.colwise() + x_;
    X_.template middleCols<N>(N + 1) = (-L).colwise() + x_;
  }

  State x_;
  Cov P_;
  std::vector<int> angles_;
  double lambda_ = 0.0, wm0_ = 0.0;
  Eigen::Matrix<double, kPoints, 1> wm_, wc_;  // mean and covariance weights
  Points X_, Y_;
};

}  // namespace we::localization
