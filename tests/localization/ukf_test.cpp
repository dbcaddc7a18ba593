#include "robot/localization/ukf.hpp"

#include <gtest/gtest.h>

#include <random>

namespace we::localization {
namespace {

// A constant-velocity model, linear: the UKF must reproduce the Kalman filter.
TEST(Ukf, OnALinearSystemEqualsTheKalmanFilter) {
  using V = Eigen::Vector2d;
  using M = Eigen::Matrix2d;
  const double dt = 0.1;
  M F;
  F << 1, dt, 0, 1;
  const M Q = (M() << 1e-4, 0, 0, 1e-3).finished();
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Constant(0.04);
  V x0(0.0, 1.0);
  M P0 = M::Identity();
  Ukf<2> ukf({}, x0, P0);
  V xk = x0;
  M Pk = P0;
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 0.2);
  for (int k = 0; k < 100; ++k) {
    ukf.predict([&](const V& x) { return V(F * x); }, Q);
    xk = F * xk;
    Pk = F * Pk * F.transpose() + Q;
    const Eigen::Matrix<double, 1, 1> z =
        Eigen::Matrix<double, 1, 1>::Constant(1.0 * k * dt + n(rng));
    ukf.update<1>([](const V& x) { return Eigen::Matrix<double, 1, 1>(x(0)); }, z, R);
    const Eigen::RowVector2d H(1.0, 0.0);
    const double S = H * Pk * H.transpose() + R(0, 0);
    const V K = Pk * H.transpose() / S;
    xk += K * (z(0) - H * xk);
    Pk = (M::Identity() - K * H) * Pk;
    ASSERT_LT((ukf.x() - xk).norm(), 1e-9) << k;
    ASSERT_LT((ukf.P() - Pk).norm(), 1e-9) << k;
  }
}

TEST(Ukf, GatingRejectsAnOutlierAndKeepsTheState) {
  using V = Eigen::Vector2d;
  Ukf<2> ukf({}, V(0.0, 0.0), Eigen::Matrix2d::Identity() * 0.01);
  const auto h = [](const V& x) { return V(x); };
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 0.0001;
  const double gate = 13.8;  // chi-square, 2 degrees of freedom, 0.999
  const auto before = ukf.x();
  const auto jump =
      ukf.update<2>(h, V(1.0, 0.0), R, {false, false}, gate);  // a 1 m jump against 0.1 m sigma
  EXPECT_FALSE(jump.accepted);
  EXPECT_GT(jump.mahalanobis2, 90.0);
  EXPECT_EQ(ukf.x(), before);
  const auto ok = ukf.update<2>(h, V(0.05, -0.05), R, {false, false}, gate);
  EXPECT_TRUE(ok.accepted);
  EXPECT_NEAR(ukf.x()(0), 0.05, 0.005);
}

TEST(Ukf, AnglesAreAveragedAndWrappedAcrossPi) {
  using V = Eigen::Matrix<double, 1, 1>;
  Ukf<1> ukf({}, V(3.10), V(0.01), {0});
  // Measured at -3.10 rad: 0.083 rad away across the wrap, not 6.2 rad.
  const auto r = ukf.update<1>([](const V& x) { return x; }, V(-3.10), V(0.01), {true});
  EXPECT_TRUE(r.accepted);
  EXPECT_NEAR(std::abs(ukf.x()(0)), geometry::kPi, 0.01);
  EXPECT_LT(r.mahalanobis2, 1.0);
  ukf.predict([](const V& x) { return V(x(0) + 0.2); }, V(1e-4));
  EXPECT_NEAR(ukf.x()(0), geometry::wrap_angle(geometry::kPi + 0.2), 0.02);
}

TEST(Ukf, CovarianceStaysSymmetricPositiveDefinite) {
  using V = Eigen::Matrix<double, 3, 1>;
  using C = Eigen::Matrix3d;
  Ukf<3> ukf({}, V::Zero(), C::Identity());
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    ukf.predict(
        [](const V& x) {
          return V(x(0) + 0.1 * std::cos(x(2)), x(1) + 0.1 * std::sin(x(2)), x(2));
        },
        C::Identity() * 1e-9);
    const Eigen::Vector2d z(n(rng) * 1e-4, n(rng) * 1e-4);
    ukf.update<2>([](const V& x) { return Eigen::Vector2d(x(0), x(1)); }, z,
                  Eigen::Matrix2d::Identity() * 1e-10);
    ASSERT_TRUE(ukf.P().isApprox(ukf.P().transpose(), 1e-12));
    ASSERT_EQ(Eigen::LLT<C>(ukf.P()).info(), Eigen::Success) << k;
  }
  EXPECT_DOUBLE_EQ(ukf.center_weight(), 0.0);
}

TEST(Ukf, InvalidParametersAreRejected) {
  using V = Eigen::Matrix<double, 2, 1>;
  EXPECT_THROW(Ukf<2>({0.0, 2.0, 0.0}, V::Zero(), Eigen::Matrix2d::Identity()),
               std::invalid_argument);
  EXPECT_THROW(Ukf<2>({}, V::Zero(), Eigen::Matrix2d::Identity(), {5}), std::invalid_argument);
}

}  // namespace
}  // namespace we::localization
