// The ring perception worker: the same answer on its thread as inline, the
// newest frame only, and a clean stop.
#include "robot/runtime/ring_perception.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "robot/sim/twin.hpp"

namespace we::runtime {
namespace {

const geometry::Isometry3 kTBaseCamera =
    geometry::make_isometry({0.45, 0.0, 0.55}, {-2.4435, 0.0, -1.5708});  // config: camera_target

struct Scene {
  site::Site site;
  RingPerception::Job job;
  Scene() {
    site.name = "t";
    site.datum = {56.2295, 9.5810, 62.0};
    site.rings.push_back({"R7", {2.0, 1.0}, 0.05, 0.20});
    sim::TwinParams tp;
    tp.seed = 3;
    tp.cameras.push_back({"target", "camera_target", {}, kTBaseCamera});
    const geometry::Pose2 staging{2.0 - 1.05, 1.0, 0.0};
    sim::Twin twin(tp, {}, staging, site);
    job.frame = *twin.cameras()[0]->capture();
    job.T_map_camera = twin.ground_truth().T_map_base_3d() * kTBaseCamera;
    job.stamp = time::Time(std::chrono::seconds(4));
  }
};

std::optional<RingObservation> wait_for(RingPerception& p) {
  for (int i = 0; i < 500; ++i) {
    if (auto o = p.take()) return o;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return std::nullopt;
}

TEST(RingPerception, TheWorkerGivesTheInlineAnswer) {
  const Scene s;
  RingPerception inline_perception({}, s.site);
  inline_perception.submit(s.job);
  const auto a = inline_perception.take();
  ASSERT_TRUE(a);
  EXPECT_FALSE(inline_perception.take());  // taken once
  EXPECT_TRUE(a->detected);
  EXPECT_TRUE(a->registered) << a->message;
  EXPECT_EQ(a->ring, "R7");
  EXPECT_DOUBLE_EQ(a->stamp_s, 4.0);
  EXPECT_LT(a->survey_offset_m, 0.01);

  RingPerception worker({}, s.site);
  worker.start_worker();
  worker.submit(s.job);
  const auto b = wait_for(worker);
  ASSERT_TRUE(b);
  EXPECT_FALSE(worker.busy());
  EXPECT_EQ(b->ring, a->ring);
  EXPECT_LT((b->T_map_ring.translation() - a->T_map_ring.translation()).norm(), 1e-12);
  worker.stop_worker();
  worker.stop_worker();  // idempotent
}

TEST(RingPerception, OnlyTheNewestFrameWaitsAndAFarCollarIsNoSurveyedRing) {
  Scene s;
  // The survey says the ring is 1 m away from where the camera sees it.
  s.site.rings.front().p_map = {3.0, 1.0};
  RingPerception worker({}, s.site);
  worker.start_worker();
  for (int i = 0; i < 5; ++i) {
    auto job = s.job;
    job.stamp = time::Time(std::chrono::seconds(i));
    worker.submit(std::move(job));
  }
  std::optional<RingObservation> last;
  while (auto o = wait_for(worker)) {
    last = o;
    if (!worker.busy() && !(last->stamp_s < 4.0)) break;
  }
  ASSERT_TRUE(last);
  EXPECT_DOUBLE_EQ(last->stamp_s, 4.0);  // older frames waiting were dropped
  EXPECT_TRUE(last->detected);
  EXPECT_TRUE(last->ring.empty());
  EXPECT_GT(last->survey_offset_m, 0.9);
}

TEST(RingPerception, BadParamsAreRefused) {
  RingPerceptionParams p;
  p.rate_hz = 0.0;
  EXPECT_THROW(RingPerception(p, {}), std::invalid_argument);
}

}  // namespace
}  // namespace we::runtime
