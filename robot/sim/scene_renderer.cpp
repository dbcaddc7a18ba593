#include "robot/sim/scene_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "robot/common/checks.hpp"
#include "robot/site/collar_model.hpp"

namespace we::sim {

namespace {

using geometry::Vec3;
using Vec3f = Eigen::Vector3f;
constexpr double kPi = std::numbers::pi;
constexpr float kNear = 0.05f;         // near clipping distance [m]
constexpr double kTerrainCellM = 0.1;  // rendered terrain cells [m]

// Albedos (linear 0-1).
constexpr std::array<float, 3> kGrass{0.36f, 0.42f, 0.20f};
constexpr std::array<float, 3> kPeat{0.24f, 0.19f, 0.13f};
constexpr std::array<float, 3> kWater{0.22f, 0.27f, 0.30f};
constexpr std::array<float, 3> kPvc{0.88f, 0.88f, 0.86f};
constexpr std::array<float, 3> kReed{0.25f, 0.36f, 0.12f};
constexpr std::array<float, 3> kPost{0.40f, 0.30f, 0.20f};
constexpr std::array<float, 3> kChamber{0.55f, 0.57f, 0.60f};
constexpr std::array<std::uint8_t, 3> kSky{196, 210, 226};

// The robot's body as a box in base_link, for its shadow [m].
constexpr double kBodyX = 0.45, kBodyY = 0.35, kBodyZ0 = 0.15, kBodyZ1 = 0.60;

// An upright prism of `sides` faces with a top, radius r0 at the foot and r1
// at the top, in map; `jitter` roughens vegetation.
geometry::TriangleMesh prism(const Vec3& foot, double r0, double r1, double height, int sides,
                             std::mt19937_64* jitter) {
  geometry::TriangleMesh m;
  std::uniform_real_distribution<double> u(0.75, 1.25);
  for (int s = 0; s < sides; ++s) {
    const double a = 2.0 * kPi * s / sides;
    const double k = jitter ? u(*jitter) : 1.0;
    m.vertices.push_back(foot + Vec3(r0 * k * std::cos(a), r0 * k * std::sin(a), 0.0));
    m.vertices.push_back(foot + Vec3(r1 * k * std::cos(a), r1 * k * std::sin(a), height));
  }
  m.vertices.push_back(foot + Vec3(0.0, 0.0, height));
  const auto n = static_cast<std::uint32_t>(sides);
  const std::uint32_t top = 2 * n;
  for (std::uint32_t s = 0; s < n; ++s) {
    const std::uint32_t a = 2 * s, b = 2 * ((s + 1) % n);
    m.triangles.push_back({a, b, a + 1});
    m.triangles.push_back({b, b + 1, a + 1});
    m.triangles.push_back({a + 1, b + 1, top});
  }
  return m;
}

// Slab test: does the ray p + t d (t > 0), in base_link, hit the body box?
bool hits_body(const Vec3& p, const Vec3& d) {
  double t0 = 1e-6, t1 = 1e9;
  const double lo[3] = {-kBodyX, -kBodyY, kBodyZ0}, hi[3] = {kBodyX, kBodyY, kBodyZ1};
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (p[i] < lo[i] || p[i] > hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - p[i]) / d[i], tb = (hi[i] - p[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// Per-frame lighting: sun direction and brightness, the robot's pose for its shadow.
struct Lighting {
  Vec3 sun_map;                       // unit, towards the sun
  Vec3 sun_base;                      // the same in base_link
  geometry::Isometry3 T_base_map;
  double brightness = 1.0;
  Vec3 camera_map;

  std::array<std::uint8_t, 3> shade(const std::array<float, 3>& albedo, const Vec3& normal,
                                    const Vec3& centroid) const {
    Vec3 n = normal;
    if (n.dot(camera_map - centroid) < 0.0) n = -n;  // two-sided
    double light = std::max(0.0, n.dot(sun_map));
    if (light > 0.0 && hits_body(T_base_map * centroid, sun_base)) light = 0.0;
    const double k = brightness * (0.35 + 0.75 * light);
    std::array<std::uint8_t, 3> out;
    for (int c = 0; c < 3; ++c)
      out[c] = static_cast<std::uint8_t>(std::clamp(albedo[c] * k * 255.0, 0.0, 255.0));
    return out;
  }
};

// The z-buffer and its triangle fill.
class Raster {
 public:
  Raster(const hal::CameraIntrinsics& K, std::vector<float>& z, std::vector<std::uint8_t>& rgb)
      : w_(K.width),
        h_(K.height),
        fx_(static_cast<float>(K.fx)),
        fy_(static_cast<float>(K.fy)),
        cx_(static_cast<float>(K.cx)),
        cy_(static_cast<float>(K.cy)),
        z_(z),
        rgb_(rgb) {}

  // Whether a point in the camera frame projects inside the image (with margin).
  bool visible(const Vec3f& p, float margin) const {
    if (p.z() < kNear) return false;
    const float u = fx_ * p.x() / p.z() + cx_, v = fy_ * p.y() / p.z() + cy_;
    return u > -margin && u < w_ + margin && v > -margin && v < h_ + margin;
  }

  // Fills a triangle given in the camera frame. Triangles reaching behind the
  // near plane are dropped: at the cameras' mounting heights no visible
  // ground is that close.
  void fill(const Vec3f& a, const Vec3f& b, const Vec3f& c, const std::array<std::uint8_t, 3>& col) {
    if (a.z() < kNear || b.z() < kNear || c.z() < kNear) return;
    const float ax = fx_ * a.x() / a.z() + cx_, ay = fy_ * a.y() / a.z() + cy_;
    const float bx = fx_ * b.x() / b.z() + cx_, by = fy_ * b.y() / b.z() + cy_;
    const float cx = fx_ * c.x() / c.z() + cx_, cy = fy_ * c.y() / c.z() + cy_;
    float area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    if (std::abs(area) < 1e-9f) return;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({ax, bx, cx}))));
    const int x1 = std::min(w_ - 1, static_cast<int>(std::ceil(std::max({ax, bx, cx}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({ay, by, cy}))));
    const int y1 = std::min(h_ - 1, static_cast<int>(std::ceil(std::max({ay, by, cy}))));
    if (x0 > x1 || y0 > y1) return;
    const float sign = area > 0 ? 1.0f : -1.0f;
    area *= sign;
    const float ia = 1.0f / a.z(), ib = 1.0f / b.z(), ic = 1.0f / c.z();
    // Edge functions, stepped per pixel: e0 opposite a, e1 opposite b, e2 opposite c.
    const float e0dx = -(cy - by) * sign;
    const float e1dx = -(ay - cy) * sign;
    const float e2dx = -(by - ay) * sign;
    auto edge = [&](float px, float py, float ux, float uy, float vx, float vy) {
      return ((vx - ux) * (py - uy) - (vy - uy) * (px - ux));
    };
    for (int y = y0; y <= y1; ++y) {
      const float py = static_cast<float>(y), px = static_cast<float>(x0);
      float e0 = edge(px, py, bx, by, cx, cy) * sign;
      float e1 = edge(px, py, cx, cy, ax, ay) * sign;
      float e2 = edge(px, py, ax, ay, bx, by) * sign;
      std::size_t k = static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) +
                      static_cast<std::size_t>(x0);
      for (int x = x0; x <= x1; ++x, ++k) {
        if (e0 >= 0.0f && e1 >= 0.0f && e2 >= 0.0f) {
          const float z = area / (e0 * ia + e1 * ib + e2 * ic);
          if (z < z_[k]) {
            z_[k] = z;
            rgb_[3 * k] = col[0];
            rgb_[3 * k + 1] = col[1];
            rgb_[3 * k + 2] = col[2];
          }
        }
        e0 += e0dx;
        e1 += e1dx;
        e2 += e2dx;
      }
    }
  }

 private:
  int w_, h_;
  float fx_, fy_, cx_, cy_;
  std::vector<float>& z_;
  std::vector<std::uint8_t>& rgb_;
};

}  // namespace

std::vector<std::string> CameraNoiseParams::validate() const {
  std::vector<std::string> errors;
  common::require_non_negative(errors, "depth_noise_per_m2", depth_noise_per_m2);
  if (!(hole_fraction >= 0.0 && hole_fraction < 1.0))
    common::fail(errors, "hole_fraction", "must be within [0, 1)", hole_fraction);
  if (!(edge_hole_fraction >= 0.0 && edge_hole_fraction <= 1.0))
    common::fail(errors, "edge_hole_fraction", "must be within [0, 1]", edge_hole_fraction);
  common::require_positive(errors, "edge_threshold", edge_threshold);
  if (!(sun_variation >= 0.0 && sun_variation < 1.0))
    common::fail(errors, "sun_variation", "must be within [0, 1)", sun_variation);
  if (!(sun_elevation_deg >= 15.0 && sun_elevation_deg <= 90.0))
    common::fail(errors, "sun_elevation_deg", "must be within [15, 90] deg", sun_elevation_deg);
  common::require_non_negative(errors, "rgb_noise", rgb_noise);
  return errors;
}

SceneRenderer::Colored::Colored(geometry::TriangleMesh m, const std::array<float, 3>& albedo)
    : mesh(std::move(m)), rgb(albedo) {
  Vec3 lo = mesh.vertices.front(), hi = lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  centre = 0.5 * (lo + hi);
  radius = 0.5 * (hi - lo).norm();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    normals.push_back(mesh.normal(t));
    centroids.push_back((mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) /
                        3.0);
  }
}

SceneRenderer::SceneRenderer(const Terrain& terrain, const site::Site& world) : terrain_(terrain) {
  for (const auto& ring : world.rings) {
    auto mesh = site::collar_mesh(site::collar_geometry(ring));
    const Vec3 foot(ring.p_map.x(), ring.p_map.y(), terrain.height(ring.p_map.x(), ring.p_map.y()));
    const geometry::Isometry3 T =
        geometry::make_isometry(foot, geometry::Rpy{ring.tilt_rad, 0.0, 0.0});
    for (auto& v : mesh.vertices) v = T * v;
    objects_.emplace_back(std::move(mesh), kPvc);
  }
  std::mt19937_64 jitter(0x5eed);
  for (const auto& o : world.sim.obstacles) {
    const Vec3 foot(o.p_map.x(), o.p_map.y(), terrain.height(o.p_map.x(), o.p_map.y()));
    if (o.kind == site::ObstacleKind::kPost) {
      objects_.emplace_back(prism(foot, o.radius_m, o.radius_m, o.height_m, 12, nullptr), kPost);
    } else {
      objects_.emplace_back(prism(foot, o.radius_m, 0.6 * o.radius_m, o.height_m, 10, &jitter),
                            kReed);
    }
  }
  const auto nodes =
      static_cast<std::size_t>(terrain.nx()) * static_cast<std::size_t>(terrain.ny());
  ground_.assign(nodes, 0);
  tint_.assign(nodes, 1.0f);
  std::uniform_real_distribution<float> u(0.8f, 1.2f);
  for (int j = 0; j < terrain.ny(); ++j) {
    for (int i = 0; i < terrain.nx(); ++i) {
      const auto k = static_cast<std::size_t>(j) * static_cast<std::size_t>(terrain.nx()) +
                     static_cast<std::size_t>(i);
      tint_[k] = u(jitter);
      const auto* z = terrain.zone_at(terrain.x0() + i * terrain.resolution(),
                                      terrain.y0() + j * terrain.resolution());
      if (z) ground_[k] = z->kind == site::GroundKind::kWater ? 2 : 1;
    }
  }
}

void SceneRenderer::render(const geometry::Isometry3& T_map_camera, const hal::CameraIntrinsics& K,
                           const DynamicScene& dynamic, const CameraNoiseParams& noise,
                           std::mt19937_64& rng, hal::RgbdFrame& out) const {
  const auto pixels = static_cast<std::size_t>(K.width) * static_cast<std::size_t>(K.height);
  out.intrinsics = K;
  std::vector<float> zbuf(pixels, std::numeric_limits<float>::infinity());
  out.rgb.assign(3 * pixels, 0);
  Raster raster(K, zbuf, out.rgb);
  const Eigen::Isometry3f T_cam_map = T_map_camera.inverse().cast<float>();

  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Lighting light;
  const double elevation = (noise.sun_elevation_deg + 15.0 * u(rng)) * kPi / 180.0;
  const double azimuth = kPi * u(rng);
  light.sun_map = Vec3(std::cos(elevation) * std::cos(azimuth),
                       std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  light.T_base_map = dynamic.T_map_base.inverse();
  light.sun_base = light.T_base_map.linear() * light.sun_map;
  light.brightness = 1.0 + noise.sun_variation * u(rng);
  light.camera_map = T_map_camera.translation();

  // Terrain: the heightmap nodes within range, every kTerrainCellM.
  const double res = terrain_.resolution();
  const int step = std::max(1, static_cast<int>(std::lround(kTerrainCellM / res)));
  const Vec3 cam = T_map_camera.translation();
  const double range = K.max_range_m;
  auto clampi = [](int v, int lo, int hi) { return std::clamp(v, lo, hi); };
  const int i0 = clampi(static_cast<int>((cam.x() - range - terrain_.x0()) / res), 0,
                        terrain_.nx() - 1) / step * step;
  const int i1 = clampi(static_cast<int>((cam.x() + range - terrain_.x0()) / res), 0,
                        terrain_.nx() - 1);
  const int j0 = clampi(static_cast<int>((cam.y() - range - terrain_.y0()) / res), 0,
                        terrain_.ny() - 1) / step * step;
  const int j1 = clampi(static_cast<int>((cam.y() + range - terrain_.y0()) / res), 0,
                        terrain_.ny() - 1);
  const int ni = (i1 - i0) / step + 1, nj = (j1 - j0) / step + 1;
  if (ni >= 2 && nj >= 2) {
    std::vector<Vec3f> p_cam(static_cast<std::size_t>(ni) * static_cast<std::size_t>(nj));
    std::vector<Vec3> p_map(p_cam.size());
    for (int b = 0; b < nj; ++b) {
      for (int a = 0; a < ni; ++a) {
        const int i = i0 + a * step, j = j0 + b * step;
        const auto k = static_cast<std::size_t>(b) * static_cast<std::size_t>(ni) +
                       static_cast<std::size_t>(a);
        p_map[k] = Vec3(terrain_.x0() + i * res, terrain_.y0() + j * res, terrain_.node(i, j));
        p_cam[k] = T_cam_map * p_map[k].cast<float>();
      }
    }
    const float margin = 2.0f * static_cast<float>(K.fx * kTerrainCellM / 0.3);
    for (int b = 0; b + 1 < nj; ++b) {
      for (int a = 0; a + 1 < ni; ++a) {
        const auto k00 = static_cast<std::size_t>(b) * static_cast<std::size_t>(ni) +
                         static_cast<std::size_t>(a);
        const auto k10 = k00 + 1, k01 = k00 + static_cast<std::size_t>(ni), k11 = k01 + 1;
        if (!raster.visible(p_cam[k00], margin) && !raster.visible(p_cam[k11], margin) &&
            !raster.visible(p_cam[k10], margin) && !raster.visible(p_cam[k01], margin))
          continue;
        const int i = i0 + a * step, j = j0 + b * step;
        const auto node = static_cast<std::size_t>(j) * static_cast<std::size_t>(terrain_.nx()) +
                          static_cast<std::size_t>(i);
        const auto kind = ground_[node];
        std::array<float, 3> albedo = kind == 2 ? kWater : kind == 1 ? kPeat : kGrass;
        for (auto& c : albedo) c *= tint_[node];
        const Vec3 centroid = 0.25 * (p_map[k00] + p_map[k10] + p_map[k01] + p_map[k11]);
        const Vec3 n1 = (p_map[k10] - p_map[k00]).cross(p_map[k11] - p_map[k00]).normalized();
        const Vec3 n2 = (p_map[k11] - p_map[k00]).cross(p_map[k01] - p_map[k00]).normalized();
        raster.fill(p_cam[k00], p_cam[k10], p_cam[k11], light.shade(albedo, n1, centroid));
        raster.fill(p_cam[k00], p_cam[k11], p_cam[k01], light.shade(albedo, n2, centroid));
      }
    }
  }

  auto draw = [&](const Colored& o) {
    // Whole-object cull on its bounding sphere.
    const Vec3f c_cam = T_cam_map * o.centre.cast<float>();
    if (c_cam.z() < -o.radius || (o.centre - cam).norm() - o.radius > range) return;
    std::vector<Vec3f> v_cam(o.mesh.vertices.size());
    for (std::size_t i = 0; i < v_cam.size(); ++i)
      v_cam[i] = T_cam_map * o.mesh.vertices[i].cast<float>();
    for (std::size_t t = 0; t < o.mesh.triangles.size(); ++t) {
      const auto& tri = o.mesh.triangles[t];
      raster.fill(v_cam[tri[0]], v_cam[tri[1]], v_cam[tri[2]],
                  light.shade(o.rgb, o.normals[t], o.centroids[t]));
    }
  };
  for (const auto& o : objects_) draw(o);
  if (dynamic.chamber) {
    // The LI-COR 8200-01S-like chamber: a 0.25 m cylinder over its rim.
    draw(Colored(prism(dynamic.p_map_chamber_rim, 0.125, 0.125, 0.25, 24, nullptr), kChamber));
  }

  // The sensor: range limits, stereo noise growing with z^2, holes, edges.
  out.depth_m.assign(pixels, 0.0f);
  const float zmin = static_cast<float>(K.min_range_m), zmax = static_cast<float>(K.max_range_m);
  const auto w = static_cast<std::size_t>(K.width);
  // Irwin-Hall(4) from four 16-bit fields of one 64-bit draw: mean 2, sigma
  // sqrt(1/3); a cheap near-Gaussian (std::normal_distribution costs 4x as
  // much per pixel and this runs 256k times a frame).
  const double sigma_unit = 1.0 / std::sqrt(1.0 / 3.0);
  auto gauss = [&]() {
    const std::uint64_t r = rng();
    double s = 0.0;
    for (int i = 0; i < 4; ++i) s += static_cast<double>((r >> (16 * i)) & 0xffff) / 65536.0;
    return (s - 2.0) * sigma_unit;
  };
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (std::size_t k = 0; k < pixels; ++k) {
    const float z = zbuf[k];
    if (!std::isfinite(z)) {
      out.rgb[3 * k] = kSky[0];
      out.rgb[3 * k + 1] = kSky[1];
      out.rgb[3 * k + 2] = kSky[2];
      continue;
    }
    if (z < zmin || z > zmax) continue;
    if (noise.hole_fraction > 0.0 && u01(rng) < noise.hole_fraction) continue;
    if (noise.edge_hole_fraction > 0.0) {
      const std::size_t x = k % w;
      const float zr = x + 1 < w ? zbuf[k + 1] : z;
      const float zd = k + w < pixels ? zbuf[k + w] : z;
      const float jump = std::max(std::abs(zr - z), std::abs(zd - z));
      if (jump > noise.edge_threshold * z && u01(rng) < noise.edge_hole_fraction) continue;
    }
    const double sigma = noise.depth_noise_per_m2 * z * z;
    out.depth_m[k] = sigma > 0.0 ? static_cast<float>(z + sigma * gauss()) : z;
  }
  if (noise.rgb_noise > 0.0) {
    // Triangular noise from two 8-bit fields per channel (sigma 104.1 levels before scaling).
    const double scale = noise.rgb_noise / 104.1;
    for (std::size_t k = 0; k < pixels; ++k) {
      const std::uint64_t r = rng();
      for (int c = 0; c < 3; ++c) {
        const double n = static_cast<double>(((r >> (16 * c)) & 0xff) + ((r >> (16 * c + 8)) & 0xff)) -
                         255.0;
        const double v = out.rgb[3 * k + static_cast<std::size_t>(c)] + n * scale;
        out.rgb[3 * k + static_cast<std::size_t>(c)] =
            static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
      }
    }
  }
}

}  // namespace we::sim
