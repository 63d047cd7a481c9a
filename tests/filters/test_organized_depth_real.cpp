// Organized depth filters on the real RGB-D frames (PCL's grabber sequence, fx = fy = 525,
// cx = 320, cy = 240 per its intrinsics.xml), whose VIEWPOINT rotation their coordinates ignore.
#include <gtest/gtest.h>

#include "cloudforge/filters/organized_depth.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

TEST(OrganizedDepthRealData, IntrinsicsEstimatedFromAKinectFrame) {
  CLOUDFORGE_REQUIRE_DATA(path, "rgbd/frame_20121214T142255.814212.pcd");
  const PointCloud frame = read_pcd(path);
  const PinholeIntrinsics k = estimate_pinhole_intrinsics(frame);
  EXPECT_NEAR(k.fx, 525.0, 0.5);
  EXPECT_NEAR(k.fy, 525.0, 0.5);
  EXPECT_NEAR(k.cx, 320.0, 0.5);
  EXPECT_NEAR(k.cy, 240.0, 0.5);
}

TEST(OrganizedDepthRealData, SmallHolesOfAKinectFrameAreFilledOnTheirRays) {
  CLOUDFORGE_REQUIRE_DATA(path, "rgbd/frame_20121214T142255.814212.pcd");
  const PointCloud frame = read_pcd(path);
  const FillDepthHolesResult r = fill_depth_holes(frame, {.max_hole_size = 50});
  EXPECT_GT(r.filled, 0u);
  EXPECT_EQ(count_finite(r.cloud), count_finite(frame) + r.filled);
  for (std::size_t i : r.fill_order) {
    const Eigen::Vector3f p = r.cloud.points[i];
    ASSERT_TRUE(p.allFinite());
    const double u = static_cast<double>(i % frame.width), v = static_cast<double>(i / frame.width);
    // On its pixel's ray: x/z and y/z as the pinhole model says, and in front of the camera.
    EXPECT_GT(p.z(), 0.0f);
    EXPECT_NEAR(p.x() / p.z(), (u - 320.0) / 525.0, 2e-3);
    EXPECT_NEAR(p.y() / p.z(), (v - 240.0) / 525.0, 2e-3);
  }
}
