#include "robot/sim/twin.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::sim {

namespace {

// How long the tracks take to settle into a new ground zone (to sink, to
// start slipping as it makes them): about a track length at driving speed [s].
constexpr double kGroundSettleS = 0.3;

constexpr auto positive = common::require_positive;
}  // namespace

std::vector<std::string> SlipParams::validate() const {
  std::vector<std::string> errors;
  if (!(icr_factor >= 1.0 && icr_factor <= 3.0))
    common::fail(errors, "icr_factor", "must be within [1, 3]", icr_factor);
  if (!(longitudinal_slip >= 0.0 && longitudinal_slip < 0.5)) {
    common::fail(errors, "longitudinal_slip", "must be within [0, 0.5)", longitudinal_slip);
  }
  common::require_non_negative(errors, "slip_noise", slip_noise);
  common::require_non_negative(errors, "lateral_gain", lateral_gain);
  if (!(turn_slip_per_rps >= 0.0 && turn_slip_per_rps <= 0.5))
    common::fail(errors, "turn_slip_per_rps", "must be within [0, 0.5] s/rad", turn_slip_per_rps);
  return errors;
}

std::vector<std::string> CalibrationErrorParams::validate() const {
  std::vector<std::string> e;
  for (const auto& [name, v, most] : {std::tuple{"antenna_sigma_m", antenna_sigma_m, 0.1},
                                      {"imu_mount_sigma_deg", imu_mount_sigma_deg, 5.0},
                                      {"camera_position_sigma_m", camera_position_sigma_m, 0.05},
                                      {"camera_rotation_sigma_deg", camera_rotation_sigma_deg, 5.0},
                                      {"track_separation_sigma", track_separation_sigma, 0.1},
                                      {"sprocket_radius_sigma", sprocket_radius_sigma, 0.1},
                                      {"tcp_offset_sigma_m", tcp_offset_sigma_m, 0.05},
                                      {"collar_diameter_sigma_m", collar_diameter_sigma_m, 0.02},
                                      {"collar_height_sigma_m", collar_height_sigma_m, 0.02}}) {
    if (!(v >= 0.0 && v <= most))
      common::fail(e, name, "must be within [0, " + common::format_value(most) + "]", v);
  }
  return e;
}

std::vector<std::string> TwinParams::validate() const {
  std::vector<std::string> errors;
  positive(errors, "physics_rate_hz", physics_rate_hz);
  positive(errors, "motor_time_constant_s", motor_time_constant_s);
  positive(errors, "encoder_rate_hz", encoder_rate_hz);
  positive(errors, "encoder_counts_per_rev", encoder_counts_per_rev);
  positive(errors, "drive_watchdog_s", drive_watchdog_s);
  positive(errors, "seal_radius_m", seal_radius_m);
  positive(errors, "gimbal_compliance_rad", gimbal_compliance_rad);
  if (!(seat_leak_probability >= 0.0 && seat_leak_probability <= 1.0))
    common::fail(errors, "seat_leak_probability", "must be within [0, 1]", seat_leak_probability);
  if (!(ring_survey_sigma_m >= 0.0 && ring_survey_sigma_m <= 1.0))
    common::fail(errors, "ring_survey_sigma_m", "must be within [0, 1] m", ring_survey_sigma_m);
  if (!(motor_load_droop >= 0.0 && motor_load_droop < 0.5))
    common::fail(errors, "motor_load_droop", "must be within [0, 0.5)", motor_load_droop);
  if (!(motor_grade_droop >= 0.0 && motor_grade_droop <= 3.0))
    common::fail(errors, "motor_grade_droop", "must be within [0, 3]", motor_grade_droop);
  positive(errors, "battery_capacity_ah", battery_capacity_ah);
  positive(errors, "battery_full_v", battery_full_v);
  positive(errors, "battery_empty_v", battery_empty_v);
  if (battery_empty_v >= battery_full_v) {
    std::ostringstream m;
    m << "battery_empty_v: must be below the full voltage (got " << battery_empty_v
      << " >= " << battery_full_v << ")";
    errors.push_back(m.str());
  }
  if (!(encoder_rpm_noise >= 0.0)) errors.push_back("encoder_rpm_noise: must be >= 0");
  if (!(battery_internal_ohm >= 0.0)) errors.push_back("battery_internal_ohm: must be >= 0");
  if (!(idle_current_a >= 0.0)) errors.push_back("idle_current_a: must be >= 0");
  if (!(drive_current_a_per_mps >= 0.0)) errors.push_back("drive_current_a_per_mps: must be >= 0");
  if (!(initial_state_of_charge >= 0.0 && initial_state_of_charge <= 1.0)) {
    std::ostringstream m;
    m << "initial_state_of_charge: must be within [0, 1] (got " << initial_state_of_charge << ")";
    errors.push_back(m.str());
  }
  common::add_prefixed(errors, "slip.", slip.validate());
  common::add_prefixed(errors, "calibration.", calibration.validate());
  common::add_prefixed(errors, "terrain.", terrain.validate());
  common::add_prefixed(errors, "camera_noise.", camera_noise.validate());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    common::add_prefixed(errors, "cameras[" + std::to_string(i) + "].",
                         cameras[i].intrinsics.validate());
  }
  positive(errors, "body_length_m", body_length_m);
  positive(errors, "body_width_m", body_width_m);
  positive(errors, "track_length_m", track_length_m);
  positive(errors, "chamber_height_m", chamber_height_m);
  common::add_prefixed(errors, "imu.", imu.validate());
  common::add_prefixed(errors, "gnss.", gnss.validate());
  common::add_prefixed(errors, "gas.", gas.validate());
  if (imu.rate_hz > physics_rate_hz || gnss.rate_hz > physics_rate_hz) {
    errors.push_back("imu.rate_hz: sensors cannot report faster than physics_rate_hz");
  }
  if (encoder_rate_hz > physics_rate_hz) {
    errors.push_back("encoder_rate_hz: must not exceed physics_rate_hz");
  }
  return errors;
}

// The motor controller: speed set-points with a watchdog, encoder reports.
class Twin::Drive final : public hal::DriveController {
 public:
  explicit Drive(double max_rpm) : max_rpm_(max_rpm) {}
  void command_motor_rpm(double left, double right) override {
    target_left_ = std::clamp(left, -max_rpm_, max_rpm_);
    target_right_ = std::clamp(right, -max_rpm_, max_rpm_);
    commanded_since_check_ = true;
  }
  void stop() override {
    target_left_ = 0.0;
    target_right_ = 0.0;
  }
  std::optional<hal::EncoderSample> poll_encoders() override {
    auto out = pending_;
    pending_.reset();
    return out;
  }

  double max_rpm_;
  double target_left_ = 0.0;
  double target_right_ = 0.0;
  bool commanded_since_check_ = false;
  time::Time last_command_{0};
  std::optional<hal::EncoderSample> pending_;
};

// Renders a frame from the twin's state when polled, never otherwise.
class Twin::SimCamera final : public hal::RgbdCamera {
 public:
  SimCamera(Twin& twin, SimCameraParams params, std::uint64_t seed)
      : twin_(twin), params_(std::move(params)), rng_(seed) {}
  const std::string& name() const override { return params_.name; }
  const hal::CameraIntrinsics& intrinsics() const override { return params_.intrinsics; }
  std::optional<hal::RgbdFrame> capture() override {
    if (twin_.faults_.cameras_dark) return std::nullopt;
    hal::RgbdFrame frame;
    twin_.render(params_, rng_, frame);
    return frame;
  }

 private:
  Twin& twin_;
  SimCameraParams params_;
  std::mt19937_64 rng_;
};

class Twin::SimBattery final : public hal::Battery {
 public:
  std::optional<hal::BatterySample> poll() override { return sample_; }
  hal::BatterySample sample_;
};

Twin::Twin(const TwinParams& params, const kinematics::TrackedKinematicsParams& vehicle,
           const geometry::Pose2& T_map_base_start, const site::Site& world)
    : params_(params),
      vehicle_params_(vehicle),
      vehicle_(vehicle),
      rng_(params.seed),
      leak_rng_(params.seed ^ 0x5ea71eaull),
      world_(world) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("twin", errors));
  if (params.ring_survey_sigma_m > 0.0) {
    std::mt19937_64 survey_rng(params.seed ^ 0x51e7c0a1ull);
    std::normal_distribution<double> n(0.0, params.ring_survey_sigma_m);
    for (auto& ring : world_.rings) ring.p_map += geometry::Vec2(n(survey_rng), n(survey_rng));
  }
  draw_calibration();
  drive_ = std::make_unique<Drive>(vehicle.max_motor_rpm);
  battery_ = std::make_unique<SimBattery>();
  lift_ = std::make_unique<SimLift>(params.lift);
  gas_ = std::make_unique<ChamberGas>(params.gas, params.seed ^ 0x9e3779b97f4a7c15ULL);
  // Each sensor has its own stream from the seed, so adding one does not change the others.
  imu_ = std::make_unique<SimImu>(params_.imu, params.seed ^ 0xa0761d6478bd642fULL);
  gnss_ =
      std::make_unique<SimGnss>(params_.gnss, world_.datum, params.seed ^ 0xe7037ed1a0b428dbULL);
  terrain_ = std::make_unique<Terrain>(params.terrain, world_, params.seed ^ 0x8ebc6af09c88c6e3ULL);
  contacts_ = std::make_unique<ContactMonitor>(world_, params.body_length_m, params.body_width_m);
  for (std::size_t i = 0; i < params_.cameras.size(); ++i) {
    cameras_.push_back(std::make_unique<SimCamera>(
        *this, params_.cameras[i], params.seed ^ (0x2545f4914f6cdd1dULL * (i + 1))));
  }
  slip_l_ = slip_r_ = params.slip.longitudinal_slip;
  truth_.gyro_bias = imu_->gyro_bias();
  truth_.T_map_base = T_map_base_start;
  settle_on_terrain();
  locate_chamber();
  battery_->sample_.state_of_charge = params.initial_state_of_charge;
  battery_->sample_.voltage_v =
      params.battery_empty_v +
      (params.battery_full_v - params.battery_empty_v) * params.initial_state_of_charge;
}

// The true geometry: what the calibration says, off by a draw per seed.
void Twin::draw_calibration() {
  const CalibrationErrorParams& c = params_.calibration;
  std::mt19937_64 rng(params_.seed ^ 0xca11b4a7e5ULL);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto draw = [&](double sigma) { return sigma * std::clamp(n01(rng), -3.0, 3.0); };
  auto draw3 = [&](double sigma) { return geometry::Vec3(draw(sigma), draw(sigma), draw(sigma)); };
  auto rotation = [&](double sigma_deg) {
    const geometry::Vec3 a = draw3(geometry::deg_to_rad(sigma_deg));
    return geometry::rotation_from_rpy({a.x(), a.y(), a.z()});
  };
  params_.gnss.p_base_main += draw3(c.antenna_sigma_m);
  params_.gnss.p_base_aux += draw3(c.antenna_sigma_m);
  params_.imu.R_base_imu = rotation(c.imu_mount_sigma_deg) * params_.imu.R_base_imu;
  for (auto& cam : params_.cameras) {
    geometry::Isometry3 err = geometry::Isometry3::Identity();
    err.linear() = rotation(c.camera_rotation_sigma_deg);
    err.translation() = draw3(c.camera_position_sigma_m);
    cam.T_base_camera = cam.T_base_camera * err;  // about the camera's own centre
  }
  vehicle_params_.track_separation_m *= 1.0 + draw(c.track_separation_sigma);
  vehicle_params_.sprocket_radius_m *= 1.0 + draw(c.sprocket_radius_sigma);
  vehicle_ = kinematics::TrackedKinematics(vehicle_params_);
  params_.tcp_offset_x_m += draw(c.tcp_offset_sigma_m);
  for (auto& ring : world_.rings) {
    ring.inner_diameter_m += draw(c.collar_diameter_sigma_m);
    ring.collar_height_m = std::max(0.0, ring.collar_height_m + draw(c.collar_height_sigma_m));
  }
}

Twin::~Twin() = default;

std::vector<hal::RgbdCamera*> Twin::cameras() {
  std::vector<hal::RgbdCamera*> out;
  for (auto& c : cameras_) out.push_back(c.get());
  return out;
}

void Twin::render(const SimCameraParams& camera, std::mt19937_64& rng, hal::RgbdFrame& out) {
  if (!renderer_) renderer_ = std::make_unique<SceneRenderer>(*terrain_, world_);
  DynamicScene scene;
  scene.T_map_base = truth_.T_map_base_3d();
  scene.p_map_chamber_rim =
      geometry::Vec3(truth_.p_map_chamber.x(), truth_.p_map_chamber.y(), truth_.chamber_rim_z_m);
  out.stamp = truth_.stamp;
  out.frame_id = camera.frame_id;
  renderer_->render(scene.T_map_base * camera.T_base_camera, camera.intrinsics, scene,
                    params_.camera_noise, rng, out);
}

geometry::Isometry3 GroundTruth::T_map_base_3d() const {
  return geometry::make_isometry(geometry::Vec3(T_map_base.x, T_map_base.y, z_m),
                                 geometry::Rpy{roll_rad, pitch_rad, T_map_base.yaw});
}

void Twin::teleport(const geometry::Pose2& T_map_base) {
  truth_.T_map_base = T_map_base;
  settle_on_terrain();
  locate_chamber();
}

const site::Ring* Twin::true_ring(const std::string& name) const {
  for (const auto& r : world_.rings)
    if (r.name == name) return &r;
  return nullptr;
}

void Twin::add_obstacle(const site::Obstacle& obstacle) {
  world_.sim.obstacles.push_back(obstacle);
  contacts_->add_obstacle(obstacle);
  renderer_.reset();  // rebuilt with it on the next capture
}

std::vector<ContactEvent> Twin::take_contacts() {
  std::vector<ContactEvent> out;
  out.swap(contact_log_);
  return out;
}

// The body rests on the terrain under its tracks: a plane through the four
// ends of the two contact patches gives roll and pitch; the tracks sink in
// soft ground, over a fraction of a second rather than in one physics step
// (a step in height would be a shock of thousands of m/s^2 to the IMU).
// dt = 0 (set-up, teleport) settles at once, slip included.
void Twin::settle_on_terrain(double dt) {
  auto& p = truth_.T_map_base;
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const double hx = 0.5 * params_.track_length_m;
  const double hy = 0.5 * vehicle_.params().track_separation_m;
  auto h = [&](double bx, double by) {
    return terrain_->height(p.x + c * bx - s * by, p.y + s * bx + c * by);
  };
  const double fl = h(hx, hy), fr = h(hx, -hy), rl = h(-hx, hy), rr = h(-hx, -hy);
  const double front = 0.5 * (fl + fr), rear = 0.5 * (rl + rr);
  const double left = 0.5 * (fl + rl), right = 0.5 * (fr + rr);
  // REP-103: positive pitch lowers the nose; positive roll lowers the right side.
  truth_.pitch_rad = -std::atan2(front - rear, 2.0 * hx);
  truth_.roll_rad = std::atan2(left - right, 2.0 * hy);
  truth_.ground_zone = terrain_->zone_at(p.x, p.y);
  const double sink = truth_.ground_zone ? truth_.ground_zone->sinkage_m : 0.0;
  if (dt > 0.0) {
    // Critically damped, so the sinking speed is continuous (the heave the
    // IMU feels stays below sinkage / settle^2).
    const double w = 1.0 / kGroundSettleS;
    sink_rate_ += (w * w * (sink - sink_m_) - 2.0 * w * sink_rate_) * dt;
    sink_m_ += sink_rate_ * dt;
  } else {
    sink_m_ = sink;
    sink_rate_ = 0.0;
    soft_ = truth_.ground_zone ? truth_.ground_zone->slip_factor : 1.0;
  }
  truth_.z_m = 0.25 * (fl + fr + rl + rr) - sink_m_;
}

hal::DriveController& Twin::drive() { return *drive_; }
hal::Battery& Twin::battery() { return *battery_; }

void Twin::step(time::Time now) {
  if (!last_step_) {
    last_step_ = now;
    next_encoder_ = now;
    last_encoder_stamp_ = now;
    drive_->last_command_ = now;
  }
  // Roboteq-style watchdog: without fresh commands the set-points drop to 0.
  if (drive_->commanded_since_check_) {
    drive_->last_command_ = now;
    drive_->commanded_since_check_ = false;
  } else if (time::to_seconds(now - drive_->last_command_) > params_.drive_watchdog_s) {
    drive_->stop();
  }
  const double dt = time::to_seconds(now - *last_step_);
  if (dt > 0.0) {
    integrate(dt, now);
    step_chamber(dt, now);
  }
  BodyState body;
  body.T_map_base = truth_.T_map_base;
  body.z = truth_.z_m;
  body.roll = truth_.roll_rad;
  body.pitch = truth_.pitch_rad;
  body.roll_rate = roll_rate_;
  body.pitch_rate = pitch_rate_;
  body.vx = truth_.twist.vx;
  body.vy = vy_;
  body.wz = truth_.twist.wz;
  body.ax = ax_;
  body.ay = ay_;
  body.az = az_;
  imu_->set_silent(faults_.imu_silent);
  gnss_->force(faults_.gnss_outage, faults_.rtk_float);
  imu_->step(time::to_seconds(now), now, body);
  truth_.gyro_bias = imu_->gyro_bias();  // it walks
  gnss_->step(time::to_seconds(now), body);
  last_step_ = now;
  truth_.stamp = now;

  if (now >= next_encoder_) {
    const double cpr = params_.encoder_counts_per_rev;
    const auto left_count = static_cast<std::int64_t>(std::floor(left_rev_ * cpr));
    const auto right_count = static_cast<std::int64_t>(std::floor(right_rev_ * cpr));
    const double window = time::to_seconds(now - last_encoder_stamp_);
    hal::EncoderSample s;
    s.stamp = now;
    s.left_count = left_count;
    s.right_count = right_count;
    std::normal_distribution<double> noise(0.0, params_.encoder_rpm_noise);
    if (window > 0.0) {
      // The controller derives speed from counts over its sample window.
      s.left_motor_rpm =
          static_cast<double>(left_count - last_left_count_) / cpr / window * 60.0 + noise(rng_);
      s.right_motor_rpm =
          static_cast<double>(right_count - last_right_count_) / cpr / window * 60.0 + noise(rng_);
    }
    last_left_count_ = left_count;
    last_right_count_ = right_count;
    last_encoder_stamp_ = now;
    drive_->pending_ = s;
    next_encoder_ += time::from_seconds(1.0 / params_.encoder_rate_hz);
  }

  auto& b = battery_->sample_;
  const double soc = std::clamp(
      params_.initial_state_of_charge - charge_used_ah_ / params_.battery_capacity_ah, 0.0, 1.0);
  b.stamp = now;
  b.state_of_charge = soc;
  b.current_a = current_a_;
  b.voltage_v = params_.battery_empty_v + (params_.battery_full_v - params_.battery_empty_v) * soc -
                params_.battery_internal_ohm * current_a_;
}

geometry::Vec3 Twin::locate_chamber() {
  // The chamber hangs plumb from a gimbal pivot on the lift carriage, so a
  // tilted body swings the pivot (and the chamber under it) sideways.
  const double pivot_z_base = lift_->rim_height_m() + params_.chamber_height_m;
  const geometry::Vec3 p_map_pivot =
      truth_.T_map_base_3d() * geometry::Vec3(params_.tcp_offset_x_m, 0.0, pivot_z_base);
  truth_.p_map_chamber = geometry::Vec2(p_map_pivot.x(), p_map_pivot.y());
  truth_.chamber_rim_z_m = p_map_pivot.z() - params_.chamber_height_m;
  return p_map_pivot;
}

void Twin::step_chamber(double dt, time::Time now) {
  const geometry::Vec3 p_map_pivot = locate_chamber();
  const double pivot_z_base = lift_->rim_height_m() + params_.chamber_height_m;
  const double tx = p_map_pivot.x();
  const double ty = p_map_pivot.y();
  int nearest = -1;
  double best = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < world_.rings.size(); ++i) {
    const double d = std::hypot(world_.rings[i].p_map.x() - tx, world_.rings[i].p_map.y() - ty);
    if (d < best) {
      best = d;
      nearest = static_cast<int>(i);
    }
  }
  const site::Ring* ring =
      nearest >= 0 ? &world_.rings[static_cast<std::size_t>(nearest)] : nullptr;
  // The rim lands on the collar while the two circles overlap (chamber and
  // collar of similar diameter); otherwise on the ground.
  const bool over_collar = ring != nullptr && best < ring->inner_diameter_m;
  // What the rim lands on, as a height in the lift's frame (the ground under
  // an untilted body is 0): the world surface relative to the pivot.
  const double surface_map = terrain_->height(tx, ty) + (over_collar ? ring->collar_height_m : 0.0);
  lift_->step(dt, surface_map - (p_map_pivot.z() - pivot_z_base));
  const bool resting = lift_->in_contact();
  if (resting && over_collar && !seated_) {
    seat_leaks_ = forced_leaks_ > 0 || (params_.seat_leak_probability > 0.0 &&
                                        std::uniform_real_distribution<double>(
                                            0.0, 1.0)(leak_rng_) < params_.seat_leak_probability);
    if (forced_leaks_ > 0) --forced_leaks_;
  }
  seated_ = resting && over_collar;
  const bool sealed = seated_ && !seat_leaks_ && best <= params_.seal_radius_m &&
                      std::abs(ring->tilt_rad) <= params_.gimbal_compliance_rad;
  ChamberContact contact;
  contact.resting = resting;
  contact.sealed = sealed;
  if (over_collar) {
    contact.ring = nearest;
    contact.flux_co2 = ring->sim_flux_co2;
    contact.flux_ch4 = ring->sim_flux_ch4;
    contact.flux_n2o = ring->sim_flux_n2o;
    contact.placement_ratio = best / params_.seal_radius_m;
    contact.tilt_ratio = std::abs(ring->tilt_rad) / params_.gimbal_compliance_rad;
  }
  gas_->step(dt, contact);
  gas_->set_silent(faults_.analyzers_silent);
  gas_->sample(time::to_seconds(now), now);
  truth_.lift_carriage_mm = lift_->carriage_mm();
  truth_.chamber_resting = resting;
  truth_.chamber_sealed = sealed;
  truth_.nearest_ring = nearest;
  truth_.tcp_radial_error_m = ring ? best : 0.0;
}

void Twin::integrate(double dt, time::Time now) {
  const double alpha = 1.0 - std::exp(-dt / params_.motor_time_constant_s);
  // Open-loop motors under load: each settles below its set-point by the
  // ground's resistance (softer ground resists more) and the uphill grade.
  auto loaded = [&](double target) {
    const double dir = target > 0.0 ? 1.0 : (target < 0.0 ? -1.0 : 0.0);
    const double uphill = std::max(0.0, -std::sin(truth_.pitch_rad) * dir);
    const double droop =
        std::min(0.9, params_.motor_load_droop * soft_ + params_.motor_grade_droop * uphill);
    return target * (1.0 - droop);
  };
  truth_.left_motor_rpm += (loaded(drive_->target_left_) - truth_.left_motor_rpm) * alpha;
  truth_.right_motor_rpm += (loaded(drive_->target_right_) - truth_.right_motor_rpm) * alpha;
  left_rev_ += truth_.left_motor_rpm / 60.0 * dt;
  right_rev_ += truth_.right_motor_rpm / 60.0 * dt;
  // Kinematic skid-steer model: each track moves the ground by (1 - slip) of
  // its speed; the slip ratio wanders (seeded) and grows with the turn rate;
  // the ICR factor widens the effective track; soft ground scales every term.
  const auto& sp = params_.slip;
  if (sp.slip_noise > 0.0) {
    std::normal_distribution<double> n01(0.0, 1.0);
    const double k = sp.slip_noise * std::sqrt(dt);
    slip_l_ =
        std::clamp(slip_l_ + k * n01(rng_) + (sp.longitudinal_slip - slip_l_) * dt, 0.0, 0.45);
    slip_r_ =
        std::clamp(slip_r_ + k * n01(rng_) + (sp.longitudinal_slip - slip_r_) * dt, 0.0, 0.45);
  }
  // The tracks meet soft ground over their length: its slip builds up as they enter.
  const double soft_target = truth_.ground_zone ? truth_.ground_zone->slip_factor : 1.0;
  soft_ += (soft_target - soft_) * (1.0 - std::exp(-dt / kGroundSettleS));
  const double soft = soft_;
  const double track_l = vehicle_.track_speed(truth_.left_motor_rpm);
  const double track_r = vehicle_.track_speed(truth_.right_motor_rpm);
  const double b = vehicle_.params().track_separation_m;
  const double turn_slip = sp.turn_slip_per_rps * std::abs(track_r - track_l) / b;
  truth_.slip_left = std::min(0.9, std::max((slip_l_ + turn_slip) * soft, faults_.slip_patch));
  truth_.slip_right = std::min(0.9, std::max((slip_r_ + turn_slip) * soft, faults_.slip_patch));
  // On a slope the tracks' speed is along the ground: its plane projection shrinks by cos(pitch).
  const double v_l = track_l * (1.0 - truth_.slip_left) * std::cos(truth_.pitch_rad);
  const double v_r = track_r * (1.0 - truth_.slip_right) * std::cos(truth_.pitch_rad);
  const double vx_prev = truth_.twist.vx;
  const double icr = 1.0 + (sp.icr_factor - 1.0) * soft;
  kinematics::Twist2 twist{0.5 * (v_l + v_r), (v_r - v_l) / (b * icr)};
  double vy = sp.lateral_gain * soft * twist.vx * twist.wz;

  auto& p = truth_.T_map_base;
  const geometry::Pose2 before = p;
  const double mid = p.yaw + 0.5 * twist.wz * dt;
  geometry::Pose2 next = kinematics::integrate(p, twist, dt);
  next.x += -std::sin(mid) * vy * dt;
  next.y += std::cos(mid) * vy * dt;
  const auto post = contacts_->blocking(before, next);
  if (post) {
    // Against a post: the body stays, the tracks spin (the encoders still count).
    next = before;
    twist = {};
    vy = 0.0;
  }
  p = next;
  truth_.twist = twist;
  // The accelerometer feels the drift start and stop as the turn does.
  ay_ = (vy - vy_) / dt;
  vy_ = vy;
  ax_ = (truth_.twist.vx - vx_prev) / dt;
  const double roll_before = truth_.roll_rad, pitch_before = truth_.pitch_rad;
  const double z_before = truth_.z_m;
  settle_on_terrain(dt);
  roll_rate_ = (truth_.roll_rad - roll_before) / dt;
  pitch_rate_ = (truth_.pitch_rad - pitch_before) / dt;
  // Heave: riding over the hummocks moves the body up and down, and the
  // accelerometer feels it (second difference of the height).
  const double vz = (truth_.z_m - z_before) / dt;
  az_ = heave_started_ ? (vz - vz_) / dt : 0.0;
  vz_ = vz;
  heave_started_ = true;
  for (auto& e : contacts_->update(p, now, post)) {
    if (contact_log_.size() < 1000) contact_log_.push_back(std::move(e));
  }
  truth_.collisions = contacts_->collisions();
  truth_.no_go_entries = contacts_->no_go_entries();
  truth_.vy = vy_;
  truth_.distance_m += std::hypot(p.x - before.x, p.y - before.y);
  const double mean_track_speed = 0.5 * (std::abs(track_l) + std::abs(track_r));
  current_a_ = params_.idle_current_a + params_.drive_current_a_per_mps * mean_track_speed;
  charge_used_ah_ += current_a_ * dt / 3600.0;
  truth_.energy_used_wh += battery_->sample_.voltage_v * current_a_ * dt / 3600.0;
}

}  // namespace we::sim
