#include "robot/runtime/sampling_cycle.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::runtime {

std::vector<std::string> SamplingParams::validate() const {
  std::vector<std::string> errors;
  auto positive = [&](const char* name, double v) { common::require_positive(errors, name, v); };
  positive("closure_s", closure_s);
  positive("max_tcp_ring_distance_m", max_tcp_ring_distance_m);
  positive("chamber.area_m2", chamber.area_m2);
  positive("chamber.volume_m3", chamber.volume_m3);
  positive("chamber.pressure_pa", chamber.pressure_pa);
  positive("chamber.temperature_k", chamber.temperature_k);
  positive("gas_poll_hz", gas_poll_hz);
  positive("analyzer_silence_s", analyzer_silence_s);
  positive("lift_timeout_s", lift_timeout_s);
  common::add_prefixed(errors, "flux.", flux.validate());
  if (closure_s <= flux.dead_band_s + flux.crop_end_s) {
    std::ostringstream m;
    m << "closure_s: must exceed the dead band plus crop (got " << closure_s << ")";
    errors.push_back(m.str());
  }
  return errors;
}

SamplingCycle::SamplingCycle(const SamplingParams& params, std::string site,
                             lift::LiftController& lift, Outbox& outbox)
    : params_(params), site_(std::move(site)), lift_(lift), outbox_(outbox) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("sampling", errors));
}

bool SamplingCycle::start(const ClosureStart& request, time::Time now, std::string* why) {
  auto refuse = [&](std::string text) {
    if (why != nullptr) *why = std::move(text);
    return false;
  };
  if (run_) return refuse("a closure is running at " + run_->request.ring);
  Run run;
  run.request = request;
  run.closure_s = request.closure_s > 0.0 ? request.closure_s : params_.closure_s;
  run.flux = params_.flux;
  if (request.dead_band_s >= 0.0) run.flux.dead_band_s = request.dead_band_s;
  if (run.closure_s <= run.flux.dead_band_s + run.flux.crop_end_s) {
    std::ostringstream m;
    m << "closure of " << run.closure_s << " s is not longer than the dead band ("
      << run.flux.dead_band_s << " s) plus crop";
    return refuse(m.str());
  }
  std::string lift_why;
  if (!lift_.lower(now, false, &lift_why)) return refuse(lift_why);
  run.phase_since = now;
  run_ = std::move(run);
  outcome_.reset();
  outbox_.offer(visit_record("sampling", false, ""));
  return true;
}

void SamplingCycle::step(time::Time now) {
  if (!run_) return;
  auto& r = *run_;
  if (lift_.state() == lift::LiftState::kFault) return abort("lift fault: " + lift_.fault(), now);
  const double in_phase_s = time::to_seconds(now - r.phase_since);
  switch (r.phase) {
    case Run::Phase::kLowering:
      if (!r.contact && (lift_.state() == lift::LiftState::kContact ||
                         lift_.state() == lift::LiftState::kSealed)) {
        r.contact = now;  // the closure starts when the chamber touches down
        r.last_record = now;
      }
      if (lift_.state() == lift::LiftState::kSealed) {
        r.phase = Run::Phase::kClosure;
        r.phase_since = now;
        r.sealed = true;
        std::ostringstream m;
        m << "closure started on " << r.request.ring << " (chamber down at " << lift_.contact_mm()
          << " mm)";
        outbox_.emit(EventLevel::kInfo, "sampling", m.str(), now);
      } else if (in_phase_s > params_.lift_timeout_s) {
        std::ostringstream m;
        m << "the chamber did not seal within " << params_.lift_timeout_s << " s (lift "
          << lift::to_string(lift_.state()) << ")";
        return abort(m.str(), now);
      }
      break;
    case Run::Phase::kClosure:
      if (r.last_record && time::to_seconds(now - *r.last_record) > params_.analyzer_silence_s) {
        std::ostringstream m;
        m << "no analyzer record for " << time::to_seconds(now - *r.last_record) << " s (at most "
          << params_.analyzer_silence_s << " s)";
        return abort(m.str(), now);
      }
      if (time::to_seconds(now - *r.contact) >= r.closure_s) {
        finish_closure(now);
        std::string why;
        if (!lift_.raise(now, &why)) return abort("cannot raise the lift: " + why, now);
        r.phase = Run::Phase::kRaising;
        r.phase_since = now;
      }
      break;
    case Run::Phase::kRaising:
      if (lift_.home_locked()) {
        outbox_.offer(visit_record("done", true, ""));
        end(true, true, "");
      } else if (in_phase_s > params_.lift_timeout_s) {
        std::ostringstream m;
        m << "the chamber was not home and locked within " << params_.lift_timeout_s
          << " s of the raise (lift " << lift::to_string(lift_.state()) << ")";
        outbox_.offer(visit_record("failed", true, m.str()));
        outbox_.emit(EventLevel::kError, "sampling", m.str(), now);
        end(false, false, m.str());
      }
      break;
  }
}

void SamplingCycle::on_record(const std::string& analyzer, const hal::AnalyzerRecord& rec) {
  if (!run_ || !run_->contact || run_->phase == Run::Phase::kRaising) return;
  auto& r = *run_;
  const double t = time::to_seconds(rec.stamp - *r.contact);
  if (t < 0.0) return;
  r.last_record = rec.stamp;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const gas::ClosureSample p{t,
                             rec.co2_ppm.value_or(nan),
                             rec.ch4_ppb.value_or(nan),
                             rec.n2o_ppb.value_or(nan),
                             rec.h2o_ppm.value_or(nan),
                             rec.chamber_temperature_k.value_or(nan)};
  r.samples.push_back(p);
  r.last_analyzer = analyzer;
  GasSampleRecord g;
  g.visit_key = r.request.visit_key;
  g.analyzer = analyzer;
  g.t_s = t;
  g.co2_ppm = p.co2_ppm;
  g.ch4_ppb = p.ch4_ppb;
  g.n2o_ppb = p.n2o_ppb;
  g.h2o_ppm = p.h2o_ppm;
  g.cell_temperature_k = rec.cell_temperature_k;
  g.cell_pressure_pa = rec.cell_pressure_pa;
  g.diag = rec.diag;
  outbox_.offer(std::move(g));
}

LiveGas SamplingCycle::live_gas() const {
  LiveGas g;
  if (!run_ || run_->samples.empty()) return g;
  const gas::ClosureSample& p = run_->samples.back();
  g.visit_key = run_->request.visit_key;
  g.ring = run_->request.ring;
  g.analyzer = run_->last_analyzer;
  g.count = run_->samples.size();
  g.t_s = p.t_s;
  g.co2_ppm = p.co2_ppm;
  g.ch4_ppb = p.ch4_ppb;
  g.n2o_ppb = p.n2o_ppb;
  g.h2o_ppm = p.h2o_ppm;
  return g;
}

void SamplingCycle::finish_closure(time::Time now) {
  auto& r = *run_;
  std::ostringstream summary;
  summary << "fluxes at " << r.request.ring << ":";
  auto run_gas = [&](gas::Gas g) {
    const gas::Closure c = gas::closure_of(g, r.samples, params_.chamber, r.request.visit_key);
    if (c.t_s.empty()) return;  // no analyzer of this gas on the robot
    const auto f = gas::compute_flux(c, r.flux);
    if (f.temperature_measured) r.measured_temperature_k = f.temperature_k;
    std::string flags;
    for (const auto& text : f.flags) flags += (flags.empty() ? "" : "; ") + text;
    const std::string name(gas::to_string(g));
    const std::string units(gas::flux_units(g));
    auto record = [&](const char* model, double flux, double r2, double rmse, double p_value,
                      double se, double aicc) {
      FluxRecord out{r.request.visit_key,
                     name,
                     model,
                     flux,
                     units,
                     r2,
                     rmse,
                     p_value,
                     f.mdf,
                     f.g_factor,
                     f.kappa_max,
                     f.n,
                     f.best == model,
                     flags};
      out.se = se;
      out.aicc = aicc;
      out.window_start_s = f.window_start_s;
      out.window_end_s = f.window_end_s;
      return out;
    };
    outbox_.offer(record("lm", f.lm.flux, f.lm.r2, f.lm.rmse, f.lm.p_value, f.lm.se, f.lm.aicc));
    // The exponential model has no slope test: its p-value is stored as NULL.
    outbox_.offer(record("hm", f.hm.flux, f.hm.r2, f.hm.rmse,
                         std::numeric_limits<double>::quiet_NaN(), f.hm.se, f.hm.aicc));
    r.fluxes.push_back({g, f.best, f.best_flux, f.lm.r2, f.mdf, f.g_factor, f.n, f.flags});
    summary << " " << name << " " << f.best_flux << " " << units << " (" << f.best << ")";
  };
  run_gas(gas::Gas::kCo2);
  run_gas(gas::Gas::kCh4);
  run_gas(gas::Gas::kN2o);
  outbox_.emit(EventLevel::kInfo, "flux", summary.str(), now);
}

void SamplingCycle::abort(const std::string& why, time::Time now) {
  if (!run_) return;
  outbox_.offer(visit_record("failed", true, why));
  outbox_.emit(EventLevel::kError, "sampling",
               "sampling " + run_->request.ring + " aborted: " + why, now);
  bool raising = false;
  if (lift_.state() != lift::LiftState::kFault) {
    std::string ignored;
    raising = lift_.raise(now, &ignored);
  }
  end(false, raising, why);
}

void SamplingCycle::end(bool completed, bool recoverable, const std::string& message) {
  ClosureOutcome o;
  o.ring = run_->request.ring;
  o.visit_key = run_->request.visit_key;
  o.attempt = run_->request.attempt;
  o.completed = completed;
  o.recoverable = recoverable;
  o.sealed = run_->sealed;
  o.message = message;
  o.fluxes = std::move(run_->fluxes);
  // After the dead band: the largest fall of CO2 from one 10 s mean to the
  // next. Means, not readings: the LI-7810's 1 s noise (3.5 ppm 1 sigma)
  // makes single-reading falls of 15 ppm in a good closure; a 10 s mean is
  // good to about 1 ppm, and a broken seal drops tens of ppm and stays down.
  constexpr double kBlockS = 10.0;
  const double dead_band_s = run_->flux.dead_band_s;
  double sum = 0.0, prev_mean = std::numeric_limits<double>::quiet_NaN();
  int n = 0;
  int block = 0;
  for (const auto& p : run_->samples) {
    if (p.t_s < dead_band_s || !std::isfinite(p.co2_ppm)) continue;
    const int b = static_cast<int>((p.t_s - dead_band_s) / kBlockS);
    if (b != block && n > 0) {
      const double mean = sum / n;
      if (std::isfinite(prev_mean))
        o.co2_max_drop_ppm = std::max(o.co2_max_drop_ppm, prev_mean - mean);
      prev_mean = mean;
      sum = 0.0;
      n = 0;
    }
    block = b;
    sum += p.co2_ppm;
    ++n;
  }
  if (n > 0 && std::isfinite(prev_mean))
    o.co2_max_drop_ppm = std::max(o.co2_max_drop_ppm, prev_mean - sum / n);
  outcome_ = std::move(o);
  run_.reset();
}

std::optional<ClosureOutcome> SamplingCycle::take_outcome() {
  auto o = std::move(outcome_);
  outcome_.reset();
  return o;
}

std::string SamplingCycle::phase_text() const {
  if (!run_) return "";
  static constexpr const char* kPhase[] = {"lowering", "closure", "raising"};
  return run_->request.ring + ": " + kPhase[static_cast<int>(run_->phase)];
}

double SamplingCycle::closure_elapsed_s(time::Time now) const {
  return run_ && run_->contact ? time::to_seconds(now - *run_->contact) : 0.0;
}

VisitRecord SamplingCycle::visit_record(const char* status, bool final, std::string message) const {
  VisitRecord v;
  v.run_key = run_->request.run_key;
  v.visit_key = run_->request.visit_key;
  v.site = site_;
  v.ring = run_->request.ring;
  v.status = status;
  v.final = final;
  v.tcp_error_m = run_->request.tcp_error_m;
  v.message = std::move(message);
  v.attempt = run_->request.attempt;
  if (final || run_->sealed) v.sealed = run_->sealed;
  v.chamber_area_m2 = params_.chamber.area_m2;
  v.chamber_volume_m3 = params_.chamber.volume_m3;
  v.chamber_pressure_pa = params_.chamber.pressure_pa;
  v.chamber_temperature_k = run_->measured_temperature_k > 0.0 ? run_->measured_temperature_k
                                                               : params_.chamber.temperature_k;
  return v;
}

}  // namespace we::runtime
