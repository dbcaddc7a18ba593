#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "robot/hal/camera.hpp"
#include "robot/perception/ring_pose_estimator.hpp"
#include "robot/site/site.hpp"
#include "robot/time/clock.hpp"

namespace we::runtime {

/// When and how the robot looks for rings (DESIGN.md section 6 step 4).
struct RingPerceptionParams {
  bool enabled = true;
  std::string camera = "target";  ///< the camera looking at the collar (robot.cameras)
  double rate_hz = 2.0;           ///< frames looked at per second while a ring is near [Hz]
  double max_range_m = 1.0;  ///< look while a surveyed ring in view is this close to the camera [m]
  double max_survey_offset_m = 0.3;  ///< farther from every surveyed ring is none of them [m]
  /// During a navigation, look while planning and following the path too,
  /// not only while targeting, aligning (whose frames place the TCP) and
  /// backing out of a ring (whose sightings fix the heading for the next
  /// leg). On the way a frame only adds a map correction and the display's
  /// ring, for a frame's cost: most of a simulated mission's wall time, and
  /// a real camera's frames cost the worker.
  bool while_following = false;
  perception::RegistrationMethod method = perception::RegistrationMethod::kGlobalIcp;
  perception::RingPoseParams pose;

  std::vector<std::string> validate() const;
};

/// A collar the camera saw, in map: T_map_ring = T_map_camera * T_camera_ring,
/// with T_map_camera from the frames tree (map -> odom -> base_link -> the
/// camera's calibrated mount) at the frame's capture.
struct RingObservation {
  bool detected = false;  ///< a collar was in the frame
  std::string ring;       ///< the nearest surveyed ring; "" when none is within max_survey_offset_m
  double stamp_s = 0.0;   ///< capture time on the loop clock [s]
  bool registered = false;     ///< overlap reached the threshold
  bool used_fallback = false;  ///< the pose is the centroid guess
  geometry::Isometry3 T_map_ring = geometry::Isometry3::Identity();
  /// The same through odom (odom -> base_link -> the mount) at the capture:
  /// what the TCP alignment uses, free of GNSS corrections.
  geometry::Isometry3 T_odom_ring = geometry::Isometry3::Identity();
  geometry::Isometry3 T_camera_ring = geometry::Isometry3::Identity();
  double survey_offset_m = 0.0;  ///< horizontal distance from the surveyed position [m]
  double overlap = 0.0;
  double time_ms = 0.0;  ///< the pipeline, on the worker
  std::string message;
};

/// Runs the ring pose pipeline off the robot loop. The loop submits a frame
/// with the camera's pose; a worker thread estimates the collar's pose and
/// the loop takes the result on a later tick. Only the newest frame waits: a
/// frame not yet started when another arrives is dropped. Without a worker
/// (lockstep runs, tests) submit() estimates at once, so a seeded run
/// repeats exactly.
class RingPerception {
 public:
  struct Job {
    hal::RgbdFrame frame;
    geometry::Isometry3 T_map_camera = geometry::Isometry3::Identity();
    geometry::Isometry3 T_odom_camera = geometry::Isometry3::Identity();
    time::Time stamp{0};
  };

  /// Throws std::invalid_argument for invalid params.
  RingPerception(const RingPerceptionParams& params, const site::Site& site);
  ~RingPerception();
  RingPerception(const RingPerception&) = delete;
  RingPerception& operator=(const RingPerception&) = delete;

  void start_worker();
  /// Joins the worker; a job in progress finishes first. Idempotent.
  void stop_worker();
  void submit(Job job);
  /// The newest result not taken yet.
  std::optional<RingObservation> take();
  /// A job waits or runs: the loop need not capture another frame yet.
  bool busy() const;
  const RingPerceptionParams& params() const { return params_; }
  /// The rings sightings are matched against, replaced (a ring taught since
  /// the start); a job already running finishes with the old ones.
  void set_rings(std::vector<site::Ring> rings);
  /// Which detector runs (and why a configured model did not load).
  const std::string& detector_message() const { return estimator_.detector_message(); }
  std::string_view detector_name() const { return estimator_.detector_name(); }

 private:
  RingObservation process(const Job& job) const;
  void worker_loop();

  RingPerceptionParams params_;
  std::shared_ptr<const std::vector<site::Ring>> rings_;  // guarded by mutex_, swapped whole
  perception::RingPoseEstimator estimator_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<Job> pending_;
  bool running_job_ = false;
  bool stopping_ = false;
  std::optional<RingObservation> result_;
  std::thread worker_;
};

}  // namespace we::runtime
