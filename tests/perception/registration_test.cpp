// Registration on the real PCL bunny pair and on the collar template, and the
// readers' errors.
#include "robot/perception/registration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "robot/geometry/angles.hpp"
#include "robot/perception/ring_template.hpp"
#include "tests/test_paths.hpp"

namespace we::perception {
namespace {

double rotation_error_deg(const geometry::Mat3& a, const geometry::Mat3& b) {
  const Eigen::AngleAxisd d(a.transpose() * b);
  return geometry::rad_to_deg(std::abs(d.angle()));
}

TEST(Registration, GlobalThenIcpRecoversTheBunnyPairsGroundTruth) {
  const auto dir = test::data_dir() / "pointcloud" / "pcl";
  if (!std::filesystem::exists(dir / "bun0.pcd")) GTEST_SKIP() << "no " << dir << " (shared data)";
  const auto src = load_point_cloud(dir / "bun0.pcd");
  const auto tgt = load_point_cloud(dir / "bun4.pcd");
  ASSERT_TRUE(src.ok()) << src.error;
  ASSERT_TRUE(tgt.ok()) << tgt.error;
  EXPECT_EQ(src.cloud.points.size(), 397u);
  EXPECT_TRUE(src.cloud.has_normals());
  EXPECT_EQ(tgt.cloud.points.size(), 361u);
  // The folder README's ground truth (PCL's PPFRegistration test).
  Eigen::Matrix4d gt;
  gt << 0.825336, 0.0, -0.564642, 0.037267, 0.0, 1.0, 0.0, 0.0, 0.564642, 0.0, 0.825336, 0.038325,
      0, 0, 0, 1;
  RegistrationParams p;
  p.sac_iterations = 20000;
  const auto r = register_clouds(src.cloud, tgt.cloud, RegistrationMethod::kGlobalIcp, p);
  ASSERT_TRUE(r.converged) << r.message;
  const Eigen::Matrix4d T = r.T_target_source.matrix();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(T(i, j), gt(i, j), 0.1) << i << "," << j;
  }
  EXPECT_LT(rotation_error_deg(T.topLeftCorner<3, 3>(), gt.topLeftCorner<3, 3>()), 2.0);
  EXPECT_LT((T.block<3, 1>(0, 3) - gt.block<3, 1>(0, 3)).norm(), 0.005);
  EXPECT_GT(r.overlap, 0.5);
}

// The PCL office keypoint scans (1318 and 1123 points over about 20 m): the
// README's ground truth is from PCL's K-4PCS test, which allows 10 deg and
// 1 m. FPFH needs a scale where a room's corners differ: 0.3 m leaves (the
// default, diagonal / 60, pairs the room with itself turned by 180 deg).
TEST(Registration, GlobalThenIcpRecoversTheOfficeKeypointPairsGroundTruth) {
  const auto dir = test::data_dir() / "pointcloud" / "pcl";
  if (!std::filesystem::exists(dir / "office1_keypoints.pcd"))
    GTEST_SKIP() << "no " << dir << " (shared data)";
  const auto src = load_point_cloud(dir / "office1_keypoints.pcd");
  const auto tgt = load_point_cloud(dir / "office2_keypoints.pcd");
  ASSERT_TRUE(src.ok()) << src.error;
  ASSERT_TRUE(tgt.ok()) << tgt.error;
  EXPECT_EQ(src.cloud.points.size(), 1318u);
  EXPECT_EQ(tgt.cloud.points.size(), 1123u);
  Eigen::Matrix4d gt;
  gt << -0.6946, -0.7194, -0.0051, -3.6352, 0.7194, -0.6945, -0.0100, -2.3865, 0.0037, -0.0106,
      0.9999, 0.7778, 0, 0, 0, 1;
  RegistrationParams p;
  p.voxel_m = 0.3;
  const auto r = register_clouds(src.cloud, tgt.cloud, RegistrationMethod::kGlobalIcp, p);
  ASSERT_TRUE(r.converged) << r.message;
  const Eigen::Matrix4d T = r.T_target_source.matrix();
  const double rot = rotation_error_deg(T.topLeftCorner<3, 3>(), gt.topLeftCorner<3, 3>());
  const double trans = (T.block<3, 1>(0, 3) - gt.block<3, 1>(0, 3)).norm();
  std::printf("office: %.2f deg, %.3f m from the ground truth, %.0f ms\n", rot, trans, r.time_ms);
  EXPECT_LT(rot, 2.0);
  EXPECT_LT(trans, 0.1);
}

// The collar template moved by a known pose; the collar is symmetric about
// its axis, so what must come back is the axis direction and the centre.
TEST(Registration, TheCollarTemplateComesBackFromAKnownPose) {
  site::CollarGeometry g;
  const PointCloud model = ring_template(g, 4.0, 1);
  ASSERT_GT(model.points.size(), 500u);
  const geometry::Isometry3 T_true =
      geometry::make_isometry({0.04, -0.03, 0.02}, {geometry::deg_to_rad(8.0), 0.0, 1.0});
  const PointCloud observed = ring_template(g, 4.0, 2).transformed(T_true);  // other samples
  for (auto method : {RegistrationMethod::kGlobal, RegistrationMethod::kGlobalIcp}) {
    RegistrationParams p;
    p.voxel_m = 0.004;
    p.sac_iterations = 5000;
    const auto r = register_clouds(model, observed, method, p);
    ASSERT_TRUE(r.converged) << to_string(method) << ": " << r.message;
    const geometry::Vec3 axis = r.T_target_source.linear() * geometry::Vec3::UnitZ();
    const geometry::Vec3 axis_true = T_true.linear() * geometry::Vec3::UnitZ();
    const double axis_err =
        geometry::rad_to_deg(std::acos(std::clamp(axis.dot(axis_true), -1.0, 1.0)));
    const double pos_err = (r.T_target_source.translation() - T_true.translation()).norm();
    if (method == RegistrationMethod::kGlobalIcp) {
      EXPECT_LT(pos_err, 0.001) << "centre";
      EXPECT_LT(axis_err, 0.5) << "axis";
    } else {
      // The global step is a coarse start (samples of a thin wall on a 4 mm
      // grid); ICP makes it exact.
      EXPECT_LT(pos_err, 0.02);
      EXPECT_LT(axis_err, 25.0);
    }
    std::printf("%s: centre %.2f mm, axis %.2f deg, overlap %.2f, %.1f ms\n",
                std::string(to_string(method)).c_str(), pos_err * 1e3, axis_err, r.overlap,
                r.time_ms);
    EXPECT_GT(r.overlap, 0.5);
  }
}

// ICP reports convergence only when it converged: out of iterations (or
// out of correspondences) it is a failure with the reason, never a
// "converged" result holding the transform it started from.
TEST(Registration, IcpOutOfIterationsIsNotConverged) {
  site::CollarGeometry g;
  const PointCloud model = ring_template(g, 4.0, 1);
  const geometry::Isometry3 T_true =
      geometry::make_isometry({0.006, -0.004, 0.003}, {geometry::deg_to_rad(2.0), 0.0, 0.05});
  const PointCloud observed = ring_template(g, 4.0, 2).transformed(T_true);
  RegistrationParams p;
  p.voxel_m = 0.004;
  p.icp_iterations = 1;
  const auto once = register_clouds(model, observed, RegistrationMethod::kIcp, p);
  EXPECT_FALSE(once.converged);
  EXPECT_EQ(once.icp_iterations, 1);
  EXPECT_NE(once.message.find("did not converge in 1 iterations"), std::string::npos)
      << once.message;
  p.icp_iterations = 60;
  const auto full = register_clouds(model, observed, RegistrationMethod::kIcp, p);
  ASSERT_TRUE(full.converged) << full.message;
  EXPECT_GT(full.icp_iterations, 1);
  EXPECT_LT(full.icp_iterations, 60);
  EXPECT_LT((full.T_target_source.translation() - T_true.translation()).norm(), 0.001);
}

TEST(PointCloudFiles, BadInputGivesAClearErrorAndNoCloud) {
  test::TempDir dir;
  const auto missing = load_point_cloud(dir.path() / "none.pcd");
  EXPECT_NE(missing.error.find("no such file"), std::string::npos) << missing.error;
  const auto txt = dir.write("cloud.txt", "1 2 3\n");
  EXPECT_NE(load_point_cloud(txt).error.find("expected a .pcd or .ply"), std::string::npos);
  const auto bad = dir.write("bad.pcd", "# .PCD v0.7\nFIELDS x y z\nthis is not a header\n");
  const auto r = load_point_cloud(bad);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("bad.pcd"), std::string::npos) << r.error;
  EXPECT_TRUE(r.cloud.points.empty());
  // A header that promises no points (PCL would take the address of the
  // first of none, found by UBSan) and one that promises more than the data.
  const auto none = dir.write("none.pcd",
                              "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                              "COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                              "POINTS 0\nDATA ascii\n");
  const auto empty = load_point_cloud(none);
  EXPECT_FALSE(empty.ok());
  EXPECT_NE(empty.error.find("none.pcd"), std::string::npos) << empty.error;
  EXPECT_TRUE(empty.cloud.points.empty());
}

TEST(Registration, TooFewPointsIsAResultNotACrash) {
  PointCloud tiny;
  tiny.points = {{0, 0, 0}, {1, 0, 0}};
  const auto r = register_clouds(tiny, tiny, RegistrationMethod::kGlobalIcp, {});
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.message.empty());
}

}  // namespace
}  // namespace we::perception
