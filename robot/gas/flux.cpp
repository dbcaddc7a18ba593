#include "robot/gas/flux.hpp"

#include <algorithm>
#include <array>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

// The Gauss-Newton covariance of (Cs, B, kappa) of f(x) = Cs + B exp(-kappa x)
// up to sigma^2; false when it is singular.
bool exp_covariance(const std::vector<double>& x, double kappa, double b, double inv[3][3]) {
  double jtj[3][3] = {};
  for (double xi : x) {
    const double e = std::exp(-kappa * xi);
    const double g[3] = {1.0, e, -b * xi * e};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) jtj[r][c] += g[r] * g[c];
    }
  }
  const double det = jtj[0][0] * (jtj[1][1] * jtj[2][2] - jtj[1][2] * jtj[2][1]) -
                     jtj[0][1] * (jtj[1][0] * jtj[2][2] - jtj[1][2] * jtj[2][0]) +
                     jtj[0][2] * (jtj[1][0] * jtj[2][1] - jtj[1][1] * jtj[2][0]);
  if (!(std::abs(det) > 1e-300)) return false;
  inv[0][0] = (jtj[1][1] * jtj[2][2] - jtj[1][2] * jtj[2][1]) / det;
  inv[0][1] = (jtj[0][2] * jtj[2][1] - jtj[0][1] * jtj[2][2]) / det;
  inv[0][2] = (jtj[0][1] * jtj[1][2] - jtj[0][2] * jtj[1][1]) / det;
  inv[1][0] = inv[0][1];
  inv[1][1] = (jtj[0][0] * jtj[2][2] - jtj[0][2] * jtj[2][0]) / det;
  inv[1][2] = (jtj[0][2] * jtj[1][0] - jtj[0][0] * jtj[1][2]) / det;
  inv[2][0] = inv[0][2];
  inv[2][1] = inv[1][2];
  inv[2][2] = (jtj[0][0] * jtj[1][1] - jtj[0][1] * jtj[1][0]) / det;
  return true;
}

// Delta-method SE of a slope whose gradient in (Cs, B, kappa) is g.
double delta_se(const double inv[3][3], const double g[3], double s2) {
  double var = 0.0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) var += g[r] * inv[r][c] * g[c];
  }
  return std::sqrt(std::max(0.0, var * s2));
}

struct TimedSample {
  double t, c, h2o, temperature;
};

// The fitted curve (x since the window start) read both ways, goFlux's and
// LI-COR's, into out.hm_goflux and out.hm_licor.
void fit_both_readings(const std::vector<double>& x, const std::vector<double>& y,
                       const std::vector<TimedSample>& all, double tss, double kappa,
                       const ExpAtKappa& fit, const FluxParams& params, FluxResult& out) {
  const int n = out.n;
  ExponentialFit common;
  common.ok = true;
  common.kappa_per_s = kappa;
  common.cs = fit.cs;
  common.rss = fit.rss;
  common.r2 = tss > 0.0 ? 1.0 - fit.rss / tss : 0.0;
  common.rmse = std::sqrt(fit.rss / n);
  // goFlux's HM.r2: the adjusted R^2 of a regression of the fitted values on
  // the measured ones.
  std::vector<double> fitted(x.size());
  double mae = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    fitted[i] = fit.cs + fit.b * std::exp(-kappa * x[i]);
    mae += std::abs(y[i] - fitted[i]);
  }
  common.mae = mae / n;
  const Line on_measured = ols(y, fitted);
  double fss = 0.0;
  {
    double mf = 0.0;
    for (double v : fitted) mf += v;
    mf /= n;
    for (double v : fitted) fss += (v - mf) * (v - mf);
  }
  const double r2_fm = fss > 0.0 ? 1.0 - on_measured.rss / fss : 0.0;
  common.r2_adj = 1.0 - (1.0 - r2_fm) * (n - 1) / std::max(1, n - 2);
  common.aicc = aicc(fit.rss, n, 4);
  double inv[3][3];
  const bool have_cov = n > 3 && exp_covariance(x, kappa, fit.b, inv);
  const double s2 = n > 3 ? fit.rss / (n - 3) : kNaN;

  // goFlux: C0 = f(window start), slope -kappa B there.
  auto& g = out.hm_goflux;
  g = common;
  g.method = HmMethod::kGoflux;
  g.c0 = fit.cs + fit.b;
  g.t0_s = out.window_start_s;
  g.dcdt0_per_s = -kappa * fit.b;
  g.flux = g.dcdt0_per_s * out.flux_term;
  {
    const double grad[3] = {0.0, -kappa, -fit.b};
    g.se = have_cov ? delta_se(inv, grad, s2) * out.flux_term : kNaN;
  }

  // LI-COR: C0 measured at closure (the intercept of a regression over the
  // first c0_window_s after it, which matches the Smart Chamber footer's C_o
  // to 0.001 ppb), the slope read at t0 where the curve crosses C0. The
  // window is widened until it holds c0_min_samples, so that a sample more
  // or less at its edge (a clock's sub-second offset) cannot halve it.
  auto& l = out.hm_licor;
  l = common;
  l.method = HmMethod::kLicor;
  double c0 = fit.cs + fit.b;
  double t0 = out.window_start_s;
  bool c0_measured = false;
  if (params.dead_band_s > 0.0) {
    std::vector<double> x0, y0;
    for (const auto& smp : all) {
      if (smp.t < 0.0) continue;
      if (smp.t > params.c0_window_s + 1e-9 && static_cast<int>(x0.size()) >= params.c0_min_samples)
        break;
      x0.push_back(smp.t);
      y0.push_back(smp.c);
    }
    if (x0.size() >= 3) {
      const double c0_reg = ols(x0, y0).intercept;
      const double ratio = (c0_reg - fit.cs) / fit.b;
      if (ratio > 0.0) {
        c0 = c0_reg;
        t0 = out.window_start_s - std::log(ratio) / kappa;
        c0_measured = true;
        l.c0_samples = static_cast<int>(x0.size());
      } else {
        out.flags.push_back("C0 of the first " + fmt(params.c0_window_s) +
                            " s is outside the exponential model");
      }
    }
  }
  l.c0 = c0;
  l.t0_s = t0;
  l.dcdt0_per_s = kappa * (fit.cs - c0);
  l.flux = l.dcdt0_per_s * out.flux_term;
  {
    // C0 taken as an input when measured; else f(window start) as goFlux.
    const double grad[3] = {c0_measured ? kappa : 0.0, c0_measured ? 0.0 : -kappa,
                            c0_measured ? fit.cs - c0 : -fit.b};
    l.se = have_cov ? delta_se(inv, grad, s2) * out.flux_term : kNaN;
  }
}

// R's as.character() of a double (15 significant digits, fixed unless
// scientific is narrower), and goFlux's nb.decimal() on it: the characters
// after the integer part and the point. goFlux rounds every comparison of
// best.flux() to the decimals of the instrument precision this way.
int r_decimals(double x) {
  const double a = std::abs(x);
  if (!std::isfinite(a) || a == 0.0) return 0;
  int digits = 15;
  char buf[64];
  for (int d = 1; d <= 15; ++d) {
    std::snprintf(buf, sizeof buf, "%.*e", d - 1, a);
    if (std::strtod(buf, nullptr) == a) {
      digits = d;
      break;
    }
  }
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, a);
  const int exp10 = std::atoi(std::strchr(buf, 'e') + 1);
  const int fixed_decimals = std::max(0, digits - 1 - exp10);
  const int int_chars = exp10 >= 0 ? exp10 + 1 : 1;  // floor(a) printed
  const int fixed_width = int_chars + (fixed_decimals > 0 ? 1 + fixed_decimals : 0);
  const int sci_width = digits + (digits > 1 ? 1 : 0) + 4;  // "2.3e-05"
  return fixed_width <= sci_width ? fixed_decimals : std::max(0, sci_width - 1 - int_chars);
}

double r_round(double x, int decimals) {
  const double f = std::pow(10.0, decimals);
  return std::nearbyint(x * f) / f;
}

double r_signif(double x, int digits) {
  if (x == 0.0 || !std::isfinite(x)) return x;
  const int e = static_cast<int>(std::floor(std::log10(std::abs(x))));
  return r_round(x, digits - 1 - e);
}

void note(std::string& to, const std::string& text) { to += (to.empty() ? "" : " | ") + text; }

// goFlux's best.flux() with its default criteria (MAE, RMSE, SE, AICc,
// g.factor, kappa, MDF, nb.obs, intercept, p-value), in its order and with
// its texts (R/best.flux.R, goFlux 0.2.1). c_first and c_last are the first
// and last measured values of the window (goFlux's C0 and Ct).
void apply_best_flux(FluxResult& out, double prec, double c_first, double c_last,
                     const FluxParams& params) {
  auto& q = out.goflux;
  const auto& lm = out.lm;
  const auto& hm = out.hm;
  out.best = "hm";
  const int d = r_decimals(prec);
  auto rd = [d](double v) { return r_round(v, d); };
  // One criterion: a point to HM when HM is above the limit and worse than
  // LM, else to LM; goFlux compares the SEs in flux units with a limit in
  // concentration units, copied as is.
  auto criterion = [&](double h, double l, double limit, const char* name, const char* lm_text,
                       const char* hm_text) {
    const bool against_hm = rd(h) > rd(limit) && rd(h) > rd(l);
    against_hm ? ++q.hm_score : ++q.lm_score;
    if (rd(l) > rd(limit)) note(q.lm_diagnose, lm_text);
    if (rd(h) > rd(limit)) note(q.hm_diagnose, hm_text);
    if (against_hm) note(q.quality_check, name);
  };
  if (hm.ok) {
    criterion(hm.rmse, lm.rmse, prec, "RMSE", "Noise (LM.RMSE)", "Noise (HM.RMSE)");
    criterion(hm.mae, lm.mae, prec, "MAE", "Noise (LM.MAE)", "Noise (HM.MAE)");
    criterion(hm.se, lm.se, prec / std::sqrt(static_cast<double>(out.n)), "SE", "Noise (LM.SE)",
              "Noise (HM.SE)");
    const bool aicc_against_hm = hm.aicc > lm.aicc;
    aicc_against_hm ? ++q.hm_score : ++q.lm_score;
    if (aicc_against_hm) note(q.quality_check, "AICc");
    if (q.hm_score > q.lm_score) out.best = "lm";
    // g-factor, both ways.
    const double g = std::abs(out.g_factor);
    if (std::isfinite(g) && g > params.g_factor_limit) {
      out.best = "lm";
      note(q.hm_diagnose, "Exaggerated curvature (g-fact)");
      note(q.quality_check, "g-fact. > " + fmt(params.g_factor_limit));
    }
    if (std::isfinite(g) && params.g_factor_limit > 1.0 && g < 1.0 / params.g_factor_limit) {
      out.best = "lm";
      note(q.hm_diagnose, "Exaggerated curvature (g-fact)");
      note(q.quality_check, "g-fact. < " + fmt(1.0 / params.g_factor_limit));
    }
    if (out.kappa_max > 0.0 &&
        std::abs(hm.kappa_per_s / out.kappa_max) > params.kappa_ratio_limit) {
      out.best = "lm";
      note(q.hm_diagnose, "Exaggerated curvature (k.ratio)");
      note(q.quality_check, "kappa max");
    }
  }
  if (lm.p_value > params.p_value_limit) {
    note(q.lm_diagnose, "No detect. flux (p-val.)");
    note(q.quality_check, "p-value");
  }
  // MDF, rounded as goFlux: two significant digits, or one decimal when
  // the MDF is a whole number at one digit.
  q.mdf_lim = r_decimals(r_signif(out.mdf, 1)) != 0 ? r_signif(out.mdf, 2) : r_round(out.mdf, 1);
  const int md = r_decimals(q.mdf_lim);
  const bool lm_below = r_round(std::abs(lm.flux), md) < q.mdf_lim;
  const bool hm_below = hm.ok && r_round(std::abs(hm.flux), md) < q.mdf_lim;
  if (hm_below && !lm_below) out.best = "lm";
  if (lm_below) note(q.lm_diagnose, "MDF (LM)");
  if (hm_below) note(q.hm_diagnose, "MDF (HM)");
  if (hm_below && lm_below) note(q.quality_check, "MDF");
  if (hm_below && !lm_below) note(q.quality_check, "MDF (HM)");
  // Intercepts within 10 % of the concentration change of the first value.
  const double lo = c_first - 0.1 * std::abs(c_last - c_first);
  const double hi = c_first + 0.1 * std::abs(c_last - c_first);
  auto within = [&](double c) { return c >= lo && c <= hi; };
  const bool hm_in = hm.ok && within(hm.c0);
  const bool lm_in = within(lm.intercept);
  if (hm.ok && !hm_in && lm_in) {
    note(q.hm_diagnose, "Intercept (HM)");
    note(q.quality_check, "Intercept (HM)");
  }
  if (!lm_in && hm_in) {
    note(q.lm_diagnose, "Intercept (LM)");
    note(q.quality_check, "Intercept (LM)");
  }
  if (!lm_in && hm.ok && !hm_in) note(q.quality_check, "Intercept");
  if (out.n < params.min_observations) note(q.quality_check, "nb.obs");
  if (!hm.ok) {
    out.best = lm.ok ? "lm" : out.best;
    q.hm_diagnose = "HM.flux is NA";
    if (lm.ok) q.quality_check = "HM.flux is NA";
  }
  if (!lm.ok) q.lm_diagnose = "LM.flux is NA";
  if (!lm.ok && !hm.ok) q.quality_check = "fluxes are NA";
}

}  // namespace

std::string_view to_string(HmMethod method) {
  return method == HmMethod::kGoflux ? "goflux" : "licor";
}

std::optional<HmMethod> hm_method_from_string(std::string_view s) {
  if (s == "goflux") return HmMethod::kGoflux;
  if (s == "licor") return HmMethod::kLicor;
  return std::nullopt;
}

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
  if (c0_min_samples < 3) bad("c0_min_samples", "must be >= 3", c0_min_samples);
  if (precision && !(*precision > 0.0)) bad("precision", "must be > 0", *precision);
  if (!(g_factor_limit > 1.0)) bad("g_factor_limit", "must be > 1", g_factor_limit);
  if (!(kappa_ratio_limit > 0.0)) bad("kappa_ratio_limit", "must be > 0", kappa_ratio_limit);
  if (!(p_value_limit > 0.0 && p_value_limit < 1.0))
    bad("p_value_limit", "must be within (0, 1)", p_value_limit);
  if (min_observations < 3) bad("min_observations", "must be >= 3", min_observations);
  const auto step_errors = steps.validate();
  errors.insert(errors.end(), step_errors.begin(), step_errors.end());
  return errors;
}

std::vector<std::string> StepParams::validate() const {
  std::vector<std::string> errors;
  common::require_positive(errors, "steps.window_s", window_s);
  if (!(min_window_s > 0.0 && min_window_s <= window_s))
    common::fail(errors, "steps.min_window_s", "must be within (0, window_s]", min_window_s);
  common::require_non_negative(errors, "steps.gap_s", gap_s);
  common::require_non_negative(errors, "steps.response_tau_s", response_tau_s);
  common::require_positive(errors, "steps.threshold_sigma", threshold_sigma);
  common::require_non_negative(errors, "steps.min_precisions", min_precisions);
  return errors;
}

namespace {

/// The strongest jump between two lines of one slope over the samples, as
/// StepParams says; false when none passes.
/// `step` taken out of the series: the samples of its span left out, those
/// after it lowered by its jump.
void take_out(const ConcentrationStep& step, std::vector<double>& t, std::vector<double>& y) {
  std::vector<double> kept_t, kept_y;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= step.from_s && t[i] < step.to_s) continue;
    kept_t.push_back(t[i]);
    kept_y.push_back(t[i] >= step.from_s ? y[i] - step.size : y[i]);
  }
  t = std::move(kept_t);
  y = std::move(kept_y);
}

bool strongest_step(const std::vector<double>& t_in, const std::vector<double>& y,
                    const StepParams& params, double sigma, double min_jump,
                    ConcentrationStep* out) {
  const std::size_t n = t_in.size();
  // Times scaled about the middle (100 s units) keep the sums of t^4 well
  // conditioned.
  const double t_mid = 0.5 * (t_in.front() + t_in.back());
  // Prefix sums of u^k (k = 0..4), y u^k (k = 0..2) and y^2, u = (t - mid) / 100.
  std::array<std::vector<double>, 5> su;
  std::array<std::vector<double>, 3> syu;
  std::vector<double> syy(n + 1, 0.0);
  for (auto& v : su) v.assign(n + 1, 0.0);
  for (auto& v : syu) v.assign(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = (t_in[i] - t_mid) / 100.0;
    double p = 1.0;
    for (std::size_t k = 0; k < 5; ++k, p *= u) {
      su[k][i + 1] = su[k][i] + p;
      if (k < 3) syu[k][i + 1] = syu[k][i] + y[i] * p;
    }
    syy[i + 1] = syy[i] + y[i] * y[i];
  }
  const auto& t = t_in;
  auto first_at = [&](double time) {
    return static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), time - 1e-9) - t.begin());
  };
  // y = a + b u + c u^2 + jump h over samples [l0, l1) and [r0, r1), h = 1
  // on the right: a quadratic takes the closure's bend, the jump the step.
  // The normal equations by Gauss-Jordan; the jump's variance is
  // (M^-1)_33 sigma^2. False when a side has under 4 samples, or when the
  // fit leaves more than twice the noise (rms): a window that holds another
  // step is no test of this one.
  auto fit_jump = [&](std::size_t l0, std::size_t l1, std::size_t r0, std::size_t r1, double* jump,
                      double* z, bool check_rss) {
    if (l1 < l0 + 4 || r1 < r0 + 4) return false;
    auto sum = [&](const std::vector<double>& v) { return v[l1] - v[l0] + v[r1] - v[r0]; };
    auto right = [&](const std::vector<double>& v) { return v[r1] - v[r0]; };
    double m[4][9] = {};
    const double s[5] = {sum(su[0]), sum(su[1]), sum(su[2]), sum(su[3]), sum(su[4])};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m[r][c] = s[r + c];
    for (int k = 0; k < 3; ++k) m[k][3] = m[3][k] = right(su[static_cast<std::size_t>(k)]);
    m[3][3] = right(su[0]);
    const double rhs[4] = {sum(syu[0]), sum(syu[1]), sum(syu[2]), right(syu[0])};
    for (int r = 0; r < 4; ++r) {
      m[r][4] = rhs[r];
      m[r][5 + r] = 1.0;  // the identity, becoming M^-1
    }
    for (int c = 0; c < 4; ++c) {
      int piv = c;
      for (int r = c + 1; r < 4; ++r)
        if (std::abs(m[r][c]) > std::abs(m[piv][c])) piv = r;
      if (!(std::abs(m[piv][c]) > 1e-12)) return false;
      if (piv != c)
        for (int k = 0; k < 9; ++k) std::swap(m[c][k], m[piv][k]);
      const double d = m[c][c];
      for (int k = 0; k < 9; ++k) m[c][k] /= d;
      for (int r = 0; r < 4; ++r) {
        if (r == c) continue;
        const double f = m[r][c];
        for (int k = 0; k < 9; ++k) m[r][k] -= f * m[c][k];
      }
    }
    double rss = sum(syy);
    for (int r = 0; r < 4; ++r) rss -= m[r][4] * rhs[r];
    const double dof = static_cast<double>(l1 - l0 + r1 - r0) - 4.0;
    if (check_rss && dof > 0.0 && rss / dof > 4.0 * sigma * sigma) return false;
    *jump = m[3][4];
    *z = *jump / (sigma * std::sqrt(std::max(m[3][8], 0.0)));
    return true;
  };
  // A large step outlasts the gap: through a first-order response its tail
  // is below the noise only response_tau_s ln(|jump| / sigma) after the
  // step began. Each candidate is fitted once to find its size, then again
  // with its right window beyond that tail, and only that fit is judged.
  auto tail_end_of = [&](double from, double jump) {
    return from + params.response_tau_s * std::log(std::max(std::abs(jump) / sigma, 1.0));
  };
  bool found = false;
  double best_z = 0.0;
  // Two bubbles a few seconds apart leave no clean window between them:
  // each candidate is also tried with a gap two and three times as long,
  // which holds both (one rise, their sum).
  for (std::size_t j = 0; j < n; ++j) {  // the gap starts at each sample
    for (int widen = 1; widen <= 3; ++widen) {
      const double gap = params.gap_s * widen;
      // Windows of equal length on both sides, so that the fit is centred
      // on the gap.
      const double tau = t[j];
      const double right_from = tau + gap;
      const double w = std::min({params.window_s, tau - t.front(), t.back() - right_from});
      if (w < params.min_window_s - 1e-9) continue;
      const std::size_t l0 = first_at(tau - w);
      double jump = 0.0, z = 0.0;
      if (!fit_jump(l0, j, first_at(right_from), first_at(right_from + w + 2e-9), &jump, &z, false))
        continue;
      double to = right_from;
      const double tail_end = tail_end_of(tau, jump);
      if (tail_end > right_from) {
        const double wr = std::min(w, t.back() - tail_end);
        if (wr < params.min_window_s - 1e-9) continue;  // its tail runs past the data
        if (!fit_jump(l0, j, first_at(tail_end), first_at(tail_end + wr + 2e-9), &jump, &z, true))
          continue;
        to = tail_end;
      } else if (!fit_jump(l0, j, first_at(right_from), first_at(right_from + w + 2e-9), &jump, &z,
                           true)) {
        continue;
      }
      if (std::abs(z) >= params.threshold_sigma && std::abs(jump) >= min_jump &&
          std::abs(z) > best_z) {
        best_z = std::abs(z);
        *out = {tau + 0.5 * gap, jump, z, tau, to, false};
        found = true;
      }
    }
  }
  if (!found) return false;
  return true;
}

}  // namespace

std::vector<ConcentrationStep> detect_steps(const std::vector<double>& t_s,
                                            const std::vector<double>& conc,
                                            const StepParams& params, double precision) {
  std::vector<ConcentrationStep> out;
  const std::size_t n = t_s.size();
  if (!params.enabled || n < 12 || conc.size() != n) return out;
  // The noise from first differences: a smooth curve's slope is nearly
  // constant from one sample to the next, so the spread of the differences
  // about their median is the noise's (times sqrt 2), and a step is an
  // outlier or two among them (MAD x 1.4826: sigma of a normal).
  std::vector<double> d(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) d[i] = conc[i + 1] - conc[i];
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double md = median(d);
  for (auto& v : d) v = std::abs(v - md);
  // Floored at half the analyzer's precision: quantised or patterned
  // readings can make the median difference exact, and a noise of zero
  // would refuse every window (and make every jump infinitely significant).
  const double sigma = std::max(1.4826 * median(d) / std::sqrt(2.0), 0.5 * precision);
  const double min_jump = params.min_precisions * precision;
  // Greedy: the strongest step, then the series without it (the gap left
  // out, the rest lowered by the jump), and again. A step seen from windows
  // that only partly hold it is weaker than from the window centred on it,
  // so one bubble is found once; two close ones are found one by one.
  std::vector<double> t = t_s, y = conc;
  ConcentrationStep step;
  for (int found = 0; found < 20 && strongest_step(t, y, params, sigma, min_jump, &step); ++found) {
    out.push_back(step);
    take_out(step, t, y);
  }
  std::sort(out.begin(), out.end(),
            [](const ConcentrationStep& a, const ConcentrationStep& b) { return a.t_s < b.t_s; });
  // A large step's response outlasts the gap (a 1000 ppb bubble through a
  // 3 s mixing time is still 36 ppb high 10 s on), and the rest passes as
  // a second step of the same sign right after it: one step, summed, its
  // span from the first gap to the last.
  std::vector<ConcentrationStep> merged;
  for (const auto& st : out) {
    if (!merged.empty() && (merged.back().size > 0.0) == (st.size > 0.0) &&
        st.from_s - merged.back().to_s <= params.window_s &&
        std::abs(st.size) < std::abs(merged.back().size)) {
      auto& m = merged.back();
      m.size += st.size;
      m.to_s = std::max(m.to_s, st.to_s);
      m.z = std::max(std::abs(m.z), std::abs(st.z)) * (m.size > 0.0 ? 1.0 : -1.0);
      continue;
    }
    merged.push_back(st);
  }
  // A small step of the other sign beside a large one is what is left of
  // the large one's response once its jump is taken out (the response is
  // not exactly first order, the jump's estimate is not exact): dropped.
  std::vector<ConcentrationStep> kept;
  for (const auto& st : merged) {
    const bool residue = std::any_of(merged.begin(), merged.end(), [&](const auto& big) {
      return (big.size > 0.0) != (st.size > 0.0) && std::abs(big.size) >= 3.0 * std::abs(st.size) &&
             st.from_s <= big.to_s + params.window_s && st.to_s >= big.from_s - params.window_s;
    });
    if (!residue) kept.push_back(st);
  }
  return kept;
}

Closure closure_of(Gas gas, const std::vector<ClosureSample>& samples, const Chamber& chamber,
                   std::string id) {
  Closure c;
  c.id = std::move(id);
  c.gas = gas;
  c.chamber = chamber;
  const double ClosureSample::*member = gas == Gas::kCo2   ? &ClosureSample::co2_ppm
                                        : gas == Gas::kCh4 ? &ClosureSample::ch4_ppb
                                                           : &ClosureSample::n2o_ppb;
  for (const auto& p : samples) {
    if (!std::isfinite(p.*member)) continue;
    c.t_s.push_back(p.t_s);
    c.conc.push_back(p.*member);
    c.h2o_ppm.push_back(p.h2o_ppm);
    c.temperature_k.push_back(p.chamber_temperature_k);
  }
  return c;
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
      (!closure.h2o_ppm.empty() && closure.h2o_ppm.size() != closure.t_s.size()) ||
      (!closure.temperature_k.empty() && closure.temperature_k.size() != closure.t_s.size())) {
    throw std::invalid_argument("flux: closure '" + closure.id + "' has " +
                                std::to_string(closure.t_s.size()) + " times, " +
                                std::to_string(closure.conc.size()) + " concentrations, " +
                                std::to_string(closure.h2o_ppm.size()) + " H2O values and " +
                                std::to_string(closure.temperature_k.size()) + " temperatures");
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
  std::vector<TimedSample> all;
  for (std::size_t i = 0; i < closure.t_s.size(); ++i) {
    const double h2o = closure.h2o_ppm.empty() ? kNaN : closure.h2o_ppm[i];
    const double temperature = closure.temperature_k.empty() ? kNaN : closure.temperature_k[i];
    double c = closure.conc[i];
    if (params.dry_correction && std::isfinite(h2o)) c /= 1.0 - h2o * 1e-6;
    if (std::isfinite(closure.t_s[i]) && std::isfinite(c))
      all.push_back({closure.t_s[i], c, h2o, temperature});
  }
  std::sort(all.begin(), all.end(),
            [](const TimedSample& a, const TimedSample& b) { return a.t < b.t; });
  if (all.empty()) {
    out.flags.push_back("no observations");
    out.goflux.hm_diagnose = "HM.flux is NA";
    out.goflux.lm_diagnose = "LM.flux is NA";
    out.goflux.quality_check = "fluxes are NA";
    return out;
  }
  const double t_open = all.back().t;
  out.window_start_s = params.dead_band_s;
  out.window_end_s = t_open - params.crop_end_s;
  std::vector<double> x, y;
  double w = 0.0;
  bool have_w = false;
  Chamber chamber = ch;
  bool have_temperature = false;
  for (const auto& s : all) {
    if (s.t < out.window_start_s - 1e-9 || s.t > out.window_end_s + 1e-9) continue;
    x.push_back(s.t - out.window_start_s);
    y.push_back(s.c);
    if (!have_w && std::isfinite(s.h2o)) {
      w = s.h2o * 1e-6;  // goFlux: the first H2O of the window
      have_w = true;
    }
    if (!have_temperature && std::isfinite(s.temperature) && s.temperature > 0.0) {
      chamber.temperature_k = s.temperature;  // and the first Tcham
      have_temperature = true;
    }
  }
  out.temperature_k = chamber.temperature_k;
  out.temperature_measured = have_temperature;
  out.flux_term = flux_term(chamber, w);
  // Steps: found on the window's samples, rises taken out before the fits.
  out.steps = detect_steps(x, y, params.steps, prec);
  double risen = 0.0;
  if (!out.steps.empty()) {
    auto removable = [&](const ConcentrationStep& st) {
      return params.steps.remove_rises && st.size > 0.0;
    };
    std::vector<double> kept_x = x, kept_y = y;
    for (const auto& st : out.steps)
      if (removable(st)) take_out(st, kept_x, kept_y);
    const bool applied =
        kept_x.size() >= 3 && std::any_of(out.steps.begin(), out.steps.end(), removable);
    if (applied) {
      x = std::move(kept_x);
      y = std::move(kept_y);
    }
    for (auto& st : out.steps) {
      st.removed = applied && removable(st);
      if (st.removed) risen += st.size;
      st.t_s += out.window_start_s;
      st.from_s += out.window_start_s;
      st.to_s += out.window_start_s;
      std::string text = std::string(st.size > 0.0 ? "rise" : "fall") + " of " + fmt(st.size) +
                         " " + std::string(concentration_units(closure.gas)) + " at " +
                         fmt(st.t_s) + " s";
      if (st.size > 0.0 && closure.gas == Gas::kCh4) text += " (ebullition)";
      if (st.size < 0.0) text += " (a leak?)";
      if (st.removed) text += ", taken out of the fits";
      out.flags.push_back(text);
    }
  }
  out.n = static_cast<int>(x.size());
  if (out.n < 3) {
    out.flags.push_back("too few observations (" + std::to_string(out.n) + ")");
    out.goflux.hm_diagnose = "HM.flux is NA";  // goFlux fits neither model below 3
    out.goflux.lm_diagnose = "LM.flux is NA";
    out.goflux.quality_check = "fluxes are NA";
    return out;
  }
  const double t_window = x.back() + 1.0;  // goFlux: max(Etime) + 1
  out.mdf = prec / t_window * out.flux_term;
  out.step_flux = risen / t_window * out.flux_term;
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

  // Exponential model: one least-squares fit on the window with kappa in
  // [0, kappa_max] (goFlux's bound; its two fits, unbounded and bounded,
  // keep the smaller kappa, which is this constrained optimum), read both
  // ways by fit_both_readings().
  {
    int evaluations = 0;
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
      ++evaluations;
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
    evaluations += 2;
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
      ++evaluations;
    }
    const auto& fr = f1.rss < f2.rss ? f1 : f2;
    const double kr = std::exp(f1.rss < f2.rss ? c1 : c2);
    if (fr.rss < best.rss) {
      best = fr;
      best_k = kr;
    }
    if (std::isfinite(best.rss)) {
      fit_both_readings(x, y, all, tss, best_k, best, params, out);
      out.hm_goflux.evaluations = out.hm_licor.evaluations = evaluations;
    } else {
      out.flags.push_back("HM fit failed");
    }
    if (params.cap_kappa && out.hm_goflux.ok && best_k >= k_hi * 0.999)
      out.flags.push_back("kappa at kappa_max");
    out.hm = params.hm_method == HmMethod::kGoflux ? out.hm_goflux : out.hm_licor;
  }

  // Model choice and notes as goFlux's best.flux() (v0.2.1, all criteria).
  auto& lm = out.lm;
  auto& hm = out.hm;
  out.g_factor = (hm.ok && std::abs(lm.flux) > 1e-12) ? hm.flux / lm.flux : kNaN;
  apply_best_flux(out, prec, y.front(), y.back(), params);
  if (out.goflux.hm_score > out.goflux.lm_score) {
    out.flags.push_back("noise or fit favours LM (" + std::to_string(out.goflux.hm_score) + ":" +
                        std::to_string(out.goflux.lm_score) + ")");
  }
  if (hm.ok && std::isfinite(out.g_factor) &&
      (std::abs(out.g_factor) > params.g_factor_limit ||
       std::abs(out.g_factor) < 1.0 / params.g_factor_limit)) {
    out.flags.push_back("exaggerated curvature (g-factor " + fmt(out.g_factor) + ")");
  }
  if (hm.ok && out.kappa_max > 0.0 &&
      std::abs(hm.kappa_per_s / out.kappa_max) > params.kappa_ratio_limit) {
    out.flags.push_back("kappa above kappa_max");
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
