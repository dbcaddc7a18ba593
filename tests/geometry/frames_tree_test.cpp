#include "robot/geometry/frames_tree.hpp"

#include <gtest/gtest.h>

#include "robot/geometry/angles.hpp"
#include "robot/geometry/polygon.hpp"

namespace we::geometry {
namespace {

TEST(FramesTree, ComposesStaticAndDynamicEdges) {
  FramesTree tree;
  tree.set_static("base_link", "gps_main", make_isometry(Vec3(-0.3, 0.0, 0.65), {}));
  tree.set_dynamic("map", "odom", to_isometry(Pose2{10.0, 5.0, 0.0}));
  tree.set_dynamic("odom", "base_link", to_isometry(Pose2{1.0, 0.0, kPi / 2}));

  const auto T_map_gps = tree.lookup("map", "gps_main");
  ASSERT_TRUE(T_map_gps);
  // Base at (11, 5) facing north: the antenna 0.3 m behind is at (11, 4.7).
  EXPECT_NEAR(T_map_gps->translation().x(), 11.0, 1e-12);
  EXPECT_NEAR(T_map_gps->translation().y(), 4.7, 1e-12);
  EXPECT_NEAR(T_map_gps->translation().z(), 0.65, 1e-12);

  const auto T_gps_map = tree.lookup("gps_main", "map");
  ASSERT_TRUE(T_gps_map);
  EXPECT_TRUE((*T_gps_map * *T_map_gps).isApprox(Isometry3::Identity(), 1e-12));

  tree.set_dynamic("odom", "base_link", to_isometry(Pose2{2.0, 0.0, 0.0}));
  EXPECT_NEAR(tree.lookup("map", "gps_main")->translation().x(), 11.7, 1e-12);
}

TEST(FramesTree, UnknownOrDisconnectedFramesGiveNothing) {
  FramesTree tree;
  tree.set_static("base_link", "imu", Isometry3::Identity());
  tree.set_static("other_root", "thing", Isometry3::Identity());
  EXPECT_FALSE(tree.lookup("map", "imu"));
  EXPECT_FALSE(tree.lookup("imu", "thing"));
  EXPECT_TRUE(tree.lookup("imu", "imu"));
}

TEST(FramesTree, RejectsCyclesReparentingAndKindChanges) {
  FramesTree tree;
  tree.set_static("a", "b", Isometry3::Identity());
  tree.set_static("b", "c", Isometry3::Identity());
  EXPECT_THROW(tree.set_static("c", "a", Isometry3::Identity()), std::invalid_argument);
  EXPECT_THROW(tree.set_static("x", "b", Isometry3::Identity()), std::invalid_argument);
  EXPECT_THROW(tree.set_dynamic("a", "b", Isometry3::Identity()), std::invalid_argument);
  EXPECT_THROW(tree.set_static("a", "a", Isometry3::Identity()), std::invalid_argument);
}

TEST(Pose, RpyRoundTrip) {
  const Rpy rpy{0.1, -0.2, 2.5};
  const Rpy back = rpy_from_rotation(rotation_from_rpy(rpy));
  EXPECT_NEAR(back.roll, rpy.roll, 1e-12);
  EXPECT_NEAR(back.pitch, rpy.pitch, 1e-12);
  EXPECT_NEAR(back.yaw, rpy.yaw, 1e-12);
}

TEST(Polygon, ContainsAndArea) {
  const Polygon square{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_TRUE(contains(square, {1, 1}));
  EXPECT_FALSE(contains(square, {3, 1}));
  EXPECT_DOUBLE_EQ(signed_area(square), 4.0);
  const Polygon cw{{0, 0}, {0, 2}, {2, 2}, {2, 0}};
  EXPECT_DOUBLE_EQ(signed_area(cw), -4.0);
}

}  // namespace
}  // namespace we::geometry
