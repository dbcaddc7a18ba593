#include "robot/sim/sim_sensors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"
#include "robot/hal/drivers/gnss_decoder.hpp"

namespace we::sim {

namespace {
constexpr double kGravity = 9.80665;
// GPS time of week at sim time 0: Wednesday 12:00 [ms].
constexpr std::uint32_t kItow0Ms = 302400000;

bool inside(const std::vector<std::pair<double, double>>& windows, double t) {
  for (const auto& [a, b] : windows) {
    if (t >= a && t < b) return true;
  }
  return false;
}
}  // namespace

geometry::Isometry3 BodyState::T_map_base_3d() const {
  return geometry::make_isometry(geometry::Vec3(T_map_base.x, T_map_base.y, z),
                                 geometry::Rpy{roll, pitch, T_map_base.yaw});
}

std::vector<std::string> ImuSimParams::validate() const {
  std::vector<std::string> e;
  common::require_positive(e, "rate_hz", rate_hz);
  for (const auto& [name, v] : {std::pair{"gyro_bias_dps", gyro_bias_dps},
                                {"gyro_noise_dps", gyro_noise_dps},
                                {"gyro_bias_walk_dps", gyro_bias_walk_dps},
                                {"accel_noise_g", accel_noise_g},
                                {"accel_bias_g", accel_bias_g},
                                {"accel_bias_walk_g", accel_bias_walk_g},
                                {"vibration_g_per_mps", vibration_g_per_mps},
                                {"vibration_dps_per_mps", vibration_dps_per_mps},
                                {"ahrs_ki", ahrs_ki}})
    common::require_non_negative(e, name, v);
  if (!(gyro_scale_sigma >= 0.0 && gyro_scale_sigma <= 0.1))
    common::fail(e, "gyro_scale_sigma", "must be within [0, 0.1]", gyro_scale_sigma);
  if (!(accel_scale_sigma >= 0.0 && accel_scale_sigma <= 0.1))
    common::fail(e, "accel_scale_sigma", "must be within [0, 0.1]", accel_scale_sigma);
  common::require_positive(e, "track_pitch_m", track_pitch_m);
  common::require_positive(e, "ahrs_kp", ahrs_kp);
  return e;
}

SimImu::SimImu(const ImuSimParams& params, std::uint64_t seed)
    : params_(params), rng_(seed), drift_rng_(seed ^ 0x3c79ac492ba7b653ULL) {
  std::normal_distribution<double> b(0.0, geometry::deg_to_rad(params.gyro_bias_dps));
  bias_ = geometry::Vec3(b(rng_), b(rng_), b(rng_));
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    accel_bias_[i] = params.accel_bias_g * kGravity * n01(drift_rng_);
    gyro_scale_[i] = 1.0 + params.gyro_scale_sigma * n01(drift_rng_);
    accel_scale_[i] = 1.0 + params.accel_scale_sigma * n01(drift_rng_);
    vibration_phase_[i] =
        2.0 * std::numbers::pi * std::uniform_real_distribution<double>()(drift_rng_);
  }
}

std::vector<hal::ImuSample> SimImu::poll() {
  std::vector<hal::ImuSample> out;
  out.swap(pending_);
  return out;
}

void SimImu::step(double t_s, time::Time stamp, const BodyState& s) {
  if (t_s + 1e-12 < next_s_) return;
  next_s_ = (started_ ? next_s_ : t_s) + 1.0 / params_.rate_hz;
  const double dt = started_ ? t_s - last_s_ : 0.0;
  last_s_ = t_s;
  std::normal_distribution<double> n01(0.0, 1.0);
  auto white3 = [&](std::mt19937_64& rng) { return geometry::Vec3(n01(rng), n01(rng), n01(rng)); };
  const double gyro_sigma = geometry::deg_to_rad(params_.gyro_noise_dps);
  const double acc_sigma = params_.accel_noise_g * kGravity;
  // The biases walk (Kalibr: b += sigma_b sqrt(dt) w).
  if (dt > 0.0) {
    bias_ += geometry::deg_to_rad(params_.gyro_bias_walk_dps) * std::sqrt(dt) * white3(drift_rng_);
    accel_bias_ += params_.accel_bias_walk_g * kGravity * std::sqrt(dt) * white3(drift_rng_);
  }
  // Track-link impacts at v / pitch Hz, growing with speed, and a broadband part.
  const double speed = std::hypot(s.vx, s.vy);
  vibration_phase_ += geometry::Vec3(1.0, 1.13, 0.87) *
                      (2.0 * std::numbers::pi * speed / params_.track_pitch_m * dt);
  const geometry::Vec3 shake =  // RMS 1: half the power in the line, half broadband
      geometry::Vec3(std::sin(vibration_phase_.x()), std::sin(vibration_phase_.y()),
                     std::sin(vibration_phase_.z())) +
      std::sqrt(0.5) * white3(drift_rng_);
  hal::ImuSample m;
  m.stamp = stamp;
  // Body rates from the ZYX Euler angle rates, in base_link.
  const double sr = std::sin(s.roll), cr = std::cos(s.roll);
  const double sp = std::sin(s.pitch), cp = std::cos(s.pitch);
  const geometry::Vec3 omega(s.roll_rate - sp * s.wz, cr * s.pitch_rate + sr * cp * s.wz,
                             -sr * s.pitch_rate + cr * cp * s.wz);
  // Specific force = R^T (a + g up): the planar acceleration (with the
  // centripetal term) and the heave of riding over bumps, in map, plus
  // gravity, seen in the tilted body. The lever arm of the mounting is small
  // (0.3 m straight up) and left out.
  const double cy = std::cos(s.T_map_base.yaw), sy = std::sin(s.T_map_base.yaw);
  const double ah = s.ax - s.vy * s.wz, al = s.ay + s.vx * s.wz;
  const geometry::Vec3 a_map(cy * ah - sy * al, sy * ah + cy * al, kGravity + s.az);
  const geometry::Mat3 R = geometry::rotation_from_rpy({s.roll, s.pitch, s.T_map_base.yaw});
  // Into the IMU's own axes (its true mounting), then its errors.
  const geometry::Mat3 R_imu_base = params_.R_base_imu.transpose();
  m.angular_velocity = gyro_scale_.cwiseProduct(R_imu_base * omega) + bias_ +
                       gyro_sigma * white3(rng_) +
                       geometry::deg_to_rad(params_.vibration_dps_per_mps) * speed * shake;
  m.specific_force = accel_scale_.cwiseProduct(R_imu_base * (R.transpose() * a_map)) + accel_bias_ +
                     acc_sigma * white3(rng_) +
                     params_.vibration_g_per_mps * kGravity * speed * shake;
  // The device's attitude filter (Mahony et al. 2008, x-io's form): the
  // gyro integrated, corrected towards the measured specific force as if
  // it were gravity. It starts level from its first sample.
  const geometry::Vec3& f = m.specific_force;
  if (!started_) {
    started_ = true;
    const double roll = std::atan2(f.y(), f.z());
    const double pitch = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
    q_ahrs_ = geometry::Quat(geometry::rotation_from_rpy({roll, pitch, 0.0}));
  } else if (dt > 0.0) {
    geometry::Vec3 w = m.angular_velocity;
    if (f.norm() > 1e-6) {
      const geometry::Vec3 up_imu = q_ahrs_.conjugate() * geometry::Vec3::UnitZ();
      const geometry::Vec3 err = f.normalized().cross(up_imu);
      ahrs_integral_ += params_.ahrs_ki * err * dt;
      w += params_.ahrs_kp * err + ahrs_integral_;
    }
    const double angle = w.norm() * dt;
    if (angle > 0.0)
      q_ahrs_ = (q_ahrs_ * geometry::Quat(Eigen::AngleAxisd(angle, w.normalized()))).normalized();
  }
  m.orientation = q_ahrs_;
  if (!silent_) pending_.push_back(m);
}

std::vector<std::string> GnssSimParams::validate() const {
  std::vector<std::string> e;
  common::require_positive(e, "rate_hz", rate_hz);
  for (const auto& [name, v] : {std::pair{"horizontal_sigma_m", horizontal_sigma_m},
                                {"vertical_sigma_m", vertical_sigma_m},
                                {"relative_sigma_m", relative_sigma_m},
                                {"float_sigma_m", float_sigma_m},
                                {"multipath_sigma_m", multipath_sigma_m},
                                {"atmosphere_sigma_m", atmosphere_sigma_m},
                                {"velocity_sigma_mps", velocity_sigma_mps},
                                {"float_spells_per_h", float_spells_per_h},
                                {"outages_per_h", outages_per_h},
                                {"reconvergence_s", reconvergence_s},
                                {"wrong_fixes_per_h", wrong_fixes_per_h},
                                {"wrong_fix_offset_m", wrong_fix_offset_m}})
    common::require_non_negative(e, name, v);
  for (const auto& [name, v] : {std::pair{"float_tau_s", float_tau_s},
                                {"multipath_tau_s", multipath_tau_s},
                                {"multipath_length_m", multipath_length_m},
                                {"atmosphere_tau_s", atmosphere_tau_s},
                                {"float_spell_mean_s", float_spell_mean_s},
                                {"outage_mean_s", outage_mean_s},
                                {"wrong_fix_mean_s", wrong_fix_mean_s}})
    common::require_positive(e, name, v);
  // The robot replays measurements up to 1 s late (position UKF history_s).
  if (!(latency_s >= 0.0 && latency_s + latency_jitter_s <= 1.0 && latency_jitter_s >= 0.0))
    common::fail(e, "latency_s", "with latency_jitter_s must be within [0, 1] s", latency_s);
  return e;
}

SimGnss::SimGnss(const GnssSimParams& params, const geometry::Wgs84& datum, std::uint64_t seed)
    : params_(params),
      ltp_(datum),
      rng_(seed),
      slow_rng_(seed ^ 0x94d049bb133111ebULL),
      state_rng_(seed ^ 0xbf58476d1ce4e5b9ULL) {
  const double h = params.atmosphere_sigma_m, m = params.multipath_sigma_m;
  for (int i = 0; i < 3; ++i) {
    const bool vertical = i == 2;
    atmosphere_[i] = GaussMarkov(vertical ? 2.0 * h : h, slow_rng_);
    multipath_main_[i] = GaussMarkov(vertical ? 1.5 * m : m, slow_rng_);
    multipath_aux_[i] = GaussMarkov(vertical ? 1.5 * m : m, slow_rng_);
    // The float solution starts where the fixed one was and wanders off.
    float_wander_[i] =
        GaussMarkov(vertical ? 2.0 * params.float_sigma_m : params.float_sigma_m, slow_rng_);
    float_wander_[i].reset();
  }
}

std::vector<std::uint8_t> SimGnss::read() {
  std::vector<std::uint8_t> out;
  out.swap(out_);
  return out;
}

void SimGnss::step_state(double dt) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto exponential = [&](double mean) {
    return std::exponential_distribution<double>(1.0 / mean)(state_rng_);
  };
  if (state_ == RtkState::kFixed) {
    const double per_h =
        params_.float_spells_per_h + params_.outages_per_h + params_.wrong_fixes_per_h;
    if (per_h <= 0.0 || u01(state_rng_) >= 1.0 - std::exp(-per_h / 3600.0 * dt)) return;
    const double which = u01(state_rng_) * per_h;
    const double reconverge = params_.reconvergence_s * (0.5 + u01(state_rng_));
    if (which < params_.outages_per_h) {
      state_ = RtkState::kNoFix;
      state_left_s_ = exponential(params_.outage_mean_s);
      reconverge_s_ = reconverge;
    } else if (which < params_.outages_per_h + params_.float_spells_per_h) {
      state_ = RtkState::kFloat;
      state_left_s_ = exponential(params_.float_spell_mean_s);
      reconverge_s_ = 0.0;
    } else {
      state_ = RtkState::kWrongFix;
      state_left_s_ = exponential(params_.wrong_fix_mean_s);
      const double a = 2.0 * std::numbers::pi * u01(state_rng_);
      wrong_offset_ = params_.wrong_fix_offset_m * geometry::Vec3(std::cos(a), std::sin(a), 0.0);
      reconverge_s_ = reconverge;
    }
    return;
  }
  state_left_s_ -= dt;
  if (state_left_s_ > 0.0) return;
  if (state_ != RtkState::kFloat && reconverge_s_ > 0.0) {
    state_ = RtkState::kFloat;  // ambiguities resolved anew: float first
    state_left_s_ = reconverge_s_;
    reconverge_s_ = 0.0;
  } else {
    state_ = RtkState::kFixed;
  }
}

void SimGnss::step(double t_s, const BodyState& s) {
  auto release = [&] {
    std::size_t n = 0;
    while (n < in_flight_.size() && in_flight_[n].release_s <= t_s + 1e-12) {
      out_.insert(out_.end(), in_flight_[n].bytes.begin(), in_flight_[n].bytes.end());
      ++n;
    }
    in_flight_.erase(in_flight_.begin(), in_flight_.begin() + static_cast<std::ptrdiff_t>(n));
  };
  release();
  if (t_s + 1e-12 < next_s_) return;
  next_s_ = std::floor(t_s * params_.rate_hz + 1e-9) / params_.rate_hz + 1.0 / params_.rate_hz;
  std::normal_distribution<double> n01(0.0, 1.0);
  const auto T = s.T_map_base_3d();
  const geometry::Vec3 p_main = T * params_.p_base_main;
  const geometry::Vec3 p_aux = T * params_.p_base_aux;

  // The receiver's own state, then what the windows and injected faults impose.
  const double dt = last_s_ < 0.0 ? 0.0 : t_s - last_s_;
  const bool window_outage = inside(params_.outages, t_s);
  const bool window_float = inside(params_.float_windows, t_s);
  if (dt > 0.0) step_state(dt);
  const bool imposed_outage = forced_outage_ || window_outage;
  if (imposed_outage && state_ != RtkState::kNoFix) {
    // Re-convergence follows any loss of the sky, whoever caused it.
    state_ = RtkState::kNoFix;
    state_left_s_ = 0.0;
    reconverge_s_ = params_.reconvergence_s *
                    (0.5 + std::uniform_real_distribution<double>(0.0, 1.0)(state_rng_));
  }
  const bool outage = imposed_outage || state_ == RtkState::kNoFix;
  const bool rtk_float = !outage && (forced_float_ || window_float || state_ == RtkState::kFloat);
  const bool wrong = !outage && !rtk_float && state_ == RtkState::kWrongFix;
  reported_ = outage      ? RtkState::kNoFix
              : rtk_float ? RtkState::kFloat
              : wrong     ? RtkState::kWrongFix
                          : RtkState::kFixed;

  // Correlated errors: multipath decorrelates with the antenna's travel too.
  const double ds_main = last_s_ < 0.0 ? 0.0 : (p_main.head<2>() - last_p_main_).norm();
  const double ds_aux = last_s_ < 0.0 ? 0.0 : (p_aux.head<2>() - last_p_aux_).norm();
  last_p_main_ = p_main.head<2>();
  last_p_aux_ = p_aux.head<2>();
  last_s_ = t_s;
  const double phi_atm = std::exp(-dt / params_.atmosphere_tau_s);
  const double phi_float = std::exp(-dt / params_.float_tau_s);
  const double phi_mp_main =
      std::exp(-dt / params_.multipath_tau_s - ds_main / params_.multipath_length_m);
  const double phi_mp_aux =
      std::exp(-dt / params_.multipath_tau_s - ds_aux / params_.multipath_length_m);
  geometry::Vec3 slow = geometry::Vec3::Zero(), mp_rel = geometry::Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const double mp_main = multipath_main_[i].step(phi_mp_main, slow_rng_);
    mp_rel[i] = multipath_aux_[i].step(phi_mp_aux, slow_rng_) - mp_main;
    slow[i] = atmosphere_[i].step(phi_atm, slow_rng_) + mp_main;
    if (rtk_float)
      slow[i] += float_wander_[i].step(phi_float, slow_rng_);
    else
      float_wander_[i].reset();
  }
  if (wrong) slow += wrong_offset_;
  const double h_white = params_.horizontal_sigma_m, v_white = params_.vertical_sigma_m;
  error_ = slow + geometry::Vec3(h_white * n01(rng_), h_white * n01(rng_), v_white * n01(rng_));
  if (outage) error_ = geometry::Vec3::Zero();
  const geometry::Vec3 noisy = p_main + error_;
  // What the receiver believes its accuracy is: the spread of a fixed
  // solution (a wrong fix does not know it is wrong), a float one's wander.
  const double h_fixed =
      std::sqrt(h_white * h_white + params_.multipath_sigma_m * params_.multipath_sigma_m +
                params_.atmosphere_sigma_m * params_.atmosphere_sigma_m);
  const double v_fixed =
      std::sqrt(v_white * v_white + 2.25 * params_.multipath_sigma_m * params_.multipath_sigma_m +
                4.0 * params_.atmosphere_sigma_m * params_.atmosphere_sigma_m);
  const double h_sigma = rtk_float ? std::hypot(params_.float_sigma_m, h_fixed) : h_fixed;
  const double v_sigma = rtk_float ? std::hypot(2.0 * params_.float_sigma_m, v_fixed) : v_fixed;
  const auto geo = ltp_.to_wgs84(noisy);
  const auto itow = static_cast<std::uint32_t>(kItow0Ms + std::llround(t_s * 1000.0));

  hal::drivers::UbxNavPvt pvt;
  pvt.itow_ms = itow;
  pvt.year = 2026;
  pvt.month = 6;
  pvt.day = 3;
  const int sod = 12 * 3600 + static_cast<int>(t_s);
  pvt.hour = (sod / 3600) % 24;
  pvt.minute = (sod / 60) % 60;
  pvt.second = sod % 60;
  pvt.valid_date = pvt.valid_time = true;
  pvt.fix_type = outage ? 0 : 3;
  pvt.gnss_fix_ok = !outage;
  pvt.diff_soln = !outage;
  pvt.carr_soln = outage ? 0 : rtk_float ? 1 : 2;
  pvt.num_sv = outage ? 0 : 24;
  pvt.lat_deg = geo.lat_deg;
  pvt.lon_deg = geo.lon_deg;
  pvt.height_m = geo.alt_m;
  pvt.hmsl_m = geo.alt_m - 40.0;  // a geoid separation; the robot works on the ellipsoid
  pvt.h_acc_m = outage ? 50.0 : h_sigma * 1.5;
  pvt.v_acc_m = outage ? 80.0 : v_sigma * 1.5;
  const double c = std::cos(s.T_map_base.yaw), sn = std::sin(s.T_map_base.yaw);
  const double ve = c * s.vx - sn * s.vy, vn = sn * s.vx + c * s.vy;
  const double sv = params_.velocity_sigma_mps;
  pvt.vel_n_mps = vn + sv * n01(slow_rng_);
  pvt.vel_e_mps = ve + sv * n01(slow_rng_);
  pvt.ground_speed_mps = std::hypot(vn, ve);
  pvt.pdop = 1.1;
  Epoch epoch;
  epoch.bytes = hal::drivers::ubx_frame(0x01, 0x07, hal::drivers::encode_payload(pvt));

  // Moving base: vector main -> aux in NED, heading clockwise from north.
  hal::drivers::UbxRelPosNed rel;
  rel.itow_ms = itow;
  // Its error: the two antennas' multipath differ (the atmosphere cancels).
  const double rs = params_.relative_sigma_m * (rtk_float ? 10.0 : 1.0);
  const geometry::Vec3 d = p_aux - p_main + mp_rel;  // ENU
  rel.rel_n_m = d.y() + rs * n01(rng_);
  rel.rel_e_m = d.x() + rs * n01(rng_);
  rel.rel_d_m = -d.z() + rs * n01(rng_);
  rel.length_m =
      std::sqrt(rel.rel_n_m * rel.rel_n_m + rel.rel_e_m * rel.rel_e_m + rel.rel_d_m * rel.rel_d_m);
  double heading = geometry::rad_to_deg(std::atan2(rel.rel_e_m, rel.rel_n_m));
  if (heading < 0.0) heading += 360.0;
  rel.heading_deg = heading;
  const double rs_all =
      std::sqrt(rs * rs + 2.0 * params_.multipath_sigma_m * params_.multipath_sigma_m);
  rel.acc_n_m = rel.acc_e_m = rel.acc_d_m = rs_all;
  rel.acc_length_m = rs_all;
  // Heading accuracy from the baseline: sigma_heading = sigma_perpendicular / length.
  rel.acc_heading_deg = geometry::rad_to_deg(rs_all / std::max(0.05, rel.length_m));
  const std::uint32_t carr = outage ? 0 : rtk_float ? 1 : 2;
  rel.flags = outage ? 0u : (1u | 2u | 4u | carr << 3 | 32u | (carr == 2 ? 256u : 0u));
  const auto rel_frame = hal::drivers::ubx_frame(0x01, 0x3C, hal::drivers::encode_payload(rel));
  epoch.bytes.insert(epoch.bytes.end(), rel_frame.begin(), rel_frame.end());
  const double jitter =
      params_.latency_jitter_s > 0.0
          ? std::uniform_real_distribution<double>(0.0, params_.latency_jitter_s)(slow_rng_)
          : 0.0;
  // A serial line keeps the order: an epoch never overtakes the one before.
  epoch.release_s = std::max(last_release_s_, t_s + params_.latency_s + jitter);
  last_release_s_ = epoch.release_s;
  in_flight_.push_back(std::move(epoch));
  release();
}

}  // namespace we::sim
