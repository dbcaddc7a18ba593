#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "robot/perception/ring_pose_estimator.hpp"
#include "robot/sim/twin.hpp"

namespace we::runtime {

/// The paper's registration table in the twin: `setups` robot poses around
/// the staging pose of a collar (some turned so the collar is cropped at the
/// image border; the chamber always hides part of it), `runs` seeded frames
/// each, for each environment profile and method.
struct RegistrationBenchmarkOptions {
  struct Environment {
    std::string name;      ///< indoor, outdoor
    sim::TwinParams twin;  ///< that profile (terrain, camera noise), with the target camera
  };
  std::vector<Environment> environments;
  perception::RingPoseParams pose;
  int setups = 10;
  int runs = 10;
  std::uint64_t seed = 1;
  /// A frame succeeds by the truth when its pose (registered or the
  /// fallback) is within both of these of the true collar [mm, deg].
  double truth_pos_mm = 5.0;
  double truth_rot_deg = 2.0;
};

struct RegistrationRow {
  std::string env;
  std::string method;
  double pos_err_mm = 0.0;      ///< mean over successful frames, at the rim centre
  double rot_err_deg = 0.0;     ///< collar axis, mean over successful frames
  double overlap = 0.0;         ///< mean over detected frames
  double success = 0.0;         ///< registered with overlap >= 0.2, percent of frames (its verdict)
  double truth_success = 0.0;   ///< percent of frames within the truth-graded limits
  double pos_err_all_mm = 0.0;  ///< over every frame with a pose, fallbacks included
  double pos_err_common_mm = 0.0;  ///< over the frames every method registered
  /// The rim in map through the calibrated camera mount (the robot's pose
  /// exact) against the true rim: what placement inherits, over registered frames.
  double pos_err_map_mm = 0.0;
  double time_ms_median = 0.0;  ///< whole pipeline per frame that reached registration
  int frames = 0;
};

std::vector<RegistrationRow> run_registration_benchmark(const RegistrationBenchmarkOptions& opt);

}  // namespace we::runtime
