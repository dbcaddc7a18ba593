#include "robot/sim/sim_sensors.hpp"

#include <cmath>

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

SimImu::SimImu(const ImuSimParams& params, std::uint64_t seed) : params_(params), rng_(seed) {
  std::normal_distribution<double> b(0.0, geometry::deg_to_rad(params.gyro_bias_dps));
  bias_ = geometry::Vec3(b(rng_), b(rng_), b(rng_));
}

std::vector<hal::ImuSample> SimImu::poll() {
  std::vector<hal::ImuSample> out;
  out.swap(pending_);
  return out;
}

void SimImu::step(double t_s, time::Time stamp, const BodyState& s) {
  if (!started_) {
    yaw_ahrs_ = s.T_map_base.yaw;  // the AHRS is initialised aligned; then it integrates the gyro
    started_ = true;
    last_s_ = t_s;
    next_s_ = t_s;
  }
  if (t_s + 1e-12 < next_s_) return;
  next_s_ += 1.0 / params_.rate_hz;
  std::normal_distribution<double> n01(0.0, 1.0);
  const double gyro_sigma = geometry::deg_to_rad(params_.gyro_noise_dps);
  const double acc_sigma = params_.accel_noise_g * kGravity;
  hal::ImuSample m;
  m.stamp = stamp;
  // Body rates from the ZYX Euler angle rates (the IMU is aligned with base_link).
  const double sr = std::sin(s.roll), cr = std::cos(s.roll);
  const double sp = std::sin(s.pitch), cp = std::cos(s.pitch);
  const geometry::Vec3 omega(s.roll_rate - sp * s.wz, cr * s.pitch_rate + sr * cp * s.wz,
                             -sr * s.pitch_rate + cr * cp * s.wz);
  m.angular_velocity = omega + bias_ + gyro_sigma * geometry::Vec3(n01(rng_), n01(rng_), n01(rng_));
  // Specific force = R^T (a + g up): the planar acceleration (with the
  // centripetal term) and the heave of riding over bumps, in map, plus
  // gravity, seen in the tilted body. The lever arm of the mounting is small
  // (0.3 m straight up) and left out.
  const double cy = std::cos(s.T_map_base.yaw), sy = std::sin(s.T_map_base.yaw);
  const double ah = s.ax - s.vy * s.wz, al = s.ay + s.vx * s.wz;
  const geometry::Vec3 a_map(cy * ah - sy * al, sy * ah + cy * al, kGravity + s.az);
  const geometry::Mat3 R = geometry::rotation_from_rpy({s.roll, s.pitch, s.T_map_base.yaw});
  m.specific_force =
      R.transpose() * a_map + acc_sigma * geometry::Vec3(n01(rng_), n01(rng_), n01(rng_));
  // AHRS: roll and pitch from gravity (small noise), yaw integrated from the
  // measured rates, so it drifts with the gyro bias as the real one does.
  const double dt = t_s - last_s_;
  last_s_ = t_s;
  const geometry::Vec3& w = m.angular_velocity;
  yaw_ahrs_ += (sr * w.y() + cr * w.z()) / cp * dt;
  const double tilt_sigma = geometry::deg_to_rad(params_.ahrs_tilt_noise_deg);
  const geometry::Mat3 R_ahrs = geometry::rotation_from_rpy(
      {s.roll + tilt_sigma * n01(rng_), s.pitch + tilt_sigma * n01(rng_), yaw_ahrs_});
  m.orientation = geometry::Quat(R_ahrs);
  if (!silent_) pending_.push_back(m);
}

SimGnss::SimGnss(const GnssSimParams& params, const geometry::Wgs84& datum, std::uint64_t seed)
    : params_(params), ltp_(datum), rng_(seed) {}

std::vector<std::uint8_t> SimGnss::read() {
  std::vector<std::uint8_t> out;
  out.swap(out_);
  return out;
}

void SimGnss::step(double t_s, const BodyState& s) {
  if (t_s + 1e-12 < next_s_) return;
  next_s_ = std::floor(t_s * params_.rate_hz + 1e-9) / params_.rate_hz + 1.0 / params_.rate_hz;
  std::normal_distribution<double> n01(0.0, 1.0);
  const auto T = s.T_map_base_3d();
  const geometry::Vec3 p_main = T * params_.p_base_main;
  const geometry::Vec3 p_aux = T * params_.p_base_aux;
  const bool outage = forced_outage_ || inside(params_.outages, t_s);
  const bool rtk_float = !outage && (forced_float_ || inside(params_.float_windows, t_s));
  const double h_sigma = rtk_float ? params_.float_sigma_m : params_.horizontal_sigma_m;
  const double v_sigma = rtk_float ? 2.0 * params_.float_sigma_m : params_.vertical_sigma_m;
  const geometry::Vec3 noisy(p_main.x() + h_sigma * n01(rng_), p_main.y() + h_sigma * n01(rng_),
                             p_main.z() + v_sigma * n01(rng_));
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
  pvt.vel_n_mps = vn;
  pvt.vel_e_mps = ve;
  pvt.ground_speed_mps = std::hypot(vn, ve);
  pvt.pdop = 1.1;
  const auto pvt_frame = hal::drivers::ubx_frame(0x01, 0x07, hal::drivers::encode_payload(pvt));
  out_.insert(out_.end(), pvt_frame.begin(), pvt_frame.end());

  // Moving base: vector main -> aux in NED, heading clockwise from north.
  hal::drivers::UbxRelPosNed rel;
  rel.itow_ms = itow;
  const double rs = params_.relative_sigma_m * (rtk_float ? 10.0 : 1.0);
  const geometry::Vec3 d = p_aux - p_main;  // ENU
  rel.rel_n_m = d.y() + rs * n01(rng_);
  rel.rel_e_m = d.x() + rs * n01(rng_);
  rel.rel_d_m = -d.z() + rs * n01(rng_);
  rel.length_m =
      std::sqrt(rel.rel_n_m * rel.rel_n_m + rel.rel_e_m * rel.rel_e_m + rel.rel_d_m * rel.rel_d_m);
  double heading = geometry::rad_to_deg(std::atan2(rel.rel_e_m, rel.rel_n_m));
  if (heading < 0.0) heading += 360.0;
  rel.heading_deg = heading;
  rel.acc_n_m = rel.acc_e_m = rel.acc_d_m = rs;
  rel.acc_length_m = rs;
  // Heading accuracy from the baseline: sigma_heading = sigma_perpendicular / length.
  rel.acc_heading_deg = geometry::rad_to_deg(rs / std::max(0.05, rel.length_m));
  const std::uint32_t carr = outage ? 0 : rtk_float ? 1 : 2;
  rel.flags = outage ? 0u : (1u | 2u | 4u | carr << 3 | 32u | (carr == 2 ? 256u : 0u));
  const auto rel_frame = hal::drivers::ubx_frame(0x01, 0x3C, hal::drivers::encode_payload(rel));
  out_.insert(out_.end(), rel_frame.begin(), rel_frame.end());
}

}  // namespace we::sim
