#include "robot/sim/chamber_gas.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace we::sim {
namespace {

TEST(ChamberGas, SealedHeadspaceFollowsTheExponentialModel) {
  ChamberGasParams p;
  ChamberGas gas(p, 1);
  const double flux = 2.0;  // umol m-2 s-1
  const double term = gas.flux_term();
  const double kappa = p.kappa_sealed_per_s;
  const double cs = p.ambient_co2_ppm + flux / (term * kappa);
  for (int i = 1; i <= 3000; ++i) {
    gas.step(0.1, true, true, flux, 0.0, 0.0);
    const double t = 0.1 * i;
    const double analytic = cs + (p.ambient_co2_ppm - cs) * std::exp(-kappa * t);
    ASSERT_NEAR(gas.co2_ppm(), analytic, 1e-9 * analytic) << "t = " << t;
  }
  // Initial slope = F / term: V P (1 - w) / (R A T) turns ppm/s into umol m-2 s-1.
  ChamberGas fresh(p, 1);
  fresh.step(0.01, true, true, flux, 0.0, 0.0);
  EXPECT_NEAR((fresh.co2_ppm() - p.ambient_co2_ppm) / 0.01, flux / term, 1e-3 * flux / term);
}

TEST(ChamberGas, AnUnsealedChamberStaysNearAmbientAndRaisedFlushes) {
  ChamberGasParams p;
  ChamberGas gas(p, 1);
  for (int i = 0; i < 3000; ++i) gas.step(0.1, true, false, 2.0, 5.0, 0.5);
  EXPECT_LT(gas.co2_ppm() - p.ambient_co2_ppm, 2.0 / (gas.flux_term() * p.kappa_leak_per_s) * 1.01);
  EXPECT_LT(gas.co2_ppm() - p.ambient_co2_ppm, 5.0);  // far below what a sealed closure reaches
  gas.step(0.1, false, false, 2.0, 5.0, 0.5);
  EXPECT_DOUBLE_EQ(gas.co2_ppm(), p.ambient_co2_ppm);
}

TEST(ChamberGas, AnalyzersReportAt1HzWithTheirNoise) {
  ChamberGasParams p;
  ChamberGas gas(p, 7);
  int n7810 = 0;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < 10000; ++i) {  // 100 s at 100 Hz
    gas.sample(0.01 * i, time::from_seconds(0.01 * i));
    if (auto r = gas.li7810().poll()) {
      ++n7810;
      sum += *r->co2_ppm - p.ambient_co2_ppm;
      sum2 += (*r->co2_ppm - p.ambient_co2_ppm) * (*r->co2_ppm - p.ambient_co2_ppm);
      EXPECT_FALSE(r->n2o_ppb);
    }
    if (auto r = gas.li7820().poll()) {
      EXPECT_TRUE(r->n2o_ppb);
    }
  }
  EXPECT_EQ(n7810, 100);
  EXPECT_NEAR(std::sqrt(sum2 / n7810 - (sum / n7810) * (sum / n7810)), p.co2_noise_ppm, 0.8);
}

}  // namespace
}  // namespace we::sim
