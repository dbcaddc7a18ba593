#include "robot/perception/ring_template.hpp"

#include <cmath>
#include <random>

namespace we::perception {

PointCloud ring_template(const site::CollarGeometry& collar, double points_per_cm2,
                         std::uint64_t seed) {
  const auto mesh = site::collar_mesh(collar);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud out;
  double carry = 0.0;  // fractional points carried from face to face
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const auto& a = mesh.vertices[tri[0]];
    const auto& b = mesh.vertices[tri[1]];
    const auto& c = mesh.vertices[tri[2]];
    carry += mesh.area(t) * 1e4 * points_per_cm2;
    const Eigen::Vector3f n = mesh.normal(t).cast<float>();
    for (; carry >= 1.0; carry -= 1.0) {
      // Uniform on the triangle: the square-root trick.
      const double r1 = std::sqrt(u(rng)), r2 = u(rng);
      const geometry::Vec3 p = (1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c;
      out.points.push_back(p.cast<float>());
      out.normals.push_back(n);
    }
  }
  return out;
}

}  // namespace we::perception
