#include "robot/localization/position_ukf.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::localization {

namespace {
using State = PositionUkf::State;
using Cov = PositionUkf::Cov;
using geometry::Vec3;
}  // namespace

std::vector<std::string> PositionUkfParams::validate() const {
  std::vector<std::string> e;
  using common::require_non_negative;
  using common::require_positive;
  require_positive(e, "attitude_sigma_deg", attitude_sigma_deg);
  require_positive(e, "twist_v_sigma_floor_mps", twist_v_sigma_floor_mps);
  require_positive(e, "twist_vz_sigma_mps", twist_vz_sigma_mps);
  require_positive(e, "accel_sigma_mps2", accel_sigma_mps2);
  common::require_non_negative(e, "twist_vx_sigma_per_mps", twist_vx_sigma_per_mps);
  common::require_non_negative(e, "twist_vy_sigma_per_mps2", twist_vy_sigma_per_mps2);
  if (!(float_inflation >= 1.0))
    common::fail(e, "float_inflation", "must be >= 1", float_inflation);
  require_positive(e, "min_position_sigma_m", min_position_sigma_m);
  require_non_negative(e, "gnss_correlated_sigma_m", gnss_correlated_sigma_m);
  require_non_negative(e, "gnss_correlated_vertical_sigma_m", gnss_correlated_vertical_sigma_m);
  require_positive(e, "gate_position", gate_position);
  require_positive(e, "gate_heading", gate_heading);
  require_positive(e, "gate_landmark", gate_landmark);
  require_positive(e, "gate_after_outage", gate_after_outage);
  common::require_non_negative(e, "recovery_window_s", recovery_window_s);
  require_positive(e, "gnss_timeout_s", gnss_timeout_s);
  require_positive(e, "reinit_after_s", reinit_after_s);
  require_positive(e, "twist_timeout_s", twist_timeout_s);
  require_positive(e, "history_s", history_s);
  require_positive(e, "max_output_step_m", max_output_step_m);
  require_positive(e, "max_output_step_rad", max_output_step_rad);
  require_positive(e, "position_random_walk", position_random_walk);
  require_positive(e, "attitude_random_walk", attitude_random_walk);
  require_positive(e, "velocity_random_walk", velocity_random_walk);
  require_positive(e, "rate_random_walk", rate_random_walk);
  require_positive(e, "accel_random_walk", accel_random_walk);
  require_positive(e, "scale_random_walk", scale_random_walk);
  require_positive(e, "turn_slip_random_walk", turn_slip_random_walk);
  require_positive(e, "lateral_slip_random_walk", lateral_slip_random_walk);
  require_positive(e, "turn_slip_sigma", turn_slip_sigma);
  require_positive(e, "lateral_slip_sigma", lateral_slip_sigma);
  require_positive(e, "reset_position_sigma_m", reset_position_sigma_m);
  if ((p_base_gnss_aux - p_base_gnss_main).head<2>().norm() < 0.1)
    e.push_back("p_base_gnss_aux: the moving-base baseline must be at least 0.1 m long");
  return e;
}

namespace {

// The attitude's rotation and trigonometry, kept while consecutive sigma
// points share the attitude. The sigma points are the columns of a lower
// triangular square root, so only those of the first six columns move the
// attitude: 13 of the 37 points need the sines and cosines, which were half
// the filter's time.
class AttitudeCache {
 public:
  struct Trig {
    geometry::Mat3 R;  // R_map_base, ZYX
    double sr, cr, cp, tp;
  };
  const Trig& at(const State& x) {
    if (!valid_ || x(3) != r_ || x(4) != p_ || x(5) != y_) {
      r_ = x(3);
      p_ = x(4);
      y_ = x(5);
      t_.R = geometry::rotation_from_rpy({r_, p_, y_});
      t_.sr = std::sin(r_);
      t_.cr = std::cos(r_);
      t_.cp = std::cos(p_);
      t_.tp = std::tan(p_);
      valid_ = true;
    }
    return t_;
  }

 private:
  bool valid_ = false;
  double r_ = 0.0, p_ = 0.0, y_ = 0.0;
  Trig t_;
};

State propagate(const State& x, double dt, AttitudeCache& cache) {
  State y = x;
  const auto& t = cache.at(x);
  const Vec3 v = x.segment<3>(6), w = x.segment<3>(9), a = x.segment<3>(12);
  y.head<3>() += t.R * (v * dt + 0.5 * a * dt * dt);
  // ZYX Euler angle rates from body rates.
  y(3) = geometry::wrap_angle(x(3) + (w.x() + t.sr * t.tp * w.y() + t.cr * t.tp * w.z()) * dt);
  y(4) = geometry::wrap_angle(x(4) + (t.cr * w.y() - t.sr * w.z()) * dt);
  y(5) = geometry::wrap_angle(x(5) + (t.sr * w.y() + t.cr * w.z()) / t.cp * dt);
  y.segment<3>(6) += a * dt;
  return y;
}

}  // namespace

State propagate(const State& x, double dt) {
  AttitudeCache cache;
  return propagate(x, dt, cache);
}

PositionUkf::PositionUkf(const PositionUkfParams& params, const geometry::Isometry3& T_map_base0,
                         double position_sigma_m, double yaw_sigma_rad)
    : params_(params), ukf_(params.unscented, State::Zero(), Cov::Identity(), {3, 4, 5}) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("position ukf", errors));
  State x = State::Zero();
  x.head<3>() = T_map_base0.translation();
  const auto rpy = geometry::rpy_from_rotation(T_map_base0.linear());
  x(3) = rpy.roll;
  x(4) = rpy.pitch;
  x(5) = rpy.yaw;
  x(15) = 1.0;  // odometry scale: encoder speed / true speed; no turn slip or side slip yet
  ukf_.set(x, initial_covariance(position_sigma_m, yaw_sigma_rad));
}

PositionUkf::Cov PositionUkf::initial_covariance(double position_sigma_m,
                                                 double yaw_sigma_rad) const {
  Cov P = Cov::Zero();
  const double ps = position_sigma_m * position_sigma_m;
  const double ts = params_.turn_slip_sigma, ls = params_.lateral_slip_sigma;
  P.diagonal() << ps, ps, ps, 1e-3, 1e-3, yaw_sigma_rad * yaw_sigma_rad, 0.01, 0.01, 0.01, 0.01,
      0.01, 0.01, 0.1, 0.1, 0.1, 0.05 * 0.05, ts * ts, ls * ls;
  return P;
}

void PositionUkf::predict_to(time::Time t) {
  const double dt = time::to_seconds(t - t_);
  if (dt <= 0.0) return;
  t_ = t;
  Cov Q = Cov::Zero();
  auto q = [dt](double rw) { return rw * rw * dt; };
  const double qp = q(params_.position_random_walk), qa = q(params_.attitude_random_walk);
  const double qv = q(params_.velocity_random_walk), qw = q(params_.rate_random_walk);
  const double qc = q(params_.accel_random_walk), qs = q(params_.scale_random_walk);
  Q.diagonal() << qp, qp, qp, qa, qa, qa, qv, qv, qv, qw, qw, qw, qc, qc, qc, qs,
      q(params_.turn_slip_random_walk), q(params_.lateral_slip_random_walk);
  AttitudeCache cache;
  ukf_.predict([dt, &cache](const State& x) { return propagate(x, dt, cache); }, Q);
  // States nothing observes (no twist for a while) would grow without bound
  // until the covariance is too ill-conditioned to factor. Cap each variance
  // with D P D, D diagonal and positive, which keeps P positive definite.
  static const std::array<double, kStates> kMaxVariance{1e4,   1e4,   1e4,   1.0,  1.0,  10.0,
                                                        25.0,  25.0,  25.0,  25.0, 25.0, 25.0,
                                                        100.0, 100.0, 100.0, 0.25, 0.25, 1.0};
  bool over = false;
  for (int i = 0; i < kStates; ++i)
    over = over || ukf_.P()(i, i) > kMaxVariance[static_cast<std::size_t>(i)];
  if (!over) return;  // the usual case: no copy on the 250 Hz path
  Cov P = ukf_.P();
  for (int i = 0; i < kStates; ++i) {
    const double v = P(i, i);
    if (v > kMaxVariance[static_cast<std::size_t>(i)]) {
      const double k = std::sqrt(kMaxVariance[static_cast<std::size_t>(i)] / v);
      P.row(i) *= k;
      P.col(i) *= k;
    }
  }
  ukf_.set(ukf_.x(), P);
}

void PositionUkf::add_twist(time::Time stamp, const Vec3& v, const Vec3& w,
                            const Eigen::Matrix<double, 6, 6>& cov,
                            const std::optional<Vec3>& specific_force) {
  add(stamp, TwistMeas{v, w, cov, specific_force});
}

void PositionUkf::add_attitude(time::Time stamp, double roll, double pitch) {
  add(stamp, AttitudeMeas{roll, pitch});
}

void PositionUkf::add_gnss(const GnssFix& fix) { add_correction(fix.stamp, fix); }

void PositionUkf::add_landmark(const LandmarkFix& fix) { add_correction(fix.stamp, fix); }

void PositionUkf::add_correction(time::Time stamp, Measurement m) {
  const State before = ukf_.x();
  const time::Time t_before = t_;
  const auto reinitialisations = stats_.reinitialisations;
  add(stamp, std::move(m));
  if (stats_.reinitialisations != reinitialisations) return;  // the output restarts too
  const State expected = propagate(before, time::to_seconds(t_ - t_before));
  const State& after = ukf_.x();
  offset_p_ -= after.head<3>() - expected.head<3>();
  offset_yaw_ = geometry::wrap_angle(offset_yaw_ - geometry::angle_diff(after(5), expected(5)));
}

void PositionUkf::add(time::Time stamp, Measurement m) {
  if (!started_) {
    t_ = stamp;
    started_ = true;
  }
  if (history_.empty() || stamp >= history_.back().stamp) {
    fuse(stamp, m);
    if (!restart_history(stamp, m)) history_.push_back({stamp, std::move(m), ukf_.x(), ukf_.P()});
  } else {
    // Late: rewind to the last state before it, fuse it, replay the rest.
    auto it = std::upper_bound(history_.begin(), history_.end(), stamp,
                               [](time::Time s, const Entry& e) { return s < e.stamp; });
    if (it == history_.begin()) {
      ++stats_.too_late;
      return;
    }
    ++stats_.replays;
    const auto k = static_cast<std::size_t>(it - history_.begin());
    ukf_.set(history_[k - 1].x, history_[k - 1].P);
    t_ = history_[k - 1].stamp;
    fuse(stamp, m);
    if (restart_history(stamp, m)) return;
    history_.insert(history_.begin() + static_cast<std::ptrdiff_t>(k),
                    {stamp, std::move(m), ukf_.x(), ukf_.P()});
    replaying_ = true;
    for (std::size_t j = k + 1; j < history_.size(); ++j) {
      fuse(history_[j].stamp, history_[j].m);
      history_[j].x = ukf_.x();
      history_[j].P = ukf_.P();
    }
    replaying_ = false;
  }
  const auto keep = time::from_seconds(params_.history_s);
  while (history_.size() > 1 && history_.back().stamp - history_.front().stamp > keep)
    history_.pop_front();
}

bool PositionUkf::restart_history(time::Time stamp, const Measurement& m) {
  if (!reinitialised_) return false;
  reinitialised_ = false;
  history_.clear();
  history_.push_back({stamp, m, ukf_.x(), ukf_.P()});
  return true;
}

void PositionUkf::fuse(time::Time stamp, const Measurement& m) {
  try {
    fuse_one(stamp, m);
  } catch (const std::runtime_error&) {
    // The covariance could not be factored: keep the mean, start the
    // uncertainty afresh (the GNSS gate is widened as after an outage).
    ukf_.set(ukf_.x(), initial_covariance(params_.reset_position_sigma_m, 0.2));
    t_ = std::max(t_, stamp);
    last_gnss_accept_.reset();
    last_gnss_valid_.reset();
    ++stats_.resets;
  }
}

void PositionUkf::fuse_one(time::Time stamp, const Measurement& m) {
  predict_to(stamp);
  if (const auto* t = std::get_if<TwistMeas>(&m)) {
    fuse_twist(*t);
    last_twist_ = std::max(last_twist_.value_or(stamp), stamp);
  } else if (const auto* a = std::get_if<AttitudeMeas>(&m)) {
    const double s = geometry::deg_to_rad(params_.attitude_sigma_deg);
    ukf_.update<2>([](const State& x) { return Eigen::Vector2d(x(3), x(4)); },
                   Eigen::Vector2d(a->roll, a->pitch), Eigen::Matrix2d::Identity() * s * s,
                   {true, true});
  } else if (const auto* l = std::get_if<LandmarkFix>(&m)) {
    fuse_landmark(*l);
  } else {
    fuse_gnss(stamp, std::get<GnssFix>(m));
  }
}

void PositionUkf::fuse_twist(const TwistMeas& t) {
  Eigen::Matrix<double, 6, 6> R6 = t.cov;
  R6.diagonal().array() += 1e-6;
  const double vx = std::abs(t.v.x()), wz = std::abs(t.w.z());
  const double sx = params_.twist_v_sigma_floor_mps + params_.twist_vx_sigma_per_mps * vx;
  const double sy = params_.twist_v_sigma_floor_mps + params_.twist_vy_sigma_per_mps2 * vx * wz;
  R6(0, 0) += sx * sx;
  R6(1, 1) += sy * sy;
  R6(2, 2) += params_.twist_vz_sigma_mps * params_.twist_vz_sigma_mps;
  // The slip terms take the measured speed and yaw rate as known inputs, not
  // the states': a product of three states (k vx wz) is far from linear over
  // the sigma points when the yaw rate steps, as it does turning on the spot.
  const double drift = t.v.x() * t.w.z();
  auto twist = [turn = wz, drift](const State& x) {
    Eigen::Matrix<double, 6, 1> h = x.segment<6>(6);
    // The encoders see the track speed, the body moves slower, more so in a turn.
    h(0) *= x(15) + x(16) * turn;
    // The velocity UKF assumes no side slip: it sees the body's vy less the drift.
    h(1) -= x(17) * drift;
    return h;
  };
  if (!t.specific_force) {
    Eigen::Matrix<double, 6, 1> z;
    z << t.v, t.w;
    ukf_.update<6>(twist, z, R6);
    return;
  }
  // With the accelerometer's z axis, one 7-D update (one pass over the
  // sigma points). It feels the body acceleration, the transport term
  // w x v and gravity seen in the tilted body: (a + w x v + R^T g).z. Only
  // z: that is the heave the twist does not carry, and it is blind to a
  // small tilt error (g (1 - cos)), while the horizontal axes would read
  // g sin(tilt error) and any bias as an acceleration and integrate them
  // (the twist already holds what the accelerometer says horizontally).
  Eigen::Matrix<double, 7, 1> z;
  z << t.v, t.w, t.specific_force->z();
  Eigen::Matrix<double, 7, 7> R = Eigen::Matrix<double, 7, 7>::Zero();
  R.topLeftCorner<6, 6>() = R6;
  R(6, 6) = params_.accel_sigma_mps2 * params_.accel_sigma_mps2;
  AttitudeCache cache;
  ukf_.update<7>(
      [&twist, &cache](const State& x) {
        Eigen::Matrix<double, 7, 1> h;
        const Vec3 v = x.segment<3>(6), w = x.segment<3>(9);
        const Vec3 f = x.segment<3>(12) + w.cross(v) +
                       cache.at(x).R.transpose() * Vec3(0.0, 0.0, kStandardGravity);
        h << twist(x), f.z();
        return h;
      },
      z, R);
}

void PositionUkf::fuse_gnss(time::Time stamp, const GnssFix& fix) {
  if (!fix.position_valid) {
    if (!replaying_) ++stats_.gnss_ignored;
    return;
  }
  // An outage ends with this fix: the estimate may have drifted by more than
  // the normal gate allows, so a wider gate holds for a while. An outage is
  // no valid fix at all; fixes the gate turned away are not one (else a
  // wrong integer fix, rejected for gnss_timeout_s, would open the wide gate
  // and be let in).
  const bool was_out =
      !last_gnss_valid_ || time::to_seconds(stamp - *last_gnss_valid_) > params_.gnss_timeout_s;
  last_gnss_valid_ = std::max(last_gnss_valid_.value_or(stamp), stamp);
  if (was_out &&
      (!outage_end_ || *outage_end_ < stamp - time::from_seconds(params_.recovery_window_s)))
    outage_end_ = stamp;
  const bool recovering =
      outage_end_ && time::to_seconds(stamp - *outage_end_) <= params_.recovery_window_s;

  const double inflate = fix.carr_soln == 1 ? params_.float_inflation : 1.0;
  const double sh = std::max(params_.min_position_sigma_m, fix.h_acc_m) * inflate;
  const double sv = std::max(params_.min_position_sigma_m, fix.v_acc_m) * inflate;
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  R.diagonal() << sh * sh, sh * sh, sv * sv;
  const Vec3 lever = params_.p_base_gnss_main;
  AttitudeCache cache;
  const auto r = ukf_.update<3>(
      [&lever, &cache](const State& x) { return Vec3(x.head<3>() + cache.at(x).R * lever); },
      fix.p_map_antenna, R, {}, recovering ? params_.gate_after_outage : params_.gate_position);
  if (!r.accepted) {
    if (replaying_) return;
    ++stats_.gnss_rejected;
    if (fix.carr_soln != 2) return;
    if (!rejecting_since_) rejecting_since_ = stamp;
    if (time::to_seconds(stamp - *rejecting_since_) >= params_.reinit_after_s) reinitialise(fix);
    return;
  }
  rejecting_since_.reset();
  if (!replaying_) ++stats_.gnss_accepted;
  last_gnss_accept_ = std::max(last_gnss_accept_.value_or(stamp), stamp);
  // The receiver's error is correlated over minutes (multipath, the
  // atmosphere): epochs fused as independent would shrink the covariance
  // below what they can know. Its correlated part is a floor.
  if (fix.carr_soln == 2) floor_covariance();

  // Moving-base heading: only when valid and RTK fixed (a float baseline can
  // be off by a wavelength).
  if (!fix.heading_valid || fix.carr_soln != 2) return;
  const Vec3 baseline = params_.p_base_gnss_aux - params_.p_base_gnss_main;
  const double sy = std::max(1e-4, fix.heading_acc_rad);
  const auto rh = ukf_.update<1>(
      [&baseline, &cache](const State& x) {
        const Vec3 d = cache.at(x).R * baseline;
        return Eigen::Matrix<double, 1, 1>(std::atan2(d.y(), d.x()));
      },
      Eigen::Matrix<double, 1, 1>(fix.yaw_baseline_rad), Eigen::Matrix<double, 1, 1>(sy * sy),
      {true}, recovering ? params_.gate_after_outage : params_.gate_heading);
  if (rh.accepted && !replaying_) ++stats_.headings_accepted;
}

void PositionUkf::floor_covariance() {
  Cov P = ukf_.P();
  const double h = params_.gnss_correlated_sigma_m, v = params_.gnss_correlated_vertical_sigma_m;
  bool changed = false;
  // Raising a diagonal element adds a positive semi-definite matrix: P stays a covariance.
  auto raise = [&](int i, double sigma) {
    if (P(i, i) < sigma * sigma) {
      P(i, i) = sigma * sigma;
      changed = true;
    }
  };
  raise(0, h);
  raise(1, h);
  raise(2, v);
  if (changed) ukf_.set(ukf_.x(), P);
}

// The landmark seen, carried into map by the state's pose and full attitude
// (so the drop from the camera to the ground tilts with the body, and the
// survey needs no height), against its survey in the plane. A sighting at a
// lever of about 0.5 m ahead makes the yaw observable together with the
// position.
void PositionUkf::fuse_landmark(const LandmarkFix& fix) {
  const Vec3 seen = fix.p_base_landmark;
  AttitudeCache cache;
  const double s2 = fix.sigma_m * fix.sigma_m;
  const auto r = ukf_.update<2>(
      [&seen, &cache](const State& x) {
        return Eigen::Vector2d((x.head<3>() + cache.at(x).R * seen).head<2>());
      },
      Eigen::Vector2d(fix.p_map_landmark), Eigen::Matrix2d::Identity() * s2, {},
      params_.gate_landmark);
  if (replaying_) return;
  if (r.accepted)
    ++stats_.landmarks_accepted;
  else
    ++stats_.landmarks_rejected;
}

// The pose from the fix itself: base_link is the antenna less the lever arm
// turned by the attitude (the moving-base yaw when there is one). The slip
// states and rates keep their values; position, yaw and velocity start over,
// every uncertainty restarts, the history is dropped (it holds the diverged
// states) and so is the output smoothing: the old estimate was wrong,
// passing it on slowly would not help.
void PositionUkf::reinitialise(const GnssFix& fix) {
  State x = ukf_.x();
  if (fix.heading_valid) {
    const Vec3 b = params_.p_base_gnss_aux - params_.p_base_gnss_main;
    x(5) = geometry::wrap_angle(fix.yaw_baseline_rad - std::atan2(b.y(), b.x()));
  }
  x.head<3>() = fix.p_map_antenna -
                geometry::rotation_from_rpy({x(3), x(4), x(5)}) * params_.p_base_gnss_main;
  x.segment<3>(6).setZero();
  x.segment<3>(12).setZero();
  const double yaw_sigma = fix.heading_valid ? std::max(1e-3, fix.heading_acc_rad) : 0.5;
  ukf_.set(x, initial_covariance(std::max(params_.min_position_sigma_m, fix.h_acc_m), yaw_sigma));
  reinitialised_ = true;  // add() drops the history
  offset_p_.setZero();
  offset_yaw_ = 0.0;
  rejecting_since_.reset();
  last_gnss_accept_ = fix.stamp;
  last_gnss_valid_ = fix.stamp;
  ++stats_.reinitialisations;
}

PositionUkf::Estimate PositionUkf::estimate(time::Time now) {
  // Pass at most one step of the pending correction to the output.
  const double n = offset_p_.norm();
  offset_p_ *= n > params_.max_output_step_m ? 1.0 - params_.max_output_step_m / n : 0.0;
  offset_yaw_ = std::abs(offset_yaw_) > params_.max_output_step_rad
                    ? offset_yaw_ - std::copysign(params_.max_output_step_rad, offset_yaw_)
                    : 0.0;
  const State x = now > t_ ? propagate(ukf_.x(), time::to_seconds(now - t_)) : ukf_.x();
  Estimate e;
  e.stamp = now;
  e.T_map_base = geometry::make_isometry(x.head<3>() + offset_p_,
                                         {x(3), x(4), geometry::wrap_angle(x(5) + offset_yaw_)});
  e.v_base = x.segment<3>(6);
  e.w_base = x.segment<3>(9);
  const auto& P = ukf_.P();
  e.position_sigma_m = std::sqrt(P(0, 0) + P(1, 1));
  e.yaw_sigma_rad = std::sqrt(P(5, 5));
  e.gnss_ok =
      last_gnss_accept_ && time::to_seconds(now - *last_gnss_accept_) <= params_.gnss_timeout_s;
  e.twist_ok = last_twist_ && time::to_seconds(now - *last_twist_) <= params_.twist_timeout_s;
  return e;
}

}  // namespace we::localization
