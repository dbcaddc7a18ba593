#include "robot/gas/flux.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include "cli/flux_command.hpp"
#include "cli/licor_json.hpp"
#include "robot/gas/licor_file.hpp"
#include "tests/test_paths.hpp"

namespace we::gas {
namespace {

// goFlux's MDF.lim for an MDF below one: two significant digits.
double r_signif_for_test(double x) {
  const double e = std::floor(std::log10(std::abs(x)));
  const double f = std::pow(10.0, 1.0 - e);
  return std::nearbyint(x * f) / f;
}

// A closure sampled at 1 Hz from `truth` [gas units] plus seeded white noise.
Closure synthetic(Gas gas, int seconds, double sigma, std::uint32_t seed,
                  const std::function<double(double)>& truth) {
  Closure c;
  c.gas = gas;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int i = 0; i <= seconds; ++i) {
    c.t_s.push_back(i);
    c.conc.push_back(truth(i) + noise(rng));
  }
  return c;
}

TEST(LinearModel, MatchesAHandComputedCase) {
  Closure c;
  c.gas = Gas::kCo2;
  c.t_s = {0, 1, 2, 3, 4};
  c.conc = {1, 3, 2, 5, 4};
  FluxParams p;
  p.dead_band_s = 0.0;
  p.min_observations = 3;
  const auto r = compute_flux(c, p);
  // Sxx = 10, Sxy = 8: slope 0.8, intercept 1.4, RSS 3.6, TSS 10.
  EXPECT_NEAR(r.lm.dcdt_per_s, 0.8, 1e-12);
  EXPECT_NEAR(r.lm.intercept, 1.4, 1e-12);
  EXPECT_NEAR(r.lm.rss, 3.6, 1e-12);
  EXPECT_NEAR(r.lm.r2, 0.64, 1e-12);
  EXPECT_NEAR(r.lm.r2_adj, 0.52, 1e-12);
  EXPECT_NEAR(r.lm.rmse, std::sqrt(3.6 / 5), 1e-12);
  EXPECT_NEAR(r.lm.p_value, 0.10409, 1e-4);  // t = 2.3094 with 3 degrees of freedom
  EXPECT_NEAR(r.lm.aicc, 5 * (std::log(2 * M_PI * 0.72) + 1) + 30, 1e-9);
  EXPECT_NEAR(r.lm.flux, 0.8 * flux_term(c.chamber, 0.0), 1e-12);
  EXPECT_NEAR(r.lm.se, std::sqrt(0.12) * flux_term(c.chamber, 0.0), 1e-12);
}

TEST(FluxTerm, IsTheIdealGasColumnPerArea) {
  Chamber ch{0.0318, 682.96e-6, 101541.0, 12.8077 + 273.15};
  // LI-8200 footer: V P (1 - W) / (R A T) = 0.90521 mol m-2 with W = 13.1478 mmol/mol.
  EXPECT_NEAR(flux_term(ch, 0.0131478), 0.90521, 2e-4);
}

TEST(ExponentialModel, RecoversKnownParameters) {
  Closure c;
  c.gas = Gas::kCh4;
  const double cs = 2100.0, c0 = 2000.0, kappa = 0.01;
  for (int i = 0; i <= 300; ++i) {
    c.t_s.push_back(i);
    c.conc.push_back(cs + (c0 - cs) * std::exp(-kappa * i));
  }
  FluxParams p;
  p.dead_band_s = 0.0;
  p.cap_kappa = false;
  const auto r = compute_flux(c, p);
  ASSERT_TRUE(r.hm.ok);
  EXPECT_NEAR(r.hm.kappa_per_s, kappa, 1e-6);
  EXPECT_NEAR(r.hm.cs, cs, 1e-3);
  EXPECT_NEAR(r.hm.c0, c0, 1e-3);
  EXPECT_NEAR(r.hm.dcdt0_per_s, kappa * (cs - c0), 1e-5);
  EXPECT_LT(r.hm.rss, 1e-6);
  EXPECT_GT(r.g_factor, 1.0);  // the linear slope underestimates a saturating curve
}

// One curve C(t) = Cs + (C0 - Cs) exp(-kappa t) from closure, no noise: each
// reading recovers the slope of the true curve where it reads it, goFlux's at
// the end of the dead band and LI-COR's at t0, where the curve crosses C0.
TEST(ExponentialModel, BothReadingsRecoverTheTrueSlopeWhereTheyReadIt) {
  Closure c;
  c.gas = Gas::kN2o;
  const double cs = 360.0, c0 = 340.0, kappa = 0.004;
  auto truth = [&](double t) { return cs + (c0 - cs) * std::exp(-kappa * t); };
  for (int i = 0; i <= 300; ++i) {
    c.t_s.push_back(i);
    c.conc.push_back(truth(i));
  }
  FluxParams p;
  p.dead_band_s = 20.0;
  p.cap_kappa = false;
  const auto r = compute_flux(c, p);
  ASSERT_TRUE(r.hm_goflux.ok);
  ASSERT_TRUE(r.hm_licor.ok);
  EXPECT_EQ(r.hm.method, HmMethod::kGoflux);  // the default
  EXPECT_DOUBLE_EQ(r.hm.flux, r.hm_goflux.flux);
  EXPECT_NEAR(r.hm_goflux.kappa_per_s, kappa, 1e-7);
  EXPECT_NEAR(r.hm_goflux.t0_s, 20.0, 1e-9);
  EXPECT_NEAR(r.hm_goflux.c0, truth(20.0), 1e-6);
  EXPECT_NEAR(r.hm_goflux.dcdt0_per_s, kappa * (cs - truth(20.0)), 1e-8);
  // The regression over the first 10 s of a curve puts C0 a little above
  // the true value at closure; t0 is where the curve has that value.
  EXPECT_NEAR(r.hm_licor.c0, truth(r.hm_licor.t0_s), 1e-6);
  EXPECT_NEAR(r.hm_licor.t0_s, 0.0, 0.5);
  EXPECT_NEAR(r.hm_licor.dcdt0_per_s, kappa * (cs - truth(r.hm_licor.t0_s)), 1e-8);
  // The two differ by exp(kappa (dead band - t0)): 8 % here.
  EXPECT_NEAR(r.hm_licor.flux / r.hm_goflux.flux, std::exp(kappa * (20.0 - r.hm_licor.t0_s)), 1e-6);
  p.hm_method = HmMethod::kLicor;
  const auto rl = compute_flux(c, p);
  EXPECT_EQ(rl.hm.method, HmMethod::kLicor);
  EXPECT_DOUBLE_EQ(rl.hm.flux, rl.hm_licor.flux);
}

// goFlux's HM.r2 and LM.r2 are adjusted R^2; r2 stays the plain one.
TEST(ExponentialModel, ReportsPlainAndAdjustedR2) {
  const auto r = compute_flux(synthetic(
      Gas::kCo2, 120, 0.5, 9, [](double t) { return 430.0 + 40.0 * (1.0 - std::exp(-0.01 * t)); }));
  const int n = r.n;
  EXPECT_NEAR(r.lm.r2_adj, 1.0 - (1.0 - r.lm.r2) * (n - 1) / (n - 2), 1e-12);
  EXPECT_LT(r.lm.r2_adj, r.lm.r2);
  EXPECT_LT(r.hm.r2_adj, r.hm.r2 + 1e-12);
  EXPECT_GT(r.hm.r2_adj, 0.9);
}

// LI-COR's C0 is a regression over the first seconds: with its window
// widened to a minimum count, no single sample of a noisy closure moves the
// flux by 5 % or flips the model chosen.
TEST(ExponentialModel, NoSingleSampleMovesTheLicorFluxFivePercent) {
  // Noise at the LI-7820's 1 sigma.
  const Closure c = synthetic(Gas::kN2o, 300, 0.4, 21,
                              [](double t) { return 345.0 + 25.0 * (1.0 - std::exp(-0.003 * t)); });
  FluxParams p;
  p.hm_method = HmMethod::kLicor;
  const auto base = compute_flux(c, p);
  ASSERT_TRUE(base.hm.ok);
  double worst = 0.0;
  for (std::size_t k = 0; k < c.t_s.size(); ++k) {
    Closure d = c;
    d.t_s.erase(d.t_s.begin() + static_cast<std::ptrdiff_t>(k));
    d.conc.erase(d.conc.begin() + static_cast<std::ptrdiff_t>(k));
    const auto r = compute_flux(d, p);
    worst = std::max(worst, std::abs(r.hm.flux / base.hm.flux - 1.0));
    EXPECT_EQ(r.best, base.best) << "without sample " << k;
  }
  EXPECT_LT(worst, 0.05);
  // A window of one sample fewer than the minimum: widened, not halved.
  Closure sparse;
  sparse.gas = Gas::kN2o;
  for (std::size_t k = 0; k < c.t_s.size(); ++k) {
    if (c.t_s[k] < 20.0 && static_cast<int>(c.t_s[k]) % 2 == 1) continue;  // 0.5 Hz at first
    sparse.t_s.push_back(c.t_s[k]);
    sparse.conc.push_back(c.conc[k]);
  }
  const auto rs = compute_flux(sparse, p);
  EXPECT_EQ(base.hm.c0_samples, 11);  // 0..10 s at 1 Hz
  EXPECT_EQ(rs.hm.c0_samples, 10);    // 0..18 s at 0.5 Hz, not the 6 of 0..10 s
  EXPECT_NEAR(rs.hm.flux / base.hm.flux, 1.0, 0.05);
}

bool has(const std::string& notes, const std::string& text) {
  return notes.find(text) != std::string::npos;
}

// Every goFlux best.flux() note, each from a closure built to raise it.
TEST(GofluxQuality, EachNoteComesFromTheCaseThatRaisesIt) {
  // Noise above the LI-7810's 3.5 ppm in both models.
  {
    const auto r =
        compute_flux(synthetic(Gas::kCo2, 300, 6.0, 1, [](double t) { return 420.0 + 0.1 * t; }));
    EXPECT_EQ(r.goflux.lm_diagnose, "Noise (LM.RMSE) | Noise (LM.MAE)");
    EXPECT_TRUE(has(r.goflux.hm_diagnose, "Noise (HM.RMSE) | Noise (HM.MAE)"));
  }
  // A straight rise: the extra parameter costs HM its AICc point.
  {
    const auto r =
        compute_flux(synthetic(Gas::kCo2, 300, 1.0, 2, [](double t) { return 420.0 + 0.1 * t; }));
    EXPECT_TRUE(has(r.goflux.quality_check, "AICc")) << r.goflux.quality_check;
    EXPECT_GE(r.goflux.hm_score, 1);
  }
  // Nothing but noise: no detectable flux by p-value and by MDF.
  {
    const auto r = compute_flux(synthetic(Gas::kN2o, 300, 0.4, 3, [](double) { return 335.0; }));
    EXPECT_TRUE(has(r.goflux.lm_diagnose, "No detect. flux (p-val.)")) << r.goflux.lm_diagnose;
    EXPECT_TRUE(has(r.goflux.quality_check, "p-value"));
    EXPECT_TRUE(has(r.goflux.lm_diagnose, "MDF (LM)"));
    EXPECT_NEAR(r.goflux.mdf_lim, r_signif_for_test(r.mdf), 1e-12);
  }
  // A strongly saturating curve: g-factor beyond 2, LM chosen, and the
  // linear intercept far from the first value.
  auto curve = [](double t) { return 400.0 + 100.0 * (1.0 - std::exp(-0.02 * t)); };
  {
    const auto r = compute_flux(synthetic(Gas::kCo2, 300, 0.5, 4, curve));
    EXPECT_GT(r.g_factor, 2.0);
    EXPECT_TRUE(has(r.goflux.hm_diagnose, "Exaggerated curvature (g-fact)"));
    EXPECT_TRUE(has(r.goflux.quality_check, "g-fact. > 2"));
    EXPECT_TRUE(has(r.goflux.quality_check, "Intercept (LM)"));
    EXPECT_EQ(r.best, "lm");
  }
  // The same curve judged against a coarse instrument, kappa uncapped:
  // kappa beyond kappa_max.
  {
    FluxParams p;
    p.precision = 100.0;
    p.cap_kappa = false;
    const auto r = compute_flux(synthetic(Gas::kCo2, 300, 0.5, 4, curve), p);
    EXPECT_TRUE(has(r.goflux.hm_diagnose, "Exaggerated curvature (k.ratio)"));
    EXPECT_TRUE(has(r.goflux.quality_check, "kappa max"));
  }
  // A short closure.
  {
    FluxParams p;
    p.dead_band_s = 0.0;
    const auto r =
        compute_flux(synthetic(Gas::kCo2, 40, 0.5, 5, [](double t) { return 420.0 + 0.2 * t; }), p);
    EXPECT_EQ(r.n, 41);
    EXPECT_TRUE(has(r.goflux.quality_check, "nb.obs"));
  }
  // Two samples after the dead band: neither model.
  {
    const auto r =
        compute_flux(synthetic(Gas::kCo2, 21, 0.5, 7, [](double t) { return 420.0 + 0.2 * t; }));
    EXPECT_EQ(r.n, 2);
    EXPECT_EQ(r.goflux.quality_check, "fluxes are NA");
    EXPECT_EQ(r.goflux.hm_diagnose, "HM.flux is NA");
    EXPECT_EQ(r.goflux.lm_diagnose, "LM.flux is NA");
  }
  // A clean rise raises none.
  {
    const auto r = compute_flux(synthetic(Gas::kCo2, 300, 0.5, 6, [](double t) {
      return 420.0 + 30.0 * (1.0 - std::exp(-0.002 * t));
    }));
    EXPECT_EQ(r.goflux.quality_check, "");
    EXPECT_EQ(r.goflux.hm_diagnose, "");
    EXPECT_EQ(r.goflux.lm_diagnose, "");
    EXPECT_EQ(r.best, "hm");
  }
}

TEST(ExponentialModel, NoisyLinearRiseIsJudgedLinear) {
  Closure c;
  c.gas = Gas::kCo2;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i <= 300; ++i) {
    c.t_s.push_back(i);
    c.conc.push_back(420.0 + 0.05 * i + noise(rng));
  }
  const auto r = compute_flux(c);
  EXPECT_NEAR(r.lm.dcdt_per_s, 0.05, 0.003);
  EXPECT_EQ(r.n, 281);  // 20 s dead band
  EXPECT_LT(r.lm.p_value, 1e-6);
  EXPECT_TRUE(std::isfinite(r.mdf));
  EXPECT_NEAR(r.best_flux, r.lm.flux, std::abs(r.lm.flux) * 0.25);
}

TEST(Flux, FlatSeriesIsFlaggedNotDetectable) {
  Closure c;
  c.gas = Gas::kN2o;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.4);
  for (int i = 0; i <= 300; ++i) {
    c.t_s.push_back(i);
    c.conc.push_back(335.0 + noise(rng));
  }
  const auto r = compute_flux(c);
  bool not_detectable = false;
  for (const auto& f : r.flags) not_detectable |= f.find("no detectable flux") != std::string::npos;
  EXPECT_TRUE(not_detectable);
}

TEST(Flux, MisuseThrowsWithTheValues) {
  Closure c;
  c.t_s = {0, 1};
  c.conc = {1};
  EXPECT_THROW(compute_flux(c), std::invalid_argument);
  c.conc = {1, 2};
  c.chamber.area_m2 = -1;
  EXPECT_THROW(compute_flux(c), std::invalid_argument);
  c.chamber.area_m2 = 0.03;
  const auto r = compute_flux(c);  // two points: a value with a flag, not an exception
  EXPECT_FALSE(r.lm.ok);
  ASSERT_FALSE(r.flags.empty());
}

class SharedData : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::data_dir();
    if (dir_.empty())
      GTEST_SKIP() << "no ../shared/data (set WETEXPLORER_DATA): instrument files not available";
  }
  std::filesystem::path dir_;
};

TEST_F(SharedData, Li7810FileImportsEveryRowInUtc) {
  const auto s = read_licor_data(dir_ / "goflux" / "LI7810.data");
  EXPECT_EQ(s.model, "LI-7810");
  EXPECT_EQ(s.serial, "TG10-01449");
  EXPECT_EQ(s.timezone, "Europe/Copenhagen");
  ASSERT_EQ(s.t_unix_s.size(), 330u);
  // SECONDS 1670229510 = 2022-12-05 08:38:30 UTC (09:38:30 in Copenhagen).
  EXPECT_NEAR(s.t_unix_s.front(), 1670229510.836930990, 1e-6);
  EXPECT_NEAR(s.t_unix_s.back() - s.t_unix_s.front(), 329.0, 0.05);
  EXPECT_EQ(s.units.at("CO2"), "ppm");
  EXPECT_EQ(s.units.at("CH4"), "ppb");
  EXPECT_EQ(s.units.at("H2O"), "ppm");
  EXPECT_NEAR(s.column("CO2")->front(), 459.38455, 1e-9);
  EXPECT_EQ(s.gases().size(), 2u);
  EXPECT_EQ(*parse_iso8601_utc("2022-12-05T08:38:30Z"), 1670229510.0);
}

TEST_F(SharedData, Li7820FileImportsEveryRow) {
  const auto s = read_licor_data(dir_ / "goflux" / "LI7820.data");
  EXPECT_EQ(s.model, "LI-7820");
  ASSERT_EQ(s.t_unix_s.size(), 461u);
  EXPECT_EQ(s.units.at("N2O"), "ppb");
  EXPECT_NEAR(s.column("N2O")->front(), 347.71262, 1e-9);
  EXPECT_NEAR(s.column("CHK")->front(), 93.0, 0.0);  // space-padded checksum
  EXPECT_EQ(*parse_iso8601_utc("2022-09-28 12:37:50+02:00"), 1664361470.0);
}

// goFlux 0.2.1's HM and LM fluxes of the shared closures (324 cm2, 6.0 L,
// goFlux's default 101.325 kPa and 15 C), run by the author on the
// same rows: the whole-second window counts both ends, and the HM reading
// at the end of the dead band agrees to 0.1 % (goFlux's R = 8.314 against
// CODATA's 8.314462618 is 0.006 % of it).
TEST_F(SharedData, GofluxReadingMatchesGofluxOnTheSharedClosures) {
  const Chamber chamber{0.0324, 0.006, 101325.0, 288.15};
  struct Case {
    const char* file;
    const char* start;
    double duration_s, dead_band_s;
    Gas gas;
    int n;
    double goflux_hm;
  };
  for (const Case& k :
       {Case{"LI7810.data", "2022-12-05T08:39:31Z", 190, 10, Gas::kCo2, 181, 1.6161},
        Case{"LI7810.data", "2022-12-05T08:39:31Z", 190, 10, Gas::kCh4, 181, -3.7971},
        Case{"LI7820.data", "2022-09-28T10:38:30Z", 240, 20, Gas::kN2o, 221, 0.03295}}) {
    const auto series = read_licor_data(dir_ / "goflux" / k.file);
    const auto start = parse_iso8601_utc(k.start);
    ASSERT_TRUE(start);
    FluxParams p;
    p.dead_band_s = k.dead_band_s;
    const auto r =
        compute_flux(closure_from_series(series, k.gas, *start, k.duration_s, chamber, k.file), p);
    SCOPED_TRACE(std::string(k.file) + " " + std::string(to_string(k.gas)));
    EXPECT_EQ(r.n, k.n);
    EXPECT_EQ(r.hm.method, HmMethod::kGoflux);
    EXPECT_NEAR(r.hm.flux / k.goflux_hm, 1.0, 1e-3);
    EXPECT_EQ(r.best, "hm");
    // Real closures of real analyzers raise no step (the detector's false
    // alarms, on the only field data here).
    EXPECT_TRUE(r.steps.empty()) << r.steps.front().size << " at " << r.steps.front().t_s;
    // The exact clock loses the last row to its sub-second offset.
    const auto exact = compute_flux(closure_from_series(series, k.gas, *start, k.duration_s,
                                                        chamber, k.file, SampleClock::kExact),
                                    p);
    EXPECT_EQ(exact.n, k.n - 1);
  }
}

// LI-COR's procedure on the Smart Chamber file agrees with its own footer.
TEST_F(SharedData, SmartChamberFluxAgreesWithTheLicorFooter) {
  const auto reps = server::read_smart_chamber_json(dir_ / "goflux" / "LI8200.json");
  ASSERT_EQ(reps.size(), 1u);
  const auto& rep = reps[0];
  EXPECT_EQ(rep.id, "Farum_C_E/REP_1");
  EXPECT_DOUBLE_EQ(rep.dead_band_s, 20.0);
  ASSERT_EQ(rep.closures.size(), 1u);
  ASSERT_EQ(rep.footer.size(), 1u);
  const auto& closure = rep.closures[0];
  EXPECT_EQ(closure.gas, Gas::kN2o);
  EXPECT_EQ(closure.t_s.size(), 180u);
  FluxParams p;
  p.dead_band_s = rep.dead_band_s;
  const auto r = compute_flux(closure, p);
  const auto& licor = rep.footer[0];
  // goFlux takes H2O at the window start, LI-COR at closure (W_o): 0.03 % apart here.
  EXPECT_NEAR(r.flux_term, 0.90521, 5e-4);
  // LI-COR's reading: C0 the intercept of the first 10 s, slope at t0.
  p.hm_method = HmMethod::kLicor;
  const auto rl = compute_flux(closure, p);
  EXPECT_EQ(rl.hm.method, HmMethod::kLicor);
  EXPECT_NEAR(rl.hm.c0, licor.c_o, 1e-3);
  EXPECT_NEAR(rl.hm.flux / licor.f_o, 1.0, 0.05);
  EXPECT_NEAR(rl.hm.t0_s, licor.t_o, 2.0);
  // The least-squares optimum is at least as good as LI-COR's early-stopped fit.
  double rss_licor = 0.0;
  for (std::size_t i = 0; i < closure.t_s.size(); ++i) {
    const double t = closure.t_s[i];
    if (t < r.window_start_s || t > r.window_end_s) continue;
    const double f = licor.c_x + (licor.c_o - licor.c_x) * std::exp(-licor.a * (t - licor.t_o));
    rss_licor += (closure.conc[i] - f) * (closure.conc[i] - f);
  }
  EXPECT_LE(r.hm.rss, rss_licor);
  EXPECT_NEAR(r.hm.r2, licor.r2, 0.02);
}

// The Smart Chamber's volume two ways: the file's TotalVolume (682.96 cm3,
// LI-COR's footer flux uses it) and goFlux's import (ChamVolume 0 taken as
// the Smart Chamber's 4244.1 cm3, plus 318 cm2 x 2 cm of collar).
TEST_F(SharedData, SmartChamberVolumeIsTheFilesOrGofluxs) {
  const auto file = dir_ / "goflux" / "LI8200.json";
  const auto total = server::read_smart_chamber_json(file);
  const auto goflux = server::read_smart_chamber_json(file, server::SmartChamberVolume::kGoflux);
  ASSERT_EQ(total.size(), 1u);
  ASSERT_EQ(goflux.size(), 1u);
  EXPECT_NEAR(total[0].closures[0].chamber.volume_m3, 682.96e-6, 1e-12);
  EXPECT_NEAR(goflux[0].closures[0].chamber.volume_m3, 4880.1e-6, 1e-12);
}

TEST_F(SharedData, GofluxAuxTableImportsEveryRow) {
  const auto rows = server::read_aux((dir_ / "goflux" / "aux_UGGA.txt").string());
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0].id, "733a_B_E");
  EXPECT_EQ(rows[0].start_unix_s, *parse_iso8601_utc("2022-09-28T12:36:00Z"));
  EXPECT_NEAR(rows[0].chamber.area_m2, 0.0324, 1e-12);
  EXPECT_NEAR(rows[0].chamber.volume_m3, 0.00617, 1e-12);
  EXPECT_NEAR(rows[0].chamber.temperature_k, 284.15, 1e-9);
  EXPECT_NEAR(rows[0].chamber.pressure_pa, 99400.0, 1e-6);
  EXPECT_NEAR(rows[5].chamber.volume_m3, 0.00636, 1e-12);
}

TEST(LicorFile, ToleratesRepeatedUnitsAndEmptyRemarks) {
  std::istringstream in(
      "Model:\tLI-7820\nSN:\tX\nSoftware Version:\t1\nTimestamp:\t2022-01-01 "
      "00:00:00\nTimezone:\tUTC\n"
      "DATAH\tSECONDS\tNANOSECONDS\tREMARK\tN2O\n"
      "DATAU\tsecs\tnsecs\t\tppb\n"
      "DATA\t100\t500000000\t\t330.5\n"
      "DATAU\tsecs\tnsecs\t\tppb\n"
      "DATA\t101\t500000000\t\"note\"\t\n");
  const auto s = parse_licor_data(in, "mem");
  ASSERT_EQ(s.t_unix_s.size(), 2u);
  EXPECT_DOUBLE_EQ(s.t_unix_s[1], 101.5);
  EXPECT_TRUE(std::isnan((*s.column("N2O"))[1]));
  EXPECT_EQ(s.remarks[1], "note");
}

TEST(LicorFile, BadInputNamesFileLineAndField) {
  std::istringstream bad_number(
      "DATAH\tSECONDS\tNANOSECONDS\tCO2\nDATAU\ts\tns\tppm\nDATA\t1\t0\t4x0\n");
  try {
    parse_licor_data(bad_number, "f.data");
    FAIL();
  } catch (const ImportError& e) {
    EXPECT_STREQ(e.what(), "f.data:3: field CO2: expected a number (got '4x0')");
  }
  std::istringstream truncated("DATAH\tSECONDS\tNANOSECONDS\tCO2\nDATA\t1\t0\n");
  EXPECT_THROW(parse_licor_data(truncated, "t.data"), ImportError);
  std::istringstream not_licor("hello world\n");
  EXPECT_THROW(parse_licor_data(not_licor, "x.data"), ImportError);
  EXPECT_THROW(read_licor_data("/nonexistent.data"), ImportError);
  EXPECT_FALSE(parse_iso8601_utc("2022-13-01T00:00:00Z"));
  EXPECT_FALSE(parse_iso8601_utc("yesterday"));
}

// Found by tests/fuzz/licor_data_fuzz: a header value of only tabs threw
// std::out_of_range past the documented ImportError, and a column named
// twice in DATAH gave that column two values per row.
TEST(LicorFile, AHeaderOfTabsAndAColumnNamedTwiceAreHandled) {
  std::istringstream tabs("Model:\t\t\nDATAH\tSECONDS\tNANOSECONDS\nDATA\t1\t0\n");
  const auto s = parse_licor_data(tabs, "tabs.data");
  EXPECT_EQ(s.model, "");
  EXPECT_EQ(s.t_unix_s.size(), 1u);
  std::istringstream twice("DATAH\tSECONDS\tNANOSECONDS\tCO2\tCO2\nDATA\t1\t0\t400\t401\n");
  try {
    parse_licor_data(twice, "twice.data");
    FAIL() << "a column named twice was read";
  } catch (const ImportError& e) {
    EXPECT_STREQ(e.what(), "twice.data:1: DATAH names column CO2 twice");
  }
}

}  // namespace
}  // namespace we::gas
