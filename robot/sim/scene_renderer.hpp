#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "robot/geometry/triangle_mesh.hpp"
#include "robot/hal/camera.hpp"
#include "robot/sim/terrain.hpp"
#include "robot/site/site.hpp"

namespace we::sim {

/// How the simulated depth camera departs from the truth (Gemini 335L-like
/// active stereo): noise sigma = depth_noise_per_m2 z^2, random holes, holes
/// along depth edges (the stereo occlusion band), and a sun that changes in
/// brightness and direction from frame to frame.
struct CameraNoiseParams {
  double depth_noise_per_m2 = 0.002;  ///< sigma_z / z^2 [1/m]; 2 mm at 1 m
  double hole_fraction = 0.005;       ///< pixels with no depth at random
  double edge_hole_fraction = 0.3;    ///< chance of a hole on a depth edge
  double edge_threshold = 0.03;       ///< relative depth step that makes an edge
  double sun_variation = 0.1;         ///< frame brightness in 1 +- this
  double sun_elevation_deg = 45.0;    ///< mean sun elevation; it wanders +-15 deg
  double rgb_noise = 2.0;             ///< white noise per channel, 1 sigma [0-255 levels]

  /// A perfect camera: no depth noise, no holes, a steady sun, exact colours.
  static CameraNoiseParams none() {
    CameraNoiseParams n;
    n.depth_noise_per_m2 = n.hole_fraction = n.edge_hole_fraction = 0.0;
    n.sun_variation = n.rgb_noise = 0.0;
    return n;
  }

  std::vector<std::string> validate() const;
};

/// What moves between frames: the robot (its body shadows the ground) and
/// the chamber hanging from the lift.
struct DynamicScene {
  geometry::Isometry3 T_map_base = geometry::Isometry3::Identity();
  geometry::Vec3 p_map_chamber_rim = geometry::Vec3::Zero();  ///< rim centre [m]
  bool chamber = true;
};

/// A software z-buffer renderer for the twin's RGB-D cameras: the terrain
/// heightmap (0.1 m cells), vegetation clumps and posts, the collars (from
/// site::collar_mesh, the model perception registers against) and the
/// chamber. Flat-shaded triangles with a Lambert sun and the robot's shadow;
/// depth is perspective-correct (1/z interpolated). One thread, no GPU.
class SceneRenderer {
 public:
  /// A mesh with what shading and culling need, computed once.
  struct Colored {
    Colored(geometry::TriangleMesh mesh, const std::array<float, 3>& rgb);
    geometry::TriangleMesh mesh;  ///< in map
    std::array<float, 3> rgb;     ///< albedo, 0-1
    std::vector<geometry::Vec3> normals;    ///< per triangle
    std::vector<geometry::Vec3> centroids;  ///< per triangle
    geometry::Vec3 centre;                  ///< bounding sphere
    double radius = 0.0;
  };

  SceneRenderer(const Terrain& terrain, const site::Site& world);

  /// Renders into `out` (resized to the intrinsics). `rng` drives the noise;
  /// pass noise with all terms 0 for the exact geometry.
  void render(const geometry::Isometry3& T_map_camera, const hal::CameraIntrinsics& K,
              const DynamicScene& dynamic, const CameraNoiseParams& noise, std::mt19937_64& rng,
              hal::RgbdFrame& out) const;

  const std::vector<Colored>& objects() const { return objects_; }

 private:
  const Terrain& terrain_;
  std::vector<Colored> objects_;       // collars, vegetation, posts
  std::vector<std::uint8_t> ground_;   // per heightmap node: 0 firm, 1 soft, 2 water
  std::vector<float> tint_;            // per heightmap node: grass colour variation
};

}  // namespace we::sim
