#include "robot/perception/registration.hpp"

#include <pcl/console/print.h>
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/perception/nearest_neighbours.hpp"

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

// Each point of `a`, moved by T, against its nearest neighbour in `b`.
Matches nearest_matches(const std::vector<Eigen::Vector3f>& a, const NearestNeighbours& b,
                        const Eigen::Matrix4f& T, double threshold_m) {
  const auto t2 = static_cast<float>(threshold_m * threshold_m);
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = T.block<3, 1>(0, 3);
  Matches m;
  for (const auto& p : a) {
    const auto n = b.nearest(R * p + t);
    if (n.index >= 0 && n.distance2 <= t2) {
      ++m.matched;
      m.sum_d2 += n.distance2;
    }
  }
  return m;
}

std::vector<Eigen::Vector3f> xyz(const Cloud& c) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(c.size());
  for (const auto& p : c) out.push_back(p.getVector3fMap());
  return out;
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
// The damping (1e-4 of the mean eigenvalue) keeps the step finite where the
// surface leaves a direction free (the spin of a tube about its axis); a step
// that is not finite anyway ends the loop with the last good transform.
// T always receives the last transform computed; only kConverged means it
// is a fit (a loop that ran out of iterations, or lost its correspondences
// on the way, did not converge).
enum class IcpEnd { kConverged, kIterationLimit, kTooFewCorrespondences, kNotFinite };
struct IcpOutcome {
  IcpEnd end = IcpEnd::kIterationLimit;
  int iterations = 0;
};

IcpOutcome icp_point_to_plane(const std::vector<Eigen::Vector3f>& src, const Cloud& tgt,
                              const NearestNeighbours& tree, double max_dist, int iterations,
                              Eigen::Matrix4f& T) {
  IcpOutcome out;
  const auto max_d2 = static_cast<float>(max_dist * max_dist);
  Eigen::Matrix4d Td = T.cast<double>();
  double previous_rms = -1.0;
  int previous_used = 0;
  for (int it = 0; it < iterations; ++it) {
    out.iterations = it + 1;
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    int used = 0;
    double sum_res2 = 0.0;
    const Eigen::Matrix3d R = Td.topLeftCorner<3, 3>();
    const Eigen::Vector3d tr = Td.block<3, 1>(0, 3);
    for (const auto& p : src) {
      const Eigen::Vector3d q = R * p.cast<double>() + tr;
      if (!q.allFinite()) continue;
      const auto n_q = tree.nearest(q.cast<float>());
      if (n_q.index < 0 || n_q.distance2 > max_d2) continue;
      const auto& t = tgt[static_cast<std::size_t>(n_q.index)];
      const Eigen::Vector3d n(t.normal_x, t.normal_y, t.normal_z);
      const Eigen::Vector3d pt(t.x, t.y, t.z);
      Eigen::Matrix<double, 6, 1> J;
      J << q.cross(n), n;
      const double res = n.dot(q - pt);
      A += J * J.transpose();
      b -= J * res;
      sum_res2 += res * res;
      ++used;
    }
    if (used < 6) {
      out.end = IcpEnd::kTooFewCorrespondences;
      break;
    }
    // Converged when the fit stops improving: the same pairs and an rms
    // residual within 0.1 % of the last. Sliding along what the surface
    // leaves free (the spin of a tube) changes neither.
    const double rms = std::sqrt(sum_res2 / used);
    if (previous_rms >= 0.0 && std::abs(rms - previous_rms) <= 1e-3 * previous_rms &&
        std::abs(used - previous_used) <= used / 200) {
      out.end = IcpEnd::kConverged;
      break;
    }
    previous_rms = rms;
    previous_used = used;
    A.diagonal().array() += 1e-4 * A.trace() / 6.0 + 1e-12;
    const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(b);
    if (!x.allFinite()) {
      out.end = IcpEnd::kNotFinite;
      break;
    }
    Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
    const double angle = x.head<3>().norm();
    if (angle > 1e-12)
      step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, x.head<3>() / angle).toRotationMatrix();
    step.block<3, 1>(0, 3) = x.tail<3>();
    Td = step * Td;
    if (angle < 1e-5 && x.tail<3>().norm() < 1e-5) {  // 10 urad, 10 um
      out.end = IcpEnd::kConverged;
      break;
    }
  }
  T = Td.cast<float>();
  return out;
}

double elapsed_ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Lengths resolved against the target's size (RegistrationParams: 0 means
// "from the cloud").
struct Lengths {
  double voxel = 0, icp_voxel = 0, normal_r = 0, icp_normal_r = 0, feature_r = 0, max_corr = 0,
         icp_corr = 0, overlap_d = 0;
};

Lengths resolve(const RegistrationParams& p, double diag) {
  Lengths l;
  l.voxel = p.voxel_m > 0.0 ? p.voxel_m : diag / 60.0;
  l.icp_voxel = p.icp_voxel_m > 0.0 ? p.icp_voxel_m : l.voxel;
  l.normal_r = p.normal_radius_m > 0.0 ? p.normal_radius_m : 2.5 * l.voxel;
  l.icp_normal_r = p.normal_radius_m > 0.0 ? p.normal_radius_m : 2.5 * l.icp_voxel;
  l.feature_r = p.feature_radius_m > 0.0 ? p.feature_radius_m : 6.0 * l.voxel;
  l.max_corr = p.max_correspondence_m > 0.0 ? p.max_correspondence_m : 1.5 * l.voxel;
  l.icp_corr = p.icp_max_correspondence_m > 0.0 ? p.icp_max_correspondence_m : 3.0 * l.max_corr;
  l.overlap_d = p.overlap_threshold_m > 0.0 ? p.overlap_threshold_m : l.icp_voxel;
  return l;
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
  for (auto m :
       {RegistrationMethod::kIcp, RegistrationMethod::kGlobal, RegistrationMethod::kGlobalIcp}) {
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
  require_non_negative(e, "icp_voxel_m", icp_voxel_m);
  require_non_negative(e, "normal_radius_m", normal_radius_m);
  require_non_negative(e, "feature_radius_m", feature_radius_m);
  require_non_negative(e, "max_correspondence_m", max_correspondence_m);
  require_non_negative(e, "icp_max_correspondence_m", icp_max_correspondence_m);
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
  const NearestNeighbours tree(b.points);
  return static_cast<double>(nearest_matches(a.points, tree, T, threshold_m).matched) /
         static_cast<double>(a.points.size());
}

struct RegistrationTarget::Impl {
  RegistrationParams params;
  Lengths len;
  std::string unusable;  // why nothing aligns onto this target, if so
  Cloud::Ptr coarse;     // features and the global step
  Features::Ptr features;
  pcl::search::KdTree<PointT>::Ptr coarse_tree;
  Cloud::Ptr fine;  // ICP and the overlap
  std::unique_ptr<NearestNeighbours> fine_tree;
  bool has_normals = false;
};

RegistrationTarget::RegistrationTarget(const PointCloud& target, const RegistrationParams& params)
    : impl_(std::make_unique<Impl>()) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("registration", errors));
  // PCL prints its own warnings (too few correspondences, ...); the result says it instead.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  auto& m = *impl_;
  m.params = params;
  if (target.points.size() < 10) {
    m.unusable = "need at least 10 points in each cloud";
    return;
  }
  m.len = resolve(params, diagonal(target));
  const Cloud::Ptr all = to_pcl(target);
  m.coarse = with_normals(downsample(all, m.len.voxel), m.len.normal_r, target.has_normals());
  m.fine = m.len.icp_voxel == m.len.voxel ? m.coarse
                                          : with_normals(downsample(all, m.len.icp_voxel),
                                                         m.len.icp_normal_r, target.has_normals());
  if (m.coarse->size() < 10 || m.fine->size() < 10) {
    m.unusable = "fewer than 10 target points with normals after downsampling";
    return;
  }
  m.features = fpfh(m.coarse, m.len.feature_r);
  m.coarse_tree.reset(new pcl::search::KdTree<PointT>);
  m.coarse_tree->setInputCloud(m.coarse);
  m.fine_tree = std::make_unique<NearestNeighbours>(xyz(*m.fine));
}

RegistrationTarget::~RegistrationTarget() = default;
RegistrationTarget::RegistrationTarget(RegistrationTarget&&) noexcept = default;
RegistrationTarget& RegistrationTarget::operator=(RegistrationTarget&&) noexcept = default;
const RegistrationParams& RegistrationTarget::params() const { return impl_->params; }

RegistrationResult RegistrationTarget::align(const PointCloud& source, RegistrationMethod method,
                                             const geometry::Isometry3& initial) const {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& m = *impl_;
  RegistrationResult r;
  auto fail = [&](std::string why) {
    r.message = std::move(why);
    r.time_ms = elapsed_ms(t0);
    return r;
  };
  if (!m.unusable.empty()) return fail(m.unusable);
  if (source.points.size() < 10) return fail("need at least 10 points in each cloud");
  const auto& params = m.params;
  const Cloud::Ptr all = to_pcl(source);
  // The fine source needs no normals: point-to-plane uses the target's.
  const std::vector<Eigen::Vector3f> fine = xyz(*downsample(all, m.len.icp_voxel));
  r.source_points = fine.size();
  r.target_points = m.fine->size();
  if (fine.size() < 10) return fail("fewer than 10 source points after downsampling");

  Eigen::Matrix4f guess = initial.matrix().cast<float>();
  if (!guess.allFinite()) return fail("the initial guess is not finite");
  if (method != RegistrationMethod::kIcp) {
    const Cloud::Ptr src =
        with_normals(downsample(all, m.len.voxel), m.len.normal_r, source.has_normals());
    if (src->size() < 10)
      return fail("fewer than 10 source points with normals after downsampling");

    const auto fs = fpfh(src, m.len.feature_r);
    pcl::SampleConsensusPrerejective<PointT, PointT, pcl::FPFHSignature33> sac;
    sac.setInputSource(src);
    sac.setSourceFeatures(fs);
    sac.setInputTarget(m.coarse);
    sac.setSearchMethodTarget(m.coarse_tree, true);  // built once, with the target
    sac.setTargetFeatures(m.features);
    sac.setMaximumIterations(params.sac_iterations);
    sac.setNumberOfSamples(params.sac_samples);
    sac.setCorrespondenceRandomness(params.sac_correspondence_randomness);
    sac.setSimilarityThreshold(static_cast<float>(params.sac_similarity));
    sac.setMaxCorrespondenceDistance(m.len.max_corr);
    sac.setInlierFraction(static_cast<float>(params.sac_inlier_fraction));
    // PCL's sampler draws from std::rand: seed it so a run repeats exactly.
    std::srand(params.seed);
    Cloud aligned;
    sac.align(aligned);
    if (!sac.hasConverged())
      return fail("global registration found no consistent correspondence set");
    guess = sac.getFinalTransformation();
  }
  Eigen::Matrix4f T = guess;
  if (method != RegistrationMethod::kGlobal) {
    const auto icp =
        icp_point_to_plane(fine, *m.fine, *m.fine_tree, m.len.icp_corr, params.icp_iterations, T);
    r.icp_iterations = icp.iterations;
    switch (icp.end) {
      case IcpEnd::kConverged:
        break;
      case IcpEnd::kIterationLimit:
        return fail("ICP did not converge in " + std::to_string(icp.iterations) + " iterations");
      case IcpEnd::kTooFewCorrespondences:
        return fail(icp.iterations > 1 ? "ICP lost its correspondences after " +
                                             std::to_string(icp.iterations - 1) + " iterations"
                                       : "ICP found too few correspondences");
      case IcpEnd::kNotFinite:
        return fail("ICP's step was not finite (a degenerate fit)");
    }
  }

  // Debian's PCL keeps its assertions: a NaN reaching a k-d tree aborts.
  if (!T.allFinite()) return fail("registration diverged (non-finite transform)");
  r.converged = true;
  r.T_target_source.matrix() = T.cast<double>();
  // Overlap and fitness: each moved source point against its nearest target point.
  const Matches mt = nearest_matches(fine, *m.fine_tree, T, m.len.overlap_d);
  r.overlap = static_cast<double>(mt.matched) / static_cast<double>(fine.size());
  r.fitness = mt.matched ? mt.sum_d2 / static_cast<double>(mt.matched) : 0.0;
  r.time_ms = elapsed_ms(t0);
  return r;
}

RegistrationResult register_clouds(const PointCloud& source, const PointCloud& target,
                                   RegistrationMethod method, const RegistrationParams& params,
                                   const geometry::Isometry3& initial) {
  const auto t0 = std::chrono::steady_clock::now();
  auto r = RegistrationTarget(target, params).align(source, method, initial);
  r.time_ms = elapsed_ms(t0);
  return r;
}

}  // namespace we::perception
