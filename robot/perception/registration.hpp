#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "robot/perception/point_cloud.hpp"

namespace we::perception {

/// icp: point-to-plane ICP from the initial guess (the paper's centroid
/// guess); global: FPFH features and SampleConsensusPrerejective, the robust
/// global step (in place of the paper's learned Predator, which is not
/// available here); global_icp: global, then ICP.
enum class RegistrationMethod { kIcp, kGlobal, kGlobalIcp };
std::string_view to_string(RegistrationMethod m);
bool registration_method_from_string(std::string_view s, RegistrationMethod& out);

/// Lengths are in the clouds' unit [m]; 0 means "from the cloud": a fraction
/// of the target's bounding-box diagonal, so the same settings register a
/// 20 cm collar and a 20 m room.
struct RegistrationParams {
  double voxel_m = 0.0;           ///< leaf of the features and the global step; 0: diagonal / 60
  double icp_voxel_m = 0.0;       ///< leaf of ICP and the overlap; 0: voxel_m
  double normal_radius_m = 0.0;   ///< 0: 2.5 voxels (of each leaf)
  double feature_radius_m = 0.0;  ///< FPFH support; 0: 6 voxels
  double max_correspondence_m = 0.0;      ///< SAC inlier distance; 0: 1.5 voxels
  double icp_max_correspondence_m = 0.0;  ///< ICP's pairing distance; 0: 3 x max_correspondence_m
  double overlap_threshold_m = 0.0;       ///< a source point "matches" within this; 0: 1 ICP voxel
  int sac_iterations = 50000;
  int sac_samples = 3;
  int sac_correspondence_randomness = 5;
  double sac_similarity = 0.9;  ///< edge-length ratio of the prerejection
  double sac_inlier_fraction = 0.25;
  int icp_iterations = 60;
  unsigned seed = 1;  ///< SAC's sampling (PCL draws from std::rand)

  std::vector<std::string> validate() const;
};

struct RegistrationResult {
  bool converged = false;
  geometry::Isometry3 T_target_source = geometry::Isometry3::Identity();
  double fitness = 0.0;  ///< mean squared distance of matched source points [m^2]
  double overlap = 0.0;  ///< fraction of source points with a target point within the threshold
  double time_ms = 0.0;
  std::size_t source_points = 0;  ///< after downsampling to the ICP leaf
  std::size_t target_points = 0;
  int icp_iterations = 0;  ///< ICP steps taken (0 for the global method alone)
  std::string message;     ///< why it did not converge, if it did not
};

/// Fraction of `a`'s points that, moved by T_b_a, have a point of `b` within
/// `threshold_m` (a k-d tree on b).
double overlap_fraction(const PointCloud& a, const PointCloud& b, const geometry::Isometry3& T_b_a,
                        double threshold_m);

/// A target prepared once for many sources: downsampled to both leaves, with
/// normals, FPFH features and k-d trees. The ring's template is registered
/// against every camera frame, and its preparation is most of the cost.
class RegistrationTarget {
 public:
  /// Throws std::invalid_argument for invalid params. A target of fewer than
  /// 10 points is kept, and every alignment onto it fails with a message.
  RegistrationTarget(const PointCloud& target, const RegistrationParams& params);
  ~RegistrationTarget();
  RegistrationTarget(RegistrationTarget&&) noexcept;
  RegistrationTarget& operator=(RegistrationTarget&&) noexcept;

  /// Registers `source` onto this target (p_target = T * p_source). Clouds
  /// that are too small come back as a result that did not converge.
  RegistrationResult align(
      const PointCloud& source, RegistrationMethod method,
      const geometry::Isometry3& initial = geometry::Isometry3::Identity()) const;
  const RegistrationParams& params() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One registration of `source` onto `target` (p_target = T * p_source):
/// RegistrationTarget(target, params).align(source, method, initial).
RegistrationResult register_clouds(
    const PointCloud& source, const PointCloud& target, RegistrationMethod method,
    const RegistrationParams& params,
    const geometry::Isometry3& initial = geometry::Isometry3::Identity());

}  // namespace we::perception
