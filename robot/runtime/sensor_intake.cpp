#include "robot/runtime/sensor_intake.hpp"

#include <variant>

namespace we::runtime {

void SensorIntake::poll_encoders() {
  auto sample = devices_.drive().poll_encoders();
  if (!sample) return;
  localization_.on_encoders(*sample);
  twist_ = localization_.encoder_twist();
  last_encoders_ = sample;
}

void SensorIntake::poll_battery() {
  if (auto b = devices_.battery().poll()) battery_ = *b;
}

void SensorIntake::poll_imu(time::Time now) {
  auto* imu = devices_.imu();
  if (imu == nullptr) return;
  auto samples = imu->poll();
  localization_.on_imu(samples);
  if (samples.empty()) return;
  last_imu_ = samples.back();
  last_imu_arrival_ = now;
}

bool SensorIntake::poll_gnss(time::Time now) {
  auto* gnss = devices_.gnss();
  if (gnss == nullptr) return false;
  const auto messages = gnss_decoder_.feed(gnss->read());
  localization_.on_gnss(messages, now);
  for (const auto& m : messages) {
    if (const auto* pvt = std::get_if<hal::drivers::UbxNavPvt>(&m)) last_pvt_ = *pvt;
    if (const auto* rel = std::get_if<hal::drivers::UbxRelPosNed>(&m)) last_relpos_ = *rel;
  }
  const auto restarts = localization_.position_ukf().stats().reinitialisations;
  if (restarts == restarts_) return false;
  restarts_ = restarts;
  return true;
}

}  // namespace we::runtime
