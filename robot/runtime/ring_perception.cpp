#include "robot/runtime/ring_perception.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::runtime {

std::vector<std::string> RingPerceptionParams::validate() const {
  std::vector<std::string> e;
  if (camera.empty()) e.push_back("camera: must name a camera of robot.cameras");
  common::require_positive(e, "rate_hz", rate_hz);
  common::require_positive(e, "max_range_m", max_range_m);
  common::require_positive(e, "max_survey_offset_m", max_survey_offset_m);
  common::add_prefixed(e, "pose.", pose.validate());
  return e;
}

RingPerception::RingPerception(const RingPerceptionParams& params, const site::Site& site)
    : params_(common::validated(params, "ring perception")),
      rings_(std::make_shared<const std::vector<site::Ring>>(site.rings)),
      estimator_(params.pose) {}

void RingPerception::set_rings(std::vector<site::Ring> rings) {
  auto next = std::make_shared<const std::vector<site::Ring>>(std::move(rings));
  std::lock_guard lock(mutex_);
  rings_ = std::move(next);
}

RingPerception::~RingPerception() { stop_worker(); }

void RingPerception::start_worker() {
  if (worker_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stopping_ = false;
  }
  worker_ = std::thread([this] { worker_loop(); });
}

void RingPerception::stop_worker() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void RingPerception::submit(Job job) {
  if (!worker_.joinable()) {
    auto r = process(job);
    std::lock_guard lock(mutex_);
    result_ = std::move(r);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    pending_ = std::move(job);  // a waiting older frame is dropped
  }
  wake_.notify_one();
}

std::optional<RingObservation> RingPerception::take() {
  std::lock_guard lock(mutex_);
  auto r = std::move(result_);
  result_.reset();
  return r;
}

bool RingPerception::busy() const {
  std::lock_guard lock(mutex_);
  return pending_.has_value() || running_job_;
}

void RingPerception::worker_loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || pending_.has_value(); });
    if (stopping_) return;
    Job job = std::move(*pending_);
    pending_.reset();
    running_job_ = true;
    lock.unlock();
    auto r = process(job);
    lock.lock();
    running_job_ = false;
    result_ = std::move(r);
  }
}

RingObservation RingPerception::process(const Job& job) const {
  // Gravity in the camera's optical frame, from the estimate's attitude.
  const geometry::Vec3 up_camera = job.T_map_camera.linear().transpose() * geometry::Vec3::UnitZ();
  const auto r = estimator_.estimate(job.frame, params_.method, up_camera);
  RingObservation o;
  o.stamp_s = time::to_seconds(job.stamp);
  o.registered = r.registered;
  o.used_fallback = r.used_fallback;
  o.overlap = r.overlap;
  o.time_ms = r.time_ms;
  o.message = r.message;
  if (!r.detected) return o;
  o.detected = true;
  o.T_camera_ring = r.T_camera_ring;
  o.T_map_ring = job.T_map_camera * r.T_camera_ring;
  o.T_odom_ring = job.T_odom_camera * r.T_camera_ring;
  // Which surveyed (or taught) ring: the nearest, horizontally.
  std::shared_ptr<const std::vector<site::Ring>> rings;
  {
    std::lock_guard lock(mutex_);
    rings = rings_;
  }
  double best = std::numeric_limits<double>::infinity();
  for (const auto& ring : *rings) {
    const double d = (o.T_map_ring.translation().head<2>() - ring.p_map).norm();
    if (d < best) {
      best = d;
      o.ring = ring.name;
    }
  }
  o.survey_offset_m = best;
  if (!(best <= params_.max_survey_offset_m)) {
    o.ring.clear();
    if (o.message.empty()) o.message = "no surveyed ring near the collar seen";
  }
  return o;
}

}  // namespace we::runtime
