// Organized planes' offset limit scaled by depth^2 (PCL's PlaneCoefficientComparator as
// OrganizedMultiPlaneSegmentation sets it): a depth step between two parallel half planes splits
// them near the sensor and not far from it, the other way round with the fixed limit.
#include <gtest/gtest.h>

#include <cmath>

#include "cloudforge/segmentation/organized_planes.hpp"

namespace cloudforge {
namespace {

constexpr int kW = 40, kH = 30;

// A fronto-parallel plane at `depth` (sensor frame) whose right half is `step` deeper, normals
// given (toward the sensor), the whole scene moved by `pose` (the cloud's sensor pose).
PointCloud step_scene(float depth, float step,
                      const Eigen::Isometry3f& pose = Eigen::Isometry3f::Identity()) {
  PointCloud c;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3f p((static_cast<float>(u) - kW / 2 + 0.5f) * 0.01f * depth,
                              (static_cast<float>(v) - kH / 2 + 0.5f) * 0.01f * depth,
                              depth + (u >= kW / 2 ? step : 0.f));
      c.points.push_back(pose * p);
      c.normals.push_back(pose.linear() * Eigen::Vector3f(0, 0, -1));
    }
  }
  c.width = kW;
  c.height = kH;
  c.sensor_pose = pose;
  return c;
}

OrganizedPlanesResult planes_of(const PointCloud& cloud, bool scaled) {
  return segment_organized_planes(cloud, {.min_inliers = 100,
                                          .distance_threshold = 0.02,
                                          .depth_scaled_distance = scaled,
                                          .max_curvature = 0.1});
}

TEST(OrganizedPlanesDepth, ANearStepSplitsUnderTheScaledLimit) {
  // 0.015 m step at 0.5 m: the scaled limit is 0.02 * 0.515^2 = 0.0053 m, the fixed one 0.02 m.
  const PointCloud cloud = step_scene(0.5f, 0.015f);
  const OrganizedPlanesResult r = planes_of(cloud, true);
  ASSERT_EQ(r.planes.size(), 2u);
  for (const OrganizedPlane& p : r.planes) EXPECT_EQ(p.inliers.size(), kW * kH / 2u);
  // Each half is one plane: the left column and the right column differ.
  EXPECT_NE(r.labels[0], r.labels[kW - 1]);
  EXPECT_EQ(r.labels[0], r.labels[(kH - 1) * kW + kW / 2 - 1]);
  const OrganizedPlanesResult fixed = planes_of(cloud, false);
  ASSERT_EQ(fixed.planes.size(), 1u);
  EXPECT_EQ(fixed.planes[0].inliers.size(), std::size_t{kW * kH});
}

TEST(OrganizedPlanesDepth, AFarStepJoinsUnderTheScaledLimit) {
  // 0.05 m step at 2 m: the scaled limit is 0.02 * 2.05^2 = 0.084 m, the fixed one 0.02 m.
  const PointCloud cloud = step_scene(2.f, 0.05f);
  const OrganizedPlanesResult r = planes_of(cloud, true);
  ASSERT_EQ(r.planes.size(), 1u);
  EXPECT_EQ(r.planes[0].inliers.size(), std::size_t{kW * kH});
  EXPECT_EQ(planes_of(cloud, false).planes.size(), 2u);
}

TEST(OrganizedPlanesDepth, DepthIsTheSensorFramesZ) {
  // Turned so that the cloud frame's z is 0.2 .. 0.8 m (PCL's depth, which would split the far
  // step) while the sensor frame's depth stays 2 m: still one plane.
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.rotate(Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitX()));
  pose.pretranslate(Eigen::Vector3f(0.3f, -1.f, 0.5f));
  const OrganizedPlanesResult r = planes_of(step_scene(2.f, 0.05f, pose), true);
  ASSERT_EQ(r.planes.size(), 1u);
  EXPECT_EQ(r.planes[0].inliers.size(), std::size_t{kW * kH});
}

}  // namespace
}  // namespace cloudforge
