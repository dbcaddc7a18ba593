#include "robot/sim/chamber_gas.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace we::sim {
namespace {

// A sealed chamber on collar 0 with the demo fluxes.
ChamberContact sealed_on(int ring, double co2 = 2.0, double ch4 = 5.0, double n2o = 0.5) {
  ChamberContact c;
  c.resting = true;
  c.sealed = true;
  c.ring = ring;
  c.flux_co2 = co2;
  c.flux_ch4 = ch4;
  c.flux_n2o = n2o;
  return c;
}

// Nothing random in the headspace: no bubbles, no sun, no drift, no leak.
ChamberGasParams quiet() {
  ChamberGasParams p;
  p.ebullition_per_h = 0.0;
  p.sun_warming_k = 0.0;
  p.air_temperature_sigma_k = 0.0;
  p.leak_base_per_s = 0.0;
  return p;
}

TEST(ChamberGas, TheFirstFluxIsTheCollarsUndisturbedOneAndTheHeadspaceRisesAtFOverTheTerm) {
  ChamberGas gas(quiet(), 1);
  const ChamberContact c = sealed_on(0);
  gas.step(0.1, c);
  // One 0.1 s step into the closure the peat's profile is the undisturbed
  // one: it emits the collar's flux (the headspace has risen by 0.04 ppm).
  EXPECT_NEAR(gas.surface_flux(0), 2.0, 2.0 * 2e-3);
  EXPECT_NEAR(gas.surface_flux(1), 5.0, 5.0 * 2e-3);
  EXPECT_NEAR(gas.surface_flux(2), 0.5, 0.5 * 2e-3);
  for (int i = 0; i < 9; ++i) gas.step(0.1, c);
  EXPECT_NEAR((gas.co2_ppm() - 420.0) / 1.0, 2.0 / gas.flux_term(), 0.01 * 2.0 / gas.flux_term());
}

TEST(ChamberGas, TheRisingHeadspaceFlattensTheGradientAndConservesTheGas) {
  ChamberGas gas(quiet(), 1);
  const ChamberContact c = sealed_on(0);
  double emitted = 0.0, last = 2.0;
  for (int i = 0; i < 3000; ++i) {
    gas.step(0.1, c);
    emitted += gas.surface_flux(0) * 0.1;  // backward Euler: the flux at the step's end
    ASSERT_LE(gas.surface_flux(0), last + 1e-12) << "t = " << 0.1 * (i + 1);
    last = gas.surface_flux(0);
  }
  // Every mole that left the peat is in the headspace (no leak here).
  EXPECT_NEAR((gas.co2_ppm() - 420.0) * gas.flux_term(), emitted, 1e-6 * emitted);
  // Five minutes in, the flux has fallen: the closure bends.
  EXPECT_LT(gas.surface_flux(0), 0.995 * 2.0);
  EXPECT_GT(gas.surface_flux(0), 0.5 * 2.0);
}

TEST(ChamberGas, MorePorousPeatBendsTheClosureMore) {
  auto fall = [](double porosity) {
    ChamberGasParams p = quiet();
    p.air_porosity_min = p.air_porosity_max = porosity;
    p.water_table_min_m = p.water_table_max_m = 0.3;
    ChamberGas gas(p, 1);
    for (int i = 0; i < 3000; ++i) gas.step(0.1, sealed_on(0));
    return 1.0 - gas.surface_flux(0) / 2.0;
  };
  const double tight = fall(0.15), open = fall(0.5);
  // Diffusion theory: the flux deficit after t goes as sqrt(D eps) (Livingston
  // and Hutchinson 1995), D ~ eps^(10/3): x(0.5/0.15)^(13/6) = 13.6 for the
  // same headspace rise; less here as the open peat's headspace rises less.
  EXPECT_GT(open, 4.0 * tight) << "tight " << tight << ", open " << open;
  EXPECT_GT(tight, 0.0);
}

TEST(ChamberGas, EachCollarHasItsOwnPeatAndTheSameSeedGivesTheSamePeat) {
  auto deficit = [](std::uint64_t seed, int ring) {
    ChamberGas gas(quiet(), seed);
    for (int i = 0; i < 3000; ++i) gas.step(0.1, sealed_on(ring));
    return 1.0 - gas.surface_flux(0) / 2.0;
  };
  std::vector<double> d;
  for (int ring = 0; ring < 6; ++ring) d.push_back(deficit(3, ring));
  EXPECT_GT(*std::max_element(d.begin(), d.end()), 1.5 * *std::min_element(d.begin(), d.end()));
  EXPECT_DOUBLE_EQ(deficit(3, 4), d[4]);
}

TEST(ChamberGas, ACollarLeftAloneRecoversItsUndisturbedProfile) {
  ChamberGas gas(quiet(), 1);
  for (int i = 0; i < 3000; ++i) gas.step(0.1, sealed_on(0));
  ChamberContact up;
  for (int i = 0; i < 10; ++i) gas.step(0.1, up);
  // Straight back down: the peat still holds the closure's gas, the flux
  // into a fresh headspace is far below the undisturbed one for a while.
  ChamberGas rested(quiet(), 1);
  for (int i = 0; i < 3000; ++i) rested.step(0.1, sealed_on(0));
  for (int i = 0; i < 20000; ++i) rested.step(0.1, up);  // 33 min away
  gas.step(0.1, sealed_on(0));
  rested.step(0.1, sealed_on(0));
  EXPECT_GT(gas.surface_flux(0), 2.0 * 1.01);  // the stored gas comes out first
  EXPECT_NEAR(rested.surface_flux(0), 2.0, 2.0 * 3e-3);
}

TEST(ChamberGas, TheTubingDelaysAndMixesWhatTheAnalyzersSee) {
  ChamberGasParams p = quiet();
  p.tubing_delay_s = 6.0;
  p.mixing_tau_s = 3.0;
  ChamberGas gas(p, 1);
  for (int i = 0; i < 3000; ++i) gas.step(0.1, sealed_on(0));
  const double excess = gas.cell_co2_ppm() - 420.0;
  ASSERT_GT(excess, 50.0);
  ChamberContact up;
  for (int i = 0; i < 59; ++i) gas.step(0.1, up);        // 5.9 s after the raise
  EXPECT_DOUBLE_EQ(gas.co2_ppm(), 420.0);                // the headspace flushed at once ...
  EXPECT_GT(gas.cell_co2_ppm() - 420.0, 0.99 * excess);  // ... the cells have not seen it yet
  for (int i = 0; i < 31; ++i) gas.step(0.1, up);        // delay + one mixing time constant
  EXPECT_NEAR((gas.cell_co2_ppm() - 420.0) / excess, std::exp(-1.0), 0.03);
}

TEST(ChamberGas, ASunlitChamberWarmsAndItsThermistorSaysSo) {
  ChamberGasParams p = quiet();
  p.sun_warming_k = 5.0;
  p.warming_tau_s = 150.0;
  ChamberGas gas(p, 11);
  std::vector<double> warming;
  double t = 0.0;
  ChamberContact up;
  for (int landing = 0; landing < 40; ++landing) {
    const double before = gas.chamber_temperature_k();
    double reported = 0.0;
    for (int i = 0; i < 3000; ++i) {
      gas.step(0.1, sealed_on(landing % 3));
      t += 0.1;
      gas.sample(t, time::from_seconds(t));
      if (auto r = gas.li7810().poll()) reported = *r->chamber_temperature_k;
    }
    const double rise = gas.chamber_temperature_k() - before;
    EXPECT_NEAR(reported, gas.chamber_temperature_k(), 0.5);
    EXPECT_GE(rise, 0.0);
    EXPECT_LE(rise, 5.0 * (1.0 - std::exp(-2.0)) + 1e-6);
    warming.push_back(rise / (1.0 - std::exp(-2.0)));
    for (int i = 0; i < 100; ++i) gas.step(0.1, up);
    t += 10.0;
  }
  double mean = 0.0;
  for (double w : warming) mean += w / warming.size();
  EXPECT_NEAR(mean, 2.5, 0.7);  // uniform sunshine from none to full: 5 K / 2
  // A warmer chamber holds fewer moles of air: the same flux raises it faster.
  const double cold = 101325.0 * 0.004244 * (1 - 0.012) / (8.314462618 * 0.0318 * 288.15);
  EXPECT_LT(gas.flux_term(), cold * 288.15 / (gas.chamber_temperature_k() - 1e-9) + 1e-9);
}

TEST(ChamberGas, TheSealedLeakGrowsWithThePlacementErrorAndTheTilt) {
  ChamberGasParams p = quiet();
  p.leak_base_per_s = 1e-5;
  p.leak_at_seal_radius_per_s = 3e-4;
  p.leak_at_compliance_per_s = 2e-4;
  auto run = [&](double placement, double tilt) {
    ChamberGas gas(p, 1);
    ChamberContact c = sealed_on(0);
    c.placement_ratio = placement;
    c.tilt_ratio = tilt;
    for (int i = 0; i < 3000; ++i) gas.step(0.1, c);
    return std::pair{gas.leak_per_s(), gas.co2_ppm() - 420.0};
  };
  const auto centred = run(0.0, 0.0), off = run(1.0, 0.0), tilted = run(0.0, 1.0),
             half = run(0.5, 0.0);
  EXPECT_NEAR(centred.first, 1e-5, 1e-12);
  EXPECT_NEAR(off.first, 3.1e-4, 1e-12);
  EXPECT_NEAR(tilted.first, 2.1e-4, 1e-12);
  EXPECT_NEAR(half.first, 1e-5 + 0.25 * 3e-4, 1e-12);
  EXPECT_LT(off.second, centred.second * 0.97);  // gas lost through the leak
  EXPECT_LT(half.second, centred.second);
  EXPECT_GT(half.second, off.second);
}

TEST(ChamberGas, BubblesArriveAtTheirRateWithTheirSizes) {
  ChamberGasParams p = quiet();
  p.ebullition_per_h = 60.0;
  p.ebullition_rate_sigma_log = 0.0;  // every collar at the mean rate
  p.ebullition_median_ppb = 150.0;
  p.ebullition_sigma_log = 1.0;
  p.ebullition_min_ppb = 20.0;
  ChamberGas gas(p, 5);
  ChamberContact up;
  int landings = 0;
  for (; landings < 120; ++landings) {  // 10 h of closures
    for (int i = 0; i < 3000; ++i) {
      const double before = gas.ch4_ppb();
      const std::size_t events = gas.ebullition_events().size();
      gas.step(0.1, sealed_on(landings % 6));
      if (gas.ebullition_events().size() > events) {
        const auto& e = gas.ebullition_events().back();
        // The step is in the headspace at once, beside 0.1 s of diffusion.
        ASSERT_NEAR(gas.ch4_ppb() - before, e.ch4_ppb, 0.5);
        ASSERT_EQ(e.landing, landings + 1);
        ASSERT_NEAR(e.closure_s, 0.1 * (i + 1), 1e-6);
      }
    }
    gas.step(0.1, up);
  }
  const auto& ev = gas.ebullition_events();
  // 600 expected, Poisson sigma 24.5.
  EXPECT_NEAR(static_cast<double>(ev.size()), 600.0, 75.0);
  std::vector<double> sizes;
  for (const auto& e : ev) sizes.push_back(e.ch4_ppb);
  std::sort(sizes.begin(), sizes.end());
  EXPECT_GE(sizes.front(), 20.0);
  EXPECT_NEAR(sizes[sizes.size() / 2], 150.0, 25.0);
  // Log-normal, sigma 1: the 84th percentile at e times the median.
  EXPECT_NEAR(sizes[sizes.size() * 84 / 100] / sizes[sizes.size() / 2], std::exp(1.0), 0.5);
}

TEST(ChamberGas, AnUnsealedChamberStaysNearAmbientAndRaisedFlushes) {
  ChamberGasParams p = quiet();
  ChamberGas gas(p, 1);
  ChamberContact c = sealed_on(0);
  c.sealed = false;
  for (int i = 0; i < 3000; ++i) gas.step(0.1, c);
  EXPECT_LT(gas.co2_ppm() - p.ambient_co2_ppm, 2.0 / (gas.flux_term() * p.kappa_leak_per_s) * 1.01);
  EXPECT_LT(gas.co2_ppm() - p.ambient_co2_ppm, 5.0);  // far below what a sealed closure reaches
  gas.step(0.1, ChamberContact{});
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
      EXPECT_TRUE(r->chamber_temperature_k);
    }
    if (auto r = gas.li7820().poll()) {
      EXPECT_TRUE(r->n2o_ppb);
    }
  }
  EXPECT_EQ(n7810, 100);
  EXPECT_NEAR(std::sqrt(sum2 / n7810 - (sum / n7810) * (sum / n7810)), p.co2_noise_ppm, 0.8);
}

TEST(ChamberGas, BadParametersAreRefusedByName) {
  ChamberGasParams p;
  p.air_porosity_max = 0.95;  // above the total porosity
  p.soil_layers = 2;
  try {
    ChamberGas gas(p, 1);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("air_porosity_max"), std::string::npos) << what;
    EXPECT_NE(what.find("soil_layers"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace we::sim
