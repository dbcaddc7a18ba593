#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "robot/gas/closure_csv.hpp"
#include "robot/gas/flux.hpp"
#include "robot/gas/licor_file.hpp"

namespace we::gas {
namespace {

// A closure at 1 Hz: an exponential (Hutchinson-Mosier) rise of initial
// slope `slope` and curvature `kappa`, plus `bubble` [gas units] arriving
// at `bubble_at_s` through a 3 s first-order cell response (the twin's
// tubing), plus white noise of `sigma`.
Closure closure(Gas gas, double slope, double kappa, double sigma, std::uint32_t seed,
                double bubble = 0.0, double bubble_at_s = 0.0) {
  Closure c;
  c.gas = gas;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int i = 0; i <= 300; ++i) {
    const double t = i;
    const double smooth =
        kappa > 0.0 ? 1000.0 + slope / kappa * (1.0 - std::exp(-kappa * t)) : 1000.0 + slope * t;
    const double step =
        t >= bubble_at_s ? bubble * (1.0 - std::exp(-(t - bubble_at_s) / 3.0)) : 0.0;
    c.t_s.push_back(t);
    c.conc.push_back(smooth + step + noise(rng));
  }
  return c;
}

TEST(ConcentrationSteps, ABubbleInACurvedClosureIsFoundWhereAndAsBigAsItIs) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const double at = 60.0 + 10.0 * seed;
    const auto c = closure(Gas::kCh4, 0.9, 0.004, 0.6, seed, 25.0, at);
    const auto steps = detect_steps(c.t_s, c.conc, StepParams{}, 0.6);
    ASSERT_EQ(steps.size(), 1u) << "seed " << seed;
    // The middle of the 10 s gap that holds the cell's response.
    EXPECT_NEAR(steps[0].t_s, at + 3.0, 4.0) << "seed " << seed;
    EXPECT_NEAR(steps[0].size, 25.0, 2.0) << "seed " << seed;
    EXPECT_GT(steps[0].z, 6.0);
  }
}

TEST(ConcentrationSteps, SmoothClosuresOfEveryGasAndBendRaiseNone) {
  int closures = 0;
  for (std::uint32_t seed = 1; seed <= 100; ++seed) {
    for (double kappa : {0.0, 0.002, 0.01}) {
      // CO2 2 ppm/s, CH4 0.9 ppb/s, N2O 0.03 ppb/s at their analyzers' noise.
      for (const auto& [gas, slope, sigma] :
           {std::tuple{Gas::kCo2, 0.36, 3.5}, std::tuple{Gas::kCh4, 0.9, 0.6},
            std::tuple{Gas::kN2o, 0.01, 0.4}}) {
        const auto c = closure(gas, slope, kappa, sigma, seed);
        const auto steps = detect_steps(c.t_s, c.conc, StepParams{}, sigma);
        ASSERT_TRUE(steps.empty()) << to_string(gas) << " seed " << seed << " kappa " << kappa
                                   << ": " << steps.front().size << " at " << steps.front().t_s;
        ++closures;
      }
    }
  }
  EXPECT_EQ(closures, 900);
}

TEST(ConcentrationSteps, ARiseComesOutOfTheFitsAndIsCountedAsEbullition) {
  const auto clean = closure(Gas::kCh4, 0.9, 0.003, 0.6, 3);
  const auto bubbly = closure(Gas::kCh4, 0.9, 0.003, 0.6, 3, 80.0, 140.0);
  const FluxParams p;
  const auto r_clean = compute_flux(clean, p);
  const auto r = compute_flux(bubbly, p);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_TRUE(r.steps[0].removed);
  EXPECT_NEAR(r.steps[0].t_s, 143.0, 4.0);  // since closure, not since the window's start
  EXPECT_NEAR(r.best_flux / r_clean.best_flux, 1.0, 0.03);
  // Without the removal the bubble drags the fit far off.
  FluxParams keep = p;
  keep.steps.remove_rises = false;
  const auto r_kept = compute_flux(bubbly, keep);
  EXPECT_GT(std::abs(r_kept.best_flux / r_clean.best_flux - 1.0), 0.1);
  // What the bubble added, as a flux over the window.
  EXPECT_NEAR(r.step_flux, 80.0 / (r.window_end_s - r.window_start_s + 1.0) * r.flux_term,
              0.05 * r.step_flux);
  bool named = false;
  for (const auto& f : r.flags) named |= f.find("(ebullition)") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(ConcentrationSteps, AFallIsFlaggedAndNeverTakenOut) {
  const auto c = closure(Gas::kCo2, 0.36, 0.002, 3.5, 4, -60.0, 200.0);
  const auto r = compute_flux(c, FluxParams{});
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_LT(r.steps[0].size, -50.0);
  EXPECT_FALSE(r.steps[0].removed);
  EXPECT_EQ(r.step_flux, 0.0);
  FluxParams off;
  off.steps.enabled = false;
  EXPECT_DOUBLE_EQ(r.best_flux, compute_flux(c, off).best_flux);
  bool named = false;
  for (const auto& f : r.flags) named |= f.find("(a leak?)") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(ConcentrationSteps, BadParametersAreRefusedByName) {
  FluxParams p;
  p.steps.min_window_s = 30.0;  // above window_s
  p.steps.threshold_sigma = 0.0;
  const auto errors = p.validate();
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NE(errors[0].find("steps.min_window_s"), std::string::npos) << errors[0];
  EXPECT_NE(errors[1].find("steps.threshold_sigma"), std::string::npos) << errors[1];
}

TEST(ChamberTemperature, TheWindowsFirstReadingSetsTheFluxTerm) {
  auto c = closure(Gas::kCo2, 0.36, 0.0, 3.5, 5);
  const auto at_config = compute_flux(c, FluxParams{});
  // A chamber warming from 290 K by 0.01 K/s; the window starts at 20 s.
  for (double t : c.t_s) c.temperature_k.push_back(t < 10.0 ? NAN : 290.0 + 0.01 * t);
  const auto measured = compute_flux(c, FluxParams{});
  EXPECT_DOUBLE_EQ(measured.temperature_k, 290.2);
  EXPECT_TRUE(measured.temperature_measured);
  EXPECT_FALSE(at_config.temperature_measured);
  Chamber warm = c.chamber;
  warm.temperature_k = 290.2;
  EXPECT_NEAR(measured.flux_term, flux_term(warm, 0.0), 1e-12);
  EXPECT_NEAR(measured.best_flux / at_config.best_flux, 288.15 / 290.2, 1e-9);
  c.temperature_k.pop_back();
  EXPECT_THROW(compute_flux(c, FluxParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace we::gas

namespace we::gas {
namespace {

TEST(ClosureCsv, ReadsTimesConcentrationsAndH2oInTheGasUnits) {
  std::istringstream in("time_s,conc,h2o_ppm\n0,1.950,12000\n1,1.951,12001\r\n\n2, 1.952 ,12002\n");
  const auto c = read_closure_csv(in, "c.csv", Gas::kCh4, 1000.0);  // ppm of CH4 -> ppb
  ASSERT_EQ(c.t_s.size(), 3u);
  EXPECT_DOUBLE_EQ(c.conc[2], 1952.0);
  EXPECT_DOUBLE_EQ(c.h2o_ppm[1], 12001.0);
  EXPECT_EQ(c.gas, Gas::kCh4);
}

TEST(ClosureCsv, BadInputNamesTheLineAndTheField) {
  auto error_of = [](const std::string& text) {
    std::istringstream in(text);
    try {
      read_closure_csv(in, "c.csv", Gas::kCo2, 1.0);
    } catch (const ImportError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error_of(""), "c.csv:1: empty file");
  EXPECT_NE(error_of("t,c\n").find("c.csv:1: expected the header 'time_s,conc'"),
            std::string::npos);
  EXPECT_EQ(error_of("time_s,conc\n0,420\n1,4x0\n"),
            "c.csv:3: field conc: expected a number (got '4x0')");
  EXPECT_EQ(error_of("time_s,conc,h2o_ppm\n0,420\n"), "c.csv:2: expected 3 fields");
}

}  // namespace
}  // namespace we::gas
