// The telemetry snapshot's pure parts: the navigator's status, the GNSS fix
// and heading, the last ring seen.
#include "robot/runtime/telemetry_builder.hpp"

#include <gtest/gtest.h>

namespace we::runtime {
namespace {

TEST(TelemetryBuilder, TheNavigatorsStatusIsNamedAsTheApiNamesIt) {
  navigation::NavStatus st;
  st.phase = navigation::NavPhase::kAligning;
  st.outcome = navigation::NavOutcome::kNoPath;
  st.targeting = navigation::Targeting::kRegistered;
  st.goal.ring = "R3";
  st.has_staging = true;
  st.staging = {1.0, 2.0, 0.5};
  st.tcp_error_m = 0.004;
  st.path_seq = 7;
  const auto n = navigation_telemetry(st);
  EXPECT_EQ(n.phase, "aligning");
  EXPECT_EQ(n.outcome, "no_path");
  EXPECT_EQ(n.targeting, "registered");
  EXPECT_EQ(n.ring, "R3");
  EXPECT_TRUE(n.has_goal);
  EXPECT_EQ(n.goal.y, 2.0);
  EXPECT_EQ(n.tcp_error_m, 0.004);
  EXPECT_EQ(n.path_seq, 7u);
}

// The moving-base heading is shown valid only when the receiver flags it
// and its carrier solution is fixed (float headings are decimetres off).
TEST(TelemetryBuilder, TheHeadingIsValidOnlyWhenFlaggedAndRtkFixed) {
  hal::drivers::UbxNavPvt pvt;
  pvt.fix_type = 3;
  pvt.carr_soln = 2;
  pvt.lat_deg = 56.2;
  pvt.h_acc_m = 0.014;
  hal::drivers::UbxRelPosNed rel;
  rel.heading_deg = 91.5;
  rel.flags = 256u | (2u << 3);  // heading valid, carrier fixed
  Telemetry t;
  add_gnss(pvt, rel, t);
  EXPECT_EQ(t.gnss_fix_type, 3);
  EXPECT_EQ(t.gnss_carr_soln, 2);
  EXPECT_EQ(t.gnss_wgs84.lat_deg, 56.2);
  EXPECT_EQ(t.gnss_h_acc_m, 0.014);
  EXPECT_EQ(t.gnss_heading_deg, 91.5);
  EXPECT_TRUE(t.gnss_heading_valid);
  rel.flags = 256u | (1u << 3);  // float
  add_gnss(pvt, rel, t);
  EXPECT_FALSE(t.gnss_heading_valid);
  rel.flags = 2u << 3;  // fixed, heading not flagged
  add_gnss(pvt, rel, t);
  EXPECT_FALSE(t.gnss_heading_valid);
  Telemetry none;
  add_gnss(std::nullopt, std::nullopt, none);
  EXPECT_FALSE(none.gnss_heading_valid);
  EXPECT_EQ(none.gnss_fix_type, Telemetry{}.gnss_fix_type);
}

TEST(TelemetryBuilder, TheLastRingSeenCarriesItsAgeFromTheCapture) {
  RingObservation o;
  o.detected = true;
  o.registered = true;
  o.ring = "R2";
  o.stamp_s = 10.0;
  o.T_map_ring.translation() = geometry::Vec3(2.5, 0.01, 0.0);
  o.overlap = 0.6;
  Telemetry t;
  add_perception(o, std::chrono::milliseconds(10'750), t);
  EXPECT_TRUE(t.perception_detected);
  EXPECT_TRUE(t.perception_registered);
  EXPECT_EQ(t.perception_ring, "R2");
  EXPECT_EQ(t.p_map_ring_seen.x(), 2.5);
  EXPECT_EQ(t.perception_overlap, 0.6);
  EXPECT_NEAR(t.perception_age_s, 0.75, 1e-12);
}

}  // namespace
}  // namespace we::runtime
