#include <gtest/gtest.h>

#include <cmath>

#include "robot/lift/lift_controller.hpp"
#include "robot/lift/lift_protocol.hpp"
#include "robot/sim/sim_lift.hpp"

namespace we::lift {
namespace {

using time::Time;

TEST(LiftProtocol, FramesRoundTripThroughTheDecoder) {
  std::vector<std::uint8_t> stream = {0x00, 0x13, 0x37};  // garbage first
  const auto move = make_move_to(7, 32000, 2000, 4000);
  Status st;
  st.state = DeviceState::kMoving;
  st.position_steps = -42;
  st.flags = status_flag::kContact | status_flag::kHomed;
  for (const auto& f :
       {move, make_status(8, st), make_nack(9, MsgType::kMoveTo, ErrorCode::kNotHomed)}) {
    const auto b = encode(f);
    stream.insert(stream.end(), b.begin(), b.end());
  }
  Decoder d;
  // Fed one byte at a time, as a UART delivers them.
  std::vector<Frame> frames;
  for (auto byte : stream) {
    for (auto& f : d.feed(&byte, 1)) frames.push_back(std::move(f));
  }
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].type, MsgType::kMoveTo);
  EXPECT_EQ(frames[0].payload, move.payload);
  const auto back = parse_status(frames[1]);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->position_steps, -42);
  EXPECT_TRUE(back->has(status_flag::kContact));
  EXPECT_EQ(frames[2].payload[1], static_cast<std::uint8_t>(ErrorCode::kNotHomed));
  EXPECT_EQ(d.bytes_skipped(), 3u);
  EXPECT_EQ(d.crc_errors(), 0u);
}

TEST(LiftProtocol, BadChecksumIsRejectedAndTheNextFrameStillDecodes) {
  auto bad = encode(Frame{1, MsgType::kHome, {}});
  bad[4] ^= 0xFF;  // corrupt the CRC
  const auto good = encode(Frame{2, MsgType::kPing, {}});
  bad.insert(bad.end(), good.begin(), good.end());
  Decoder d;
  const auto frames = d.feed(bad);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].seq, 2);
  EXPECT_EQ(d.crc_errors(), 1u);
  // CRC-16/CCITT-FALSE check value.
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16_ccitt(check, 9), 0x29B1);
}

// The controller against the twin's firmware, both stepped like the robot loop.
// Without the fault retries unless asked: most tests check how a fault is
// detected, the retries have their own.
LiftParams without_retries() {
  LiftParams p;
  p.fault_retries = 0;
  return p;
}

struct Bench {
  explicit Bench(const LiftParams& p = without_retries())
      : lift(sim::SimLiftParams{}), ctl(p, lift) {}
  // Runs `s` seconds: mechanism at 250 Hz, controller at 30 Hz. Surface 0.05 m (a collar).
  void run(double s, double surface = 0.05) {
    const int steps = static_cast<int>(s * 250);
    for (int i = 0; i < steps; ++i) {
      lift.step(0.004, surface);
      now += std::chrono::milliseconds(4);
      if (i % 8 == 0) ctl.tick(now);
    }
  }
  sim::SimLift lift;
  LiftController ctl;
  Time now{0};
};

TEST(LiftController, FullCycleHomesLowersSealsAndRaises) {
  Bench b;
  ASSERT_TRUE(b.ctl.home(b.now));
  b.run(3.0);
  ASSERT_EQ(b.ctl.state(), LiftState::kHomeLocked) << b.ctl.fault();
  EXPECT_TRUE(b.lift.brackets_locked());
  EXPECT_NEAR(b.lift.carriage_mm(), 0.0, 0.1);
  std::string why;
  EXPECT_FALSE(b.ctl.lower(b.now, /*robot_moving=*/true, &why));
  EXPECT_NE(why.find("moving"), std::string::npos);
  ASSERT_TRUE(b.ctl.lower(b.now, false, &why)) << why;
  b.run(25.0);
  ASSERT_EQ(b.ctl.state(), LiftState::kSealed) << b.ctl.fault();
  // Rim at 0.40 m with the carriage up: contact on a 5 cm collar at 350 mm, then overtravel.
  EXPECT_NEAR(b.ctl.contact_mm(), 350.0, 1.5);
  EXPECT_NEAR(b.lift.carriage_mm(), 365.0, 1.5);
  EXPECT_TRUE(b.lift.in_contact());
  EXPECT_FALSE(b.lift.brackets_locked());
  ASSERT_TRUE(b.ctl.raise(b.now, &why)) << why;
  b.run(25.0);
  EXPECT_EQ(b.ctl.state(), LiftState::kHomeLocked) << b.ctl.fault();
  EXPECT_TRUE(b.lift.brackets_locked());
}

TEST(LiftController, StallIsAFault) {
  Bench b;
  b.ctl.home(b.now);
  b.run(3.0);
  b.ctl.lower(b.now, false);
  b.run(2.0);
  b.lift.faults().stall = true;
  b.run(2.0);
  EXPECT_EQ(b.ctl.state(), LiftState::kFault);
  EXPECT_NE(b.ctl.fault().find("stall"), std::string::npos) << b.ctl.fault();
}

// A stall that frees itself (a reed in the screw): the lift homes again
// every fault_retry_interval_s, and once it is up and locked the count
// starts over. A stall that stays is given up after fault_retries.
TEST(LiftController, AFaultIsRetriedUntilTheChamberIsHomeThenTheCountStartsOver) {
  LiftParams p;
  p.fault_retry_interval_s = 10.0;
  p.fault_retries = 3;
  Bench b(p);
  b.ctl.home(b.now);
  b.run(3.0);
  ASSERT_TRUE(b.ctl.lower(b.now, false));
  b.run(5.0);
  ASSERT_GT(b.lift.carriage_mm(), 20.0);
  b.lift.faults().stall = true;
  b.run(1.0);
  ASSERT_EQ(b.ctl.state(), LiftState::kFault);
  b.run(8.0);  // before the interval: no retry yet
  EXPECT_EQ(b.ctl.state(), LiftState::kFault);
  EXPECT_EQ(b.ctl.fault_retries_used(), 0);
  b.run(2.0);  // the first retry, into the stall again
  EXPECT_EQ(b.ctl.fault_retries_used(), 1);
  EXPECT_EQ(b.ctl.state(), LiftState::kFault);
  b.lift.faults().stall = false;
  b.run(30.0);  // the second retry homes
  EXPECT_EQ(b.ctl.state(), LiftState::kHomeLocked) << b.ctl.fault();
  EXPECT_NEAR(b.lift.carriage_mm(), 0.0, 0.1);
  EXPECT_TRUE(b.lift.brackets_locked());
  EXPECT_EQ(b.ctl.fault_retries_used(), 0);

  // A stall that stays: three retries, then the fault stands for an operator.
  ASSERT_TRUE(b.ctl.lower(b.now, false));
  b.run(5.0);
  b.lift.faults().stall = true;
  b.run(60.0);
  EXPECT_EQ(b.ctl.state(), LiftState::kFault);
  EXPECT_EQ(b.ctl.fault_retries_used(), 3);
}

TEST(LiftController, AnEStopIsNeverRetried) {
  LiftParams p;
  p.fault_retry_interval_s = 1.0;
  Bench b(p);
  b.ctl.home(b.now);
  b.run(3.0);
  b.ctl.lower(b.now, false);
  b.run(5.0);
  b.ctl.estop(b.now);
  b.run(20.0);
  EXPECT_EQ(b.ctl.state(), LiftState::kFault);
  EXPECT_EQ(b.ctl.fault_retries_used(), 0);
}

TEST(LiftController, StuckTopSwitchIsDetected) {
  Bench closed;
  closed.lift.faults().top_switch_stuck_closed = true;
  closed.ctl.home(closed.now);
  closed.run(3.0);
  closed.ctl.lower(closed.now, false);
  closed.run(5.0);
  EXPECT_EQ(closed.ctl.state(), LiftState::kFault);
  EXPECT_NE(closed.ctl.fault().find("stuck"), std::string::npos) << closed.ctl.fault();

  Bench open;
  open.lift.faults().top_switch_stuck_open = true;
  open.ctl.home(open.now);
  open.run(35.0);
  EXPECT_EQ(open.ctl.state(), LiftState::kFault);
  EXPECT_NE(open.ctl.fault().find("homing timed out"), std::string::npos) << open.ctl.fault();
}

TEST(LiftController, SilentControllerTimesOut) {
  Bench b;
  b.ctl.home(b.now);
  b.run(3.0);
  b.lift.faults().silent = true;
  b.run(1.0);
  EXPECT_EQ(b.ctl.state(), LiftState::kFault);
  EXPECT_NE(b.ctl.fault().find("no reply"), std::string::npos) << b.ctl.fault();
}

TEST(LiftController, NoContactDownToTheLimitIsAFault) {
  Bench b;
  b.ctl.home(b.now);
  b.run(3.0);
  b.ctl.lower(b.now, false);
  b.run(30.0, /*surface=*/-1.0);  // a hole: nothing under the chamber
  EXPECT_EQ(b.ctl.state(), LiftState::kFault);
  EXPECT_NE(b.ctl.fault().find("no contact"), std::string::npos) << b.ctl.fault();
}

TEST(LiftController, EStopMidMoveStopsTheLift) {
  Bench b;
  b.ctl.home(b.now);
  b.run(3.0);
  b.ctl.lower(b.now, false);
  b.run(5.0);
  const double at = b.lift.carriage_mm();
  ASSERT_GT(at, 20.0);
  b.ctl.estop(b.now);
  b.run(2.0);
  EXPECT_EQ(b.ctl.state(), LiftState::kFault);
  EXPECT_NEAR(b.lift.carriage_mm(), at, 1.0);  // stopped at once; the screw holds it
  // Homing clears it.
  ASSERT_TRUE(b.ctl.home(b.now));
  b.run(30.0);
  EXPECT_EQ(b.ctl.state(), LiftState::kHomeLocked) << b.ctl.fault();
}

TEST(LiftController, InvalidParamsAreRejected) {
  sim::SimLift lift({});
  LiftParams p;
  p.steps_per_mm = 0;
  p.lower_max_mm = 500;
  EXPECT_THROW(LiftController(p, lift), std::invalid_argument);
}

}  // namespace
}  // namespace we::lift
