// The control tick's last step: the lift interlock, the velocity loop and
// the set-points sent to the motor controller.
#include "robot/runtime/motion_output.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace we::runtime {
namespace {

using std::chrono::milliseconds;

class RecordingDrive : public hal::DriveController {
 public:
  void command_motor_rpm(double left, double right) override { sent.push_back({left, right}); }
  void stop() override { ++stops; }
  std::optional<hal::EncoderSample> poll_encoders() override { return std::nullopt; }
  std::vector<kinematics::TrackRpm> sent;
  int stops = 0;
};

TEST(MotionOutput, TheInterlockHoldsMotionAtZeroAndSaysSoOncePerWait) {
  const kinematics::TrackedKinematics kinematics({});
  RecordingDrive drive;
  MotionOutput motion({}, kinematics, drive);
  const kinematics::Twist2 forward{0.2, 0.0};
  EXPECT_TRUE(motion.drive(forward, false, std::nullopt, milliseconds(0), 0.033));
  EXPECT_FALSE(motion.drive(forward, false, std::nullopt, milliseconds(33), 0.033));
  ASSERT_EQ(drive.sent.size(), 2u);
  for (const auto& s : drive.sent) {
    EXPECT_EQ(s.left, 0.0);
    EXPECT_EQ(s.right, 0.0);
  }
  // Standing still while held is no new wait; allowed again, it drives.
  EXPECT_FALSE(motion.drive({}, false, std::nullopt, milliseconds(66), 0.033));
  EXPECT_FALSE(motion.drive(forward, true, std::nullopt, milliseconds(99), 0.033));
  EXPECT_GT(drive.sent.back().left, 0.0);
  EXPECT_EQ(drive.sent.back().left, kinematics.inverse(forward).left);
  // A later hold is a new wait.
  EXPECT_TRUE(motion.drive(forward, false, std::nullopt, milliseconds(132), 0.033));
}

// With a fresh encoder report the loop corrects towards the set speed; a
// stale one (the controller stopped reporting) must not wind it up: the
// kinematic set-points alone.
TEST(MotionOutput, AStaleEncoderReportFallsBackToTheKinematicSetPoints) {
  const kinematics::TrackedKinematics kinematics({});
  RecordingDrive drive;
  MotionOutput motion({}, kinematics, drive);
  const kinematics::Twist2 forward{0.2, 0.0};
  const auto kinematic = kinematics.inverse(forward);
  // The tracks report half the speed asked: the loop asks for more.
  const hal::EncoderSample slow{milliseconds(0), 0.5 * kinematic.left, 0.5 * kinematic.right, 0, 0};
  for (int i = 0; i < 10; ++i) motion.drive(forward, true, slow, milliseconds(10 * i), 0.033);
  EXPECT_GT(drive.sent.back().left, kinematic.left);
  motion.drive(forward, true, slow, milliseconds(500), 0.033);
  EXPECT_DOUBLE_EQ(drive.sent.back().left, kinematic.left);
  EXPECT_DOUBLE_EQ(drive.sent.back().right, kinematic.right);
  motion.stop();
  EXPECT_EQ(drive.stops, 1);
  EXPECT_EQ(motion.rpm_cmd().left, 0.0);
}

}  // namespace
}  // namespace we::runtime
