#include "robot/perception/ring_pose_estimator.hpp"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/perception/ring_template.hpp"

namespace we::perception {

namespace {

using geometry::Vec3;

// Plane by PCA and a least-squares (Kasa) circle in it: the centroid guess.
// Returns false when the points do not span a plane.
bool centroid_guess(const PointCloud& obs, const site::CollarGeometry& g, const Vec3& up,
                    geometry::Isometry3& T_camera_ring) {
  if (obs.points.size() < 10) return false;
  Vec3 mean = Vec3::Zero();
  for (const auto& p : obs.points) mean += p.cast<double>();
  mean /= static_cast<double>(obs.points.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : obs.points) {
    const Vec3 d = p.cast<double>() - mean;
    C += d * d.transpose();
  }
  // The axis: gravity up when known (often only a wall is visible, whose
  // points do not span the collar's plane), else the direction of least spread.
  Vec3 axis;
  if (up.norm() > 0.5) {
    axis = up.normalized();
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    axis = es.eigenvectors().col(0);
    if (axis.dot(-mean) < 0.0) axis = -axis;  // up, towards the camera
  }
  const Vec3 e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  // Kasa fit: x^2 + y^2 + D x + E y + F = 0 in the plane.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& p : obs.points) {
    const Vec3 d = p.cast<double>() - mean;
    const double x = d.dot(e1), y = d.dot(e2);
    const Eigen::Vector3d row(x, y, 1.0);
    A += row * row.transpose();
    b += row * -(x * x + y * y);
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);
  if (!s.allFinite()) return false;
  const Vec3 rim_centre = mean + e1 * (-0.5 * s(0)) + e2 * (-0.5 * s(1));
  // The visible points sit near the rim: the collar origin is on the ground below it.
  T_camera_ring = geometry::Isometry3::Identity();
  T_camera_ring.translation() = rim_centre - axis * (g.height_m - 0.5 * g.wall_thickness_m);
  Eigen::Matrix3d R;
  R.col(2) = axis;
  R.col(0) = e1;
  R.col(1) = axis.cross(e1);
  T_camera_ring.linear() = R;
  T_camera_ring = canonical_ring_pose(T_camera_ring);
  return true;
}

}  // namespace

geometry::Isometry3 canonical_ring_pose(const geometry::Isometry3& T) {
  const Vec3 z = T.linear().col(2).normalized();
  Vec3 x = Vec3::UnitX() - z * z.x();  // the camera's x on the collar plane
  if (x.norm() < 1e-6) x = z.unitOrthogonal();
  x.normalize();
  geometry::Isometry3 out = T;
  out.linear().col(0) = x;
  out.linear().col(1) = z.cross(x);
  out.linear().col(2) = z;
  return out;
}

std::vector<std::string> RingPoseParams::validate() const {
  std::vector<std::string> e;
  common::add_prefixed(e, "detector.", detector.validate());
  common::add_prefixed(e, "projection.", projection.validate());
  common::add_prefixed(e, "model.", model.validate());
  common::add_prefixed(e, "registration.", registration.validate());
  common::add_prefixed(e, "collar.", collar.validate());
  if (!(min_overlap > 0.0 && min_overlap <= 1.0))
    common::fail(e, "min_overlap", "must be within (0, 1]", min_overlap);
  common::require_positive(e, "template_points_per_cm2", template_points_per_cm2);
  return e;
}

namespace {

// The detector looks for the collar the template models.
RingDetectorParams detector_for(const RingPoseParams& p) {
  RingDetectorParams d = p.detector;
  d.rim_diameter_m = p.collar.inner_diameter_m + 2.0 * p.collar.wall_thickness_m;
  return d;
}

}  // namespace

RingPoseEstimator::RingPoseEstimator(const RingPoseParams& params)
    : params_(common::validated(params, "ring pose")),
      detector_(make_ring_detector(detector_for(params), params.model, detector_message_)),
      template_(ring_template(params.collar, params.template_points_per_cm2, 1)),
      target_(template_, params.registration) {}

RingPoseResult RingPoseEstimator::estimate(const hal::RgbdFrame& frame,
                                           RegistrationMethod method,
                                           const geometry::Vec3& up_camera) const {
  const auto t0 = std::chrono::steady_clock::now();
  RingPoseResult r;
  auto done = [&]() {
    r.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  const auto det = detector_->detect(frame);
  if (!det) {
    r.message = "no ring in the image";
    return done();
  }
  r.detected = true;
  const PointCloud obs = project_depth(frame, det->mask, params_.projection);
  r.points = obs.points.size();
  geometry::Isometry3 guess;
  if (!centroid_guess(obs, params_.collar, up_camera, guess)) {
    r.detected = false;
    r.message = "the ring's mask has too little depth";
    return done();
  }
  r.T_camera_ring = guess;
  // The observation goes onto the template: every observed point has its
  // counterpart on the full model, while most of the model (the far outer
  // wall, the near inner wall) is hidden from the camera and would pull ICP
  // the other way.
  const auto& rp = params_.registration;
  const geometry::Isometry3 guess_ring_camera = guess.inverse();
  const auto axis_cos = [&](const geometry::Isometry3& T_ring_camera) {
    return T_ring_camera.inverse().linear().col(2).dot(guess.linear().col(2));
  };
  const double cos_30deg = std::cos(30.0 * 3.14159265358979 / 180.0);
  RegistrationResult reg;
  if (method == RegistrationMethod::kIcp) {
    reg = target_.align(obs, method, guess_ring_camera);
  } else {
    // The global step alone, then the collar's near-symmetry: a 5 cm tube
    // seen from above looks much the same upside down, and FPFH cannot tell.
    // Gravity can: a solution whose axis points down is turned over through
    // the flip z -> h - z (about the x axis at mid-height); one tilted
    // sideways (past 30 deg from the guess's axis) is wrong, and global_icp
    // refines from the centroid guess instead.
    reg = target_.align(obs, RegistrationMethod::kGlobal, guess_ring_camera);
    if (reg.converged && axis_cos(reg.T_target_source) < -cos_30deg) {
      geometry::Isometry3 flip = geometry::Isometry3::Identity();
      flip.linear() =
          Eigen::AngleAxisd(3.14159265358979, geometry::Vec3::UnitX()).toRotationMatrix();
      flip.translation() = geometry::Vec3(0.0, 0.0, params_.collar.height_m);
      reg.T_target_source = flip * reg.T_target_source;
    }
    const bool tilted = reg.converged && axis_cos(reg.T_target_source) < cos_30deg;
    // global_icp refines what the global step found, and verifies it: along
    // a tube's wall FPFH matches at any height, so SAC's best hypothesis can
    // sit a few centimetres off, and ICP from there settles in the wrong
    // place. ICP from the centroid guess is the other hypothesis; the one
    // that explains more of the observation (the share of its points on the
    // template) wins. When SAC found nothing, the guess's is the answer.
    if (method == RegistrationMethod::kGlobalIcp) {
      auto from_guess = target_.align(obs, RegistrationMethod::kIcp, guess_ring_camera);
      if (reg.converged && !tilted) {
        auto from_global = target_.align(obs, RegistrationMethod::kIcp, reg.T_target_source);
        reg = from_global.converged && from_global.overlap > from_guess.overlap
                  ? std::move(from_global)
                  : std::move(from_guess);
      } else {
        reg = std::move(from_guess);
      }
    } else if (tilted) {
      reg.converged = false;
      reg.message = "the global solution tilts the collar past 30 deg";
    }
  }

  const bool axis_off = reg.converged && axis_cos(reg.T_target_source) < cos_30deg;
  const geometry::Isometry3 T_camera_ring = reg.T_target_source.inverse();
  // The paper's overlap: the share of the template that found the observation.
  r.overlap = reg.converged ? overlap_fraction(template_, obs, T_camera_ring,
                                               rp.overlap_threshold_m > 0 ? rp.overlap_threshold_m
                                                                          : 0.005)
                            : 0.0;

  if (reg.converged && r.overlap >= params_.min_overlap && !axis_off) {
    r.registered = true;
    r.T_camera_ring = canonical_ring_pose(T_camera_ring);
  } else {
    r.used_fallback = true;
    r.message = reg.converged ? "registration overlap below the threshold: centroid fallback"
                              : reg.message + ": centroid fallback";
  }
  return done();
}

}  // namespace we::perception
