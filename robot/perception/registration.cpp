#include "robot/perception/registration.hpp"

#include <Eigen/Geometry>
#include <pcl/console/print.h>
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::perception {

namespace {

using PointT = pcl::PointNormal;
using Cloud = pcl::PointCloud<PointT>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

Cloud::Ptr to_pcl(const PointCloud& in) {
  Cloud::Ptr out(new Cloud);
  out->reserve(in.points.size());
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    if (!in.points[i].allFinite()) continue;
    PointT p;
    p.x = in.points[i].x();
    p.y = in.points[i].y();
    p.z = in.points[i].z();
    if (in.has_normals()) {
      p.normal_x = in.normals[i].x();
      p.normal_y = in.normals[i].y();
      p.normal_z = in.normals[i].z();
    } else {
      p.normal_x = p.normal_y = p.normal_z = 0.0f;
    }
    out->push_back(p);
  }
  return out;
}

struct Matches {
  std::size_t matched = 0;  // points with a neighbour within the threshold
  double sum_d2 = 0.0;      // their squared distances [m^2]
};

// Each point of `a`, moved by T, against its nearest neighbour in `tree`.
Matches nearest_matches(const Cloud& a, const pcl::KdTreeFLANN<PointT>& tree,
                        const Eigen::Matrix4f& T, double threshold_m) {
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  const auto t2 = static_cast<float>(threshold_m * threshold_m);
  Matches m;
  for (const auto& p : a) {
    PointT q = p;
    q.getVector3fMap() = (T * Eigen::Vector4f(p.x, p.y, p.z, 1.0f)).head<3>();
    if (tree.nearestKSearch(q, 1, idx, d2) == 1 && d2[0] <= t2) {
      ++m.matched;
      m.sum_d2 += d2[0];
    }
  }
  return m;
}

double diagonal(const PointCloud& c) {
  Eigen::Vector3f lo = c.points.front(), hi = lo;
  for (const auto& p : c.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return static_cast<double>((hi - lo).norm());
}

Cloud::Ptr downsample(const Cloud::Ptr& in, double leaf) {
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<PointT> grid;
  grid.setInputCloud(in);
  const auto l = static_cast<float>(leaf);
  grid.setLeafSize(l, l, l);
  grid.filter(*out);
  return out;
}

// Normals by PCA over a radius, oriented towards the sensor at the origin,
// unless the cloud brings its own (a model's exact face normals, which point
// out of the material; a sensor cannot orient the far wall of a tube).
// Then only points whose normal is finite.
Cloud::Ptr with_normals(const Cloud::Ptr& in, double radius, bool has_normals) {
  if (has_normals) {
    for (auto& p : *in) p.getNormalVector3fMap().normalize();  // the voxel grid averaged them
  } else {
    pcl::NormalEstimationOMP<PointT, PointT> ne;
    ne.setNumberOfThreads(1);  // deterministic and one core, as the robot loop budget says
    ne.setInputCloud(in);
    ne.setRadiusSearch(radius);
    ne.compute(*in);
  }
  Cloud::Ptr out(new Cloud);
  for (const auto& p : *in) {
    if (std::isfinite(p.normal_x) && std::isfinite(p.normal_y) && std::isfinite(p.normal_z))
      out->push_back(p);
  }
  return out;
}

Features::Ptr fpfh(const Cloud::Ptr& cloud, double radius) {
  Features::Ptr f(new Features);
  pcl::FPFHEstimationOMP<PointT, PointT, pcl::FPFHSignature33> est;
  est.setNumberOfThreads(1);
  est.setInputCloud(cloud);
  est.setInputNormals(cloud);
  est.setRadiusSearch(radius);
  est.compute(*f);
  return f;
}

// Point-to-plane ICP, linearised (small angles) and damped: each step solves
// (J^T J + lambda I) x = -J^T r for x = (rotation, translation) over the
// correspondences within `max_dist`, residual r = n_t . (T p_s - p_t).
// Written here rather than through pcl::IterativeClosestPointWithNormals:
// its least-squares estimator returns NaN when the correspondences do not
// constrain all six directions (a flat patch, a few points), and Debian's
// PCL, built with assertions, aborts as soon as that NaN reaches a k-d tree.
// The damping keeps the step finite; a step that is not finite anyway ends
// the loop with the last good transform. Returns false with fewer than 6
// correspondences.
bool icp_point_to_plane(const Cloud& src, const Cloud& tgt, double max_dist, int iterations,
                        Eigen::Matrix4f& T) {
  Cloud::Ptr target(new Cloud(tgt));
  pcl::KdTreeFLANN<PointT> tree;
  tree.setInputCloud(target);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  const auto max_d2 = static_cast<float>(max_dist * max_dist);
  Eigen::Matrix4d Td = T.cast<double>();
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    int used = 0;
    for (const auto& p : src) {
      const Eigen::Vector3d q = (Td * Eigen::Vector4d(p.x, p.y, p.z, 1.0)).head<3>();
      if (!q.allFinite()) continue;
      PointT query;
      query.x = static_cast<float>(q.x());
      query.y = static_cast<float>(q.y());
      query.z = static_cast<float>(q.z());
      if (tree.nearestKSearch(query, 1, idx, d2) != 1 || d2[0] > max_d2) continue;
      const auto& t = (*target)[static_cast<std::size_t>(idx[0])];
      const Eigen::Vector3d n(t.normal_x, t.normal_y, t.normal_z);
      const Eigen::Vector3d pt(t.x, t.y, t.z);
      Eigen::Matrix<double, 6, 1> J;
      J << q.cross(n), n;
      const double res = n.dot(q - pt);
      A += J * J.transpose();
      b -= J * res;
      ++used;
    }
    if (used < 6) return it > 0;
    A.diagonal().array() += 1e-9 * A.trace() + 1e-12;
    const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(b);
    if (!x.allFinite()) break;
    Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
    const double angle = x.head<3>().norm();
    if (angle > 1e-12)
      step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, x.head<3>() / angle).toRotationMatrix();
    step.block<3, 1>(0, 3) = x.tail<3>();
    Td = step * Td;
    if (angle < 1e-7 && x.tail<3>().norm() < 1e-7) break;
  }
  T = Td.cast<float>();
  return true;
}

}  // namespace

std::string_view to_string(RegistrationMethod m) {
  switch (m) {
    case RegistrationMethod::kIcp:
      return "icp";
    case RegistrationMethod::kGlobal:
      return "global";
    case RegistrationMethod::kGlobalIcp:
      return "global_icp";
  }
  return "global_icp";
}

bool registration_method_from_string(std::string_view s, RegistrationMethod& out) {
  for (auto m : {RegistrationMethod::kIcp, RegistrationMethod::kGlobal,
                 RegistrationMethod::kGlobalIcp}) {
    if (to_string(m) == s) {
      out = m;
      return true;
    }
  }
  return false;
}

std::vector<std::string> RegistrationParams::validate() const {
  std::vector<std::string> e;
  using common::require_non_negative;
  require_non_negative(e, "voxel_m", voxel_m);
  require_non_negative(e, "normal_radius_m", normal_radius_m);
  require_non_negative(e, "feature_radius_m", feature_radius_m);
  require_non_negative(e, "max_correspondence_m", max_correspondence_m);
  require_non_negative(e, "overlap_threshold_m", overlap_threshold_m);
  common::require_positive(e, "sac_iterations", sac_iterations);
  if (sac_samples < 3) common::fail(e, "sac_samples", "must be at least 3", sac_samples);
  common::require_positive(e, "sac_correspondence_randomness", sac_correspondence_randomness);
  if (!(sac_similarity > 0.0 && sac_similarity < 1.0))
    common::fail(e, "sac_similarity", "must be within (0, 1)", sac_similarity);
  if (!(sac_inlier_fraction > 0.0 && sac_inlier_fraction <= 1.0))
    common::fail(e, "sac_inlier_fraction", "must be within (0, 1]", sac_inlier_fraction);
  common::require_positive(e, "icp_iterations", icp_iterations);
  return e;
}

double overlap_fraction(const PointCloud& a, const PointCloud& b, const geometry::Isometry3& T_b_a,
                        double threshold_m) {
  if (a.points.empty() || b.points.empty()) return 0.0;
  const Eigen::Matrix4f T = T_b_a.matrix().cast<float>();
  if (!T.allFinite()) return 0.0;
  const Cloud::Ptr cb = to_pcl(b);
  pcl::KdTreeFLANN<PointT> tree;
  tree.setInputCloud(cb);
  const Cloud::Ptr ca = to_pcl(a);
  return static_cast<double>(nearest_matches(*ca, tree, T, threshold_m).matched) /
         static_cast<double>(ca->size());
}

RegistrationResult register_clouds(const PointCloud& source, const PointCloud& target,
                                   RegistrationMethod method, const RegistrationParams& params,
                                   const geometry::Isometry3& initial) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("registration", errors));
  const auto t0 = std::chrono::steady_clock::now();
  // PCL prints its own warnings (too few correspondences, ...); the result says it instead.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  RegistrationResult r;
  if (source.points.size() < 10 || target.points.size() < 10) {
    r.message = "need at least 10 points in each cloud";
    return r;
  }
  const double diag = diagonal(target);
  const double voxel = params.voxel_m > 0.0 ? params.voxel_m : diag / 60.0;
  const double normal_r = params.normal_radius_m > 0.0 ? params.normal_radius_m : 2.5 * voxel;
  const double feature_r = params.feature_radius_m > 0.0 ? params.feature_radius_m : 6.0 * voxel;
  const double max_corr =
      params.max_correspondence_m > 0.0 ? params.max_correspondence_m : 1.5 * voxel;
  const double overlap_d = params.overlap_threshold_m > 0.0 ? params.overlap_threshold_m : voxel;

  const Cloud::Ptr src =
      with_normals(downsample(to_pcl(source), voxel), normal_r, source.has_normals());
  const Cloud::Ptr tgt =
      with_normals(downsample(to_pcl(target), voxel), normal_r, target.has_normals());
  r.source_points = src->size();
  r.target_points = tgt->size();
  if (src->size() < 10 || tgt->size() < 10) {
    r.message = "fewer than 10 points with normals after downsampling";
    return r;
  }

  Eigen::Matrix4f guess = initial.matrix().cast<float>();
  if (method != RegistrationMethod::kIcp) {
    const auto fs = fpfh(src, feature_r);
    const auto ft = fpfh(tgt, feature_r);
    pcl::SampleConsensusPrerejective<PointT, PointT, pcl::FPFHSignature33> sac;
    sac.setInputSource(src);
    sac.setSourceFeatures(fs);
    sac.setInputTarget(tgt);
    sac.setTargetFeatures(ft);
    sac.setMaximumIterations(params.sac_iterations);
    sac.setNumberOfSamples(params.sac_samples);
    sac.setCorrespondenceRandomness(params.sac_correspondence_randomness);
    sac.setSimilarityThreshold(static_cast<float>(params.sac_similarity));
    sac.setMaxCorrespondenceDistance(max_corr);
    sac.setInlierFraction(static_cast<float>(params.sac_inlier_fraction));
    // PCL's sampler draws from std::rand: seed it so a run repeats exactly.
    std::srand(params.seed);
    Cloud aligned;
    sac.align(aligned);
    if (!sac.hasConverged()) {
      r.message = "global registration found no consistent correspondence set";
      r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                      .count();
      return r;
    }
    guess = sac.getFinalTransformation();
  }
  Eigen::Matrix4f T = guess;
  if (!guess.allFinite()) {
    r.message = "the initial guess is not finite";
    return r;
  }
  if (method != RegistrationMethod::kGlobal) {
    if (!icp_point_to_plane(*src, *tgt, 3.0 * max_corr, params.icp_iterations, T)) {
      r.message = "ICP found too few correspondences";
      r.time_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      return r;
    }
  }
  // Debian's PCL keeps its assertions: a NaN reaching a k-d tree aborts.
  if (!T.allFinite()) {
    r.message = "registration diverged (non-finite transform)";
    r.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  r.converged = true;
  r.T_target_source.matrix() = T.cast<double>();

  // Overlap and fitness: each moved source point against its nearest target point.
  pcl::KdTreeFLANN<PointT> tree;
  tree.setInputCloud(tgt);
  const Matches m = nearest_matches(*src, tree, T, overlap_d);
  r.overlap = static_cast<double>(m.matched) / static_cast<double>(src->size());
  r.fitness = m.matched ? m.sum_d2 / static_cast<double>(m.matched) : 0.0;
  r.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace we::perception
