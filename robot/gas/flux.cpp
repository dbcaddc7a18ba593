#include "robot/gas/flux.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::gas {

namespace {
constexpr double kGasConstant = 8.314462618;  // R [J mol-1 K-1]
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr auto fmt = common::format_value;

// Gaussian log-likelihood with sigma^2 = RSS / n, and the small-sample AIC
// (AICcmodavg's AICc = -2 logLik + 2 K n / (n - K - 1); K counts sigma).
double aicc(double rss, int n, int k_params) {
  const double sigma2 = std::max(rss / n, 1e-300);
  const double loglik = -0.5 * n * (std::log(2.0 * std::numbers::pi * sigma2) + 1.0);
  return -2.0 * loglik + 2.0 * k_params * n / std::max(1.0, static_cast<double>(n - k_params - 1));
}

struct Line {
  double slope = 0.0;
  double intercept = 0.0;  // at x = 0
  double rss = 0.0;
  double sxx = 0.0;
};

Line ols(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  Line l;
  l.sxx = sxx;
  l.slope = sxx > 0.0 ? sxy / sxx : 0.0;
  l.intercept = my - l.slope * mx;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (l.intercept + l.slope * x[i]);
    l.rss += r * r;
  }
  return l;
}

// The exponential model is linear in (Cs, B) for a fixed kappa:
// f(x) = Cs + B exp(-kappa x). Variable projection (Golub-Pereyra, as HMR's
// "plinear" fit) leaves a one-dimensional search over kappa.
struct ExpAtKappa {
  double cs = 0.0;
  double b = 0.0;
  double rss = std::numeric_limits<double>::infinity();
};

ExpAtKappa fit_at_kappa(const std::vector<double>& x, const std::vector<double>& y, double kappa) {
  std::vector<double> e(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) e[i] = std::exp(-kappa * x[i]);
  const Line l = ols(e, y);
  ExpAtKappa out;
  if (!(l.sxx > 1e-18)) return out;
  out.cs = l.intercept;
  out.b = l.slope;
  out.rss = l.rss;
  return out;
}

}  // namespace

std::string_view to_string(Gas gas) {
  switch (gas) {
    case Gas::kCo2:
      return "co2";
    case Gas::kCh4:
      return "ch4";
    case Gas::kN2o:
      return "n2o";
  }
  return "co2";
}

std::optional<Gas> gas_from_string(std::string_view s) {
  if (s == "co2" || s == "CO2") return Gas::kCo2;
  if (s == "ch4" || s == "CH4") return Gas::kCh4;
  if (s == "n2o" || s == "N2O") return Gas::kN2o;
  return std::nullopt;
}

std::string_view concentration_units(Gas gas) { return gas == Gas::kCo2 ? "ppm" : "ppb"; }
std::string_view flux_units(Gas gas) { return gas == Gas::kCo2 ? "umol m-2 s-1" : "nmol m-2 s-1"; }

double default_precision(Gas gas) {
  switch (gas) {
    case Gas::kCo2:
      return 3.5;
    case Gas::kCh4:
      return 0.6;
    case Gas::kN2o:
      return 0.4;
  }
  return 1.0;
}

std::vector<std::string> FluxParams::validate() const {
  std::vector<std::string> errors;
  auto bad = [&](const char* f, const char* rule, double v) { common::fail(errors, f, rule, v); };
  if (!(dead_band_s >= 0.0)) bad("dead_band_s", "must be >= 0 s", dead_band_s);
  if (!(crop_end_s >= 0.0)) bad("crop_end_s", "must be >= 0 s", crop_end_s);
  if (!(c0_window_s > 0.0)) bad("c0_window_s", "must be > 0 s", c0_window_s);
  if (precision && !(*precision > 0.0)) bad("precision", "must be > 0", *precision);
  if (!(g_factor_limit > 1.0)) bad("g_factor_limit", "must be > 1", g_factor_limit);
  if (!(kappa_ratio_limit > 0.0)) bad("kappa_ratio_limit", "must be > 0", kappa_ratio_limit);
  if (!(p_value_limit > 0.0 && p_value_limit < 1.0))
    bad("p_value_limit", "must be within (0, 1)", p_value_limit);
  if (min_observations < 3) bad("min_observations", "must be >= 3", min_observations);
  return errors;
}

double flux_term(const Chamber& c, double w) {
  // V P / (R T) is mol of air in the chamber; per area it turns a mole-fraction
  // slope (umol/mol/s or nmol/mol/s) into a flux (umol or nmol m-2 s-1).
  return c.volume_m3 * c.pressure_pa * (1.0 - w) / (kGasConstant * c.area_m2 * c.temperature_k);
}

FluxResult compute_flux(const Closure& closure, const FluxParams& params) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument("flux: " + errors.front());
  if (closure.t_s.size() != closure.conc.size() ||
      (!closure.h2o_ppm.empty() && closure.h2o_ppm.size() != closure.t_s.size())) {
    throw std::invalid_argument("flux: closure '" + closure.id + "' has " +
                                std::to_string(closure.t_s.size()) + " times, " +
                                std::to_string(closure.conc.size()) + " concentrations and " +
                                std::to_string(closure.h2o_ppm.size()) + " H2O values");
  }
  const auto& ch = closure.chamber;
  if (!(ch.area_m2 > 0.0 && ch.volume_m3 > 0.0 && ch.pressure_pa > 0.0 && ch.temperature_k > 0.0)) {
    throw std::invalid_argument("flux: closure '" + closure.id +
                                "': chamber area, volume, pressure and temperature "
                                "must be positive (got " +
                                fmt(ch.area_m2) + " m2, " + fmt(ch.volume_m3) + " m3, " +
                                fmt(ch.pressure_pa) + " Pa, " + fmt(ch.temperature_k) + " K)");
  }

  FluxResult out;
  out.id = closure.id;
  out.gas = closure.gas;
  const double prec = params.precision.value_or(default_precision(closure.gas));

  // Samples in order, dry, finite.
  struct Sample {
    double t, c, h2o;
  };
  std::vector<Sample> all;
  for (std::size_t i = 0; i < closure.t_s.size(); ++i) {
    const double h2o = closure.h2o_ppm.empty() ? kNaN : closure.h2o_ppm[i];
    double c = closure.conc[i];
    if (params.dry_correction && std::isfinite(h2o)) c /= 1.0 - h2o * 1e-6;
    if (std::isfinite(closure.t_s[i]) && std::isfinite(c)) all.push_back({closure.t_s[i], c, h2o});
  }
  std::sort(all.begin(), all.end(), [](const Sample& a, const Sample& b) { return a.t < b.t; });
  if (all.empty()) {
    out.flags.push_back("no observations");
    return out;
  }
  const double t_open = all.back().t;
  out.window_start_s = params.dead_band_s;
  out.window_end_s = t_open - params.crop_end_s;
  std::vector<double> x, y;
  double w = 0.0;
  bool have_w = false;
  for (const auto& s : all) {
    if (s.t < out.window_start_s - 1e-9 || s.t > out.window_end_s + 1e-9) continue;
    x.push_back(s.t - out.window_start_s);
    y.push_back(s.c);
    if (!have_w && std::isfinite(s.h2o)) {
      w = s.h2o * 1e-6;  // goFlux: the first H2O of the window
      have_w = true;
    }
  }
  out.n = static_cast<int>(x.size());
  out.flux_term = flux_term(ch, w);
  if (out.n < 3) {
    out.flags.push_back("too few observations (" + std::to_string(out.n) + ")");
    return out;
  }
  const double t_window = x.back() + 1.0;  // goFlux: max(Etime) + 1
  out.mdf = prec / t_window * out.flux_term;
  double tss = 0.0;
  {
    double my = 0.0;
    for (double v : y) my += v;
    my /= out.n;
    for (double v : y) tss += (v - my) * (v - my);
  }

  // Linear model.
  {
    const Line l = ols(x, y);
    auto& lm = out.lm;
    lm.ok = l.sxx > 0.0;
    lm.dcdt_per_s = l.slope;
    lm.intercept = l.intercept;
    lm.rss = l.rss;
    lm.r2 = tss > 0.0 ? 1.0 - l.rss / tss : 0.0;
    lm.r2_adj = 1.0 - (1.0 - lm.r2) * (out.n - 1) / std::max(1, out.n - 2);
    lm.rmse = std::sqrt(l.rss / out.n);
    double mae = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i)
      mae += std::abs(y[i] - (l.intercept + l.slope * x[i]));
    lm.mae = mae / out.n;
    const double se_slope =
        out.n > 2 && l.sxx > 0.0 ? std::sqrt(l.rss / (out.n - 2) / l.sxx) : kNaN;
    lm.se = se_slope * out.flux_term;
    if (se_slope > 0.0) {
      const boost::math::students_t dist(out.n - 2);
      lm.p_value =
          2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(l.slope / se_slope)));
    } else {
      lm.p_value = l.slope != 0.0 ? 0.0 : 1.0;
    }
    lm.aicc = aicc(l.rss, out.n, 3);
    lm.flux = l.slope * out.flux_term;
  }
  // kappa_max = |LM flux| / (MDF t) (Hueppi et al. 2018); the flux term cancels.
  out.kappa_max = std::abs(out.lm.dcdt_per_s) / prec;

  // Exponential model, LI-COR's procedure: fit on the window, C0 from a
  // regression over the first c0_window_s after closure, t0 where f(t0) = C0,
  // flux from f'(t0).
  {
    auto& hm = out.hm;
    const double k_lo = 1e-6;
    const double k_hi = params.cap_kappa ? std::max(out.kappa_max, 2.0 * k_lo) : 1.0;
    // Log-spaced scan for the basin (the RSS surface can be flat or have
    // several minima), then golden-section refinement inside it.
    constexpr int kScan = 96;
    double best_k = k_lo;
    ExpAtKappa best;
    std::vector<double> ks(kScan);
    std::vector<double> rss(kScan);
    for (int i = 0; i < kScan; ++i) {
      ks[i] = k_lo * std::pow(k_hi / k_lo, static_cast<double>(i) / (kScan - 1));
      const auto f = fit_at_kappa(x, y, ks[i]);
      rss[i] = f.rss;
      ++hm.evaluations;
      if (f.rss < best.rss) {
        best = f;
        best_k = ks[i];
      }
    }
    const int ib = static_cast<int>(std::find(ks.begin(), ks.end(), best_k) - ks.begin());
    double a = std::log(ks[std::max(0, ib - 1)]);
    double b = std::log(ks[std::min(kScan - 1, ib + 1)]);
    const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
    double c1 = b - phi * (b - a);
    double c2 = a + phi * (b - a);
    auto f1 = fit_at_kappa(x, y, std::exp(c1));
    auto f2 = fit_at_kappa(x, y, std::exp(c2));
    hm.evaluations += 2;
    for (int it = 0; it < 60 && b - a > 1e-10; ++it) {
      if (f1.rss < f2.rss) {
        b = c2;
        c2 = c1;
        f2 = f1;
        c1 = b - phi * (b - a);
        f1 = fit_at_kappa(x, y, std::exp(c1));
      } else {
        a = c1;
        c1 = c2;
        f1 = f2;
        c2 = a + phi * (b - a);
        f2 = fit_at_kappa(x, y, std::exp(c2));
      }
      ++hm.evaluations;
    }
    const auto& fr = f1.rss < f2.rss ? f1 : f2;
    const double kr = std::exp(f1.rss < f2.rss ? c1 : c2);
    if (fr.rss < best.rss) {
      best = fr;
      best_k = kr;
    }
    hm.ok = std::isfinite(best.rss);
    if (hm.ok) {
      hm.kappa_per_s = best_k;
      hm.cs = best.cs;
      hm.rss = best.rss;
      // C0 from the first seconds after closure, when they were recorded.
      std::vector<double> x0, y0;
      for (const auto& s : all) {
        if (s.t >= 0.0 && s.t <= params.c0_window_s + 1e-9) {
          x0.push_back(s.t);
          y0.push_back(s.c);
        }
      }
      const double f_ws = best.cs + best.b;  // f at the window start
      double c0 = f_ws;
      double t0 = out.window_start_s;
      bool c0_from_regression = false;
      if (x0.size() >= 3 && params.dead_band_s > 0.0) {
        const double c0_reg = ols(x0, y0).intercept;
        const double ratio = (c0_reg - best.cs) / best.b;
        if (ratio > 0.0) {
          c0 = c0_reg;
          t0 = out.window_start_s - std::log(ratio) / best_k;
          c0_from_regression = true;
        } else {
          out.flags.push_back("C0 of the first " + fmt(params.c0_window_s) +
                              " s is outside the exponential model");
        }
      }
      hm.c0 = c0;
      hm.t0_s = t0;
      hm.dcdt0_per_s = best_k * (best.cs - c0);
      hm.flux = hm.dcdt0_per_s * out.flux_term;
      hm.r2 = tss > 0.0 ? 1.0 - best.rss / tss : 0.0;
      hm.rmse = std::sqrt(best.rss / out.n);
      double mae = 0.0;
      for (std::size_t i = 0; i < x.size(); ++i)
        mae += std::abs(y[i] - (best.cs + best.b * std::exp(-best_k * x[i])));
      hm.mae = mae / out.n;
      hm.aicc = aicc(best.rss, out.n, 4);
      // Delta-method SE from the Gauss-Newton covariance of (Cs, B, kappa).
      double jtj[3][3] = {};
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double e = std::exp(-best_k * x[i]);
        const double g[3] = {1.0, e, -best.b * x[i] * e};
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) jtj[r][c] += g[r] * g[c];
        }
      }
      const double det = jtj[0][0] * (jtj[1][1] * jtj[2][2] - jtj[1][2] * jtj[2][1]) -
                         jtj[0][1] * (jtj[1][0] * jtj[2][2] - jtj[1][2] * jtj[2][0]) +
                         jtj[0][2] * (jtj[1][0] * jtj[2][1] - jtj[1][1] * jtj[2][0]);
      if (std::abs(det) > 1e-300 && out.n > 3) {
        double inv[3][3];
        inv[0][0] = (jtj[1][1] * jtj[2][2] - jtj[1][2] * jtj[2][1]) / det;
        inv[0][1] = (jtj[0][2] * jtj[2][1] - jtj[0][1] * jtj[2][2]) / det;
        inv[0][2] = (jtj[0][1] * jtj[1][2] - jtj[0][2] * jtj[1][1]) / det;
        inv[1][0] = inv[0][1];
        inv[1][1] = (jtj[0][0] * jtj[2][2] - jtj[0][2] * jtj[2][0]) / det;
        inv[1][2] = (jtj[0][2] * jtj[1][0] - jtj[0][0] * jtj[1][2]) / det;
        inv[2][0] = inv[0][2];
        inv[2][1] = inv[1][2];
        inv[2][2] = (jtj[0][0] * jtj[1][1] - jtj[0][1] * jtj[1][0]) / det;
        const double s2 = best.rss / (out.n - 3);
        // slope = kappa (Cs - C0) with C0 a fixed input, or -kappa B when C0 = f(window start).
        const double gv[3] = {c0_from_regression ? best_k : 0.0, c0_from_regression ? 0.0 : -best_k,
                              c0_from_regression ? best.cs - c0 : -best.b};
        double var = 0.0;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) var += gv[r] * inv[r][c] * gv[c];
        }
        hm.se = std::sqrt(std::max(0.0, var * s2)) * out.flux_term;
      } else {
        hm.se = kNaN;
      }
      if (params.cap_kappa && best_k >= k_hi * 0.999) out.flags.push_back("kappa at kappa_max");
    } else {
      out.flags.push_back("HM fit failed");
    }
  }

  // Model choice and flags in the manner of goFlux's best.flux().
  auto& lm = out.lm;
  auto& hm = out.hm;
  out.g_factor = (hm.ok && std::abs(lm.flux) > 1e-12) ? hm.flux / lm.flux : kNaN;
  out.best = hm.ok ? "hm" : "lm";
  if (hm.ok) {
    int hm_points = 0;
    int lm_points = 0;
    auto score = [&](double h, double l, double limit) {
      (h > limit && h > l) ? ++hm_points : ++lm_points;
    };
    score(hm.mae, lm.mae, prec);
    score(hm.rmse, lm.rmse, prec);
    score(hm.se / out.flux_term, lm.se / out.flux_term,
          prec / std::sqrt(static_cast<double>(out.n)));
    (hm.aicc > lm.aicc) ? ++hm_points : ++lm_points;
    if (hm_points > lm_points) {
      out.best = "lm";
      out.flags.push_back("noise or fit favours LM (" + std::to_string(hm_points) + ":" +
                          std::to_string(lm_points) + ")");
    }
    if (std::isfinite(out.g_factor) && (std::abs(out.g_factor) > params.g_factor_limit ||
                                        std::abs(out.g_factor) < 1.0 / params.g_factor_limit)) {
      out.best = "lm";
      out.flags.push_back("exaggerated curvature (g-factor " + fmt(out.g_factor) + ")");
    }
    if (out.kappa_max > 0.0 && hm.kappa_per_s / out.kappa_max > params.kappa_ratio_limit) {
      out.best = "lm";
      out.flags.push_back("kappa above kappa_max");
    }
    if (std::abs(hm.flux) < out.mdf && std::abs(lm.flux) >= out.mdf) out.best = "lm";
  }
  out.best_flux = out.best == "hm" ? hm.flux : lm.flux;
  if (std::abs(out.best_flux) < out.mdf) out.flags.push_back("below MDF");
  if (lm.p_value > params.p_value_limit)
    out.flags.push_back("no detectable flux (LM p " + fmt(lm.p_value) + ")");
  if (out.n < params.min_observations) {
    out.flags.push_back("few observations (" + std::to_string(out.n) + " < " +
                        std::to_string(params.min_observations) + ")");
  }
  const double c_first = y.front();
  const double c_last = y.back();
  const double tol = 0.1 * std::abs(c_last - c_first);
  if (std::abs(lm.intercept - c_first) > tol && tol > 0.0) out.flags.push_back("intercept (LM)");
  return out;
}

}  // namespace we::gas
