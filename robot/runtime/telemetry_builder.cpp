#include "robot/runtime/telemetry_builder.hpp"

#include "robot/control/regulated_pure_pursuit.hpp"

namespace we::runtime {

NavigationTelemetry navigation_telemetry(const navigation::NavStatus& st) {
  NavigationTelemetry n;
  n.phase = navigation::to_string(st.phase);
  n.outcome = navigation::to_string(st.outcome);
  n.message = st.message;
  n.ring = st.goal.ring;
  n.has_goal = st.has_staging;
  n.goal = st.staging;
  n.distance_left_m = st.distance_left_m;
  n.eta_s = st.eta_s;
  n.tracking_error_m = st.tracking_error_m;
  n.tcp_error_m = st.tcp_error_m;
  n.staging_time_s = st.staging_time_s;
  n.plan_ms = st.plan_ms;
  n.path_length_m = st.path_length_m;
  n.replans = st.replans;
  n.path_seq = st.path_seq;
  n.targeting = navigation::to_string(st.targeting);
  n.target_frames = st.target_frames;
  n.target_odom = st.target_odom;
  n.target_set_s = st.target_set_s;
  n.controller = control::to_string(st.rpp);
  return n;
}

void add_gnss(const std::optional<hal::drivers::UbxNavPvt>& pvt,
              const std::optional<hal::drivers::UbxRelPosNed>& relpos, Telemetry& t) {
  if (pvt) {
    t.gnss_fix_type = pvt->fix_type;
    t.gnss_carr_soln = pvt->carr_soln;
    t.gnss_wgs84 = {pvt->lat_deg, pvt->lon_deg, pvt->height_m};
    t.gnss_h_acc_m = pvt->h_acc_m;
  }
  if (relpos) {
    t.gnss_heading_deg = relpos->heading_deg;
    t.gnss_heading_valid = relpos->heading_valid() && relpos->carr_soln() == 2;
  }
}

void add_perception(const RingObservation& o, time::Time now, Telemetry& t) {
  t.perception_detected = o.detected;
  t.perception_ring = o.ring;
  t.perception_registered = o.registered;
  t.p_map_ring_seen = o.T_map_ring.translation();
  t.perception_survey_offset_m = o.survey_offset_m;
  t.perception_overlap = o.overlap;
  t.perception_time_ms = o.time_ms;
  t.perception_age_s = time::to_seconds(now) - o.stamp_s;
}

}  // namespace we::runtime
