#pragma once

#include <cstddef>
#include <optional>

#include "robot/hal/device_set.hpp"
#include "robot/hal/drivers/gnss_decoder.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"
#include "robot/runtime/localization_pipeline.hpp"
#include "robot/time/clock.hpp"

namespace we::runtime {

/// The robot's state sensors read at their task rates into the
/// localization pipeline (DESIGN.md section 4): the motor controller's
/// encoders, the battery monitor, the IMU, and the GNSS receiver's bytes
/// through the UBX/NMEA stream decoder. It keeps the newest reading of each
/// for control, the interlocks and telemetry. The one place a hardware
/// driver's samples enter the core. Loop thread only.
class SensorIntake {
 public:
  /// `devices` and `localization` outlive the intake.
  SensorIntake(hal::DeviceSet& devices, LocalizationPipeline& localization)
      : devices_(devices), localization_(localization) {}

  /// Reads the motor controller's encoders (if a sample is due).
  void poll_encoders();
  /// Reads the battery monitor.
  void poll_battery();
  /// Reads every IMU sample since the last call (none without an IMU);
  /// `now` is their arrival on the loop clock.
  void poll_imu(time::Time now);
  /// Reads the GNSS bytes since the last call and decodes them; `now` is
  /// their arrival on the loop clock. Returns true when the position
  /// estimate restarted from RTK since the last call.
  bool poll_gnss(time::Time now);

  const std::optional<hal::EncoderSample>& last_encoders() const { return last_encoders_; }
  /// The body twist the encoders measure (forward kinematics).
  const kinematics::Twist2& encoder_twist() const { return twist_; }
  /// The newest battery reading (stamp 0 before the first).
  const hal::BatterySample& battery() const { return battery_; }
  const std::optional<hal::ImuSample>& last_imu() const { return last_imu_; }
  /// When the newest IMU sample arrived; none before the first.
  const std::optional<time::Time>& last_imu_arrival() const { return last_imu_arrival_; }
  const std::optional<hal::drivers::UbxNavPvt>& last_pvt() const { return last_pvt_; }
  const std::optional<hal::drivers::UbxRelPosNed>& last_relpos() const { return last_relpos_; }
  const hal::drivers::GnssDecoder& gnss_decoder() const { return gnss_decoder_; }

 private:
  hal::DeviceSet& devices_;
  LocalizationPipeline& localization_;
  hal::drivers::GnssDecoder gnss_decoder_;
  kinematics::Twist2 twist_;
  std::optional<hal::EncoderSample> last_encoders_;
  hal::BatterySample battery_;
  std::optional<hal::ImuSample> last_imu_;
  std::optional<time::Time> last_imu_arrival_;
  std::optional<hal::drivers::UbxNavPvt> last_pvt_;
  std::optional<hal::drivers::UbxRelPosNed> last_relpos_;
  std::size_t restarts_ = 0;  // the position UKF's reinitialisations reported so far
};

}  // namespace we::runtime
