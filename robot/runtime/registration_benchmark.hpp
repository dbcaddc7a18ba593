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
};

struct RegistrationRow {
  std::string env;
  std::string method;
  double pos_err_mm = 0.0;      ///< mean over successful frames, at the rim centre
  double rot_err_deg = 0.0;     ///< collar axis, mean over successful frames
  double overlap = 0.0;         ///< mean over detected frames
  double success = 0.0;         ///< registered with overlap >= 0.2, percent of frames
  double time_ms_median = 0.0;  ///< whole pipeline per frame
  int frames = 0;
};

std::vector<RegistrationRow> run_registration_benchmark(const RegistrationBenchmarkOptions& opt);

}  // namespace we::runtime
