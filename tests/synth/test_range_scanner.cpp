// The virtual range scanner against the scene's analytic geometry.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/synth/range_scanner.hpp"

using namespace cloudforge;

TEST(RangeScanner, PointsLieOnTheirObjectsWithinTheNoise) {
  RangeScanOptions o;
  o.noise_sigma = 0.001;
  o.sensor_to_world = sample_scene_viewpoints(3)[1];
  const PointCloud c = scan_sample_scene(o);
  ASSERT_EQ(c.width, 320u);
  ASSERT_EQ(c.height, 240u);
  const Attribute* object = c.extra.find("object");
  ASSERT_NE(object, nullptr);
  std::size_t counts[6] = {};
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int id = static_cast<int>(object->get(i));
    ++counts[id];
    if (id == 0) {
      EXPECT_TRUE(std::isnan(c.points[i].x()));
      continue;
    }
    const Eigen::Vector3d p = c.points[i].cast<double>();
    // Noise is along the ray, so the distance to the surface is at most |noise| (6 sigma here).
    double off = 0;
    if (id == 1) off = std::abs(p.z());
    if (id == 2) off = std::abs(p.y() - 3.0);
    if (id == 4) off = std::abs((p - Eigen::Vector3d(0.9, 0.6, 0.55)).norm() - 0.55);
    if (id == 5) off = std::abs(Eigen::Vector2d(p.x() - 0.4, p.y() + 1.3).norm() - 0.3);
    EXPECT_LT(off, 0.006) << "object " << id << " pixel " << i;
    EXPECT_NEAR(c.normals[i].norm(), 1.0f, 1e-5f);
  }
  for (int id = 1; id <= 5; ++id) EXPECT_GT(counts[id], 200u) << "object " << id << " barely seen";
  EXPECT_TRUE(c.sensor_pose.translation().isApprox(o.sensor_to_world.translation().cast<float>()));
}

TEST(RangeScanner, SameSeedSameScanWhateverTheThreads) {
  RangeScanOptions o;
  o.width = 100;
  o.height = 80;
  set_thread_limit(1);
  const PointCloud a = scan_sample_scene(o);
  set_thread_limit(0);
  const PointCloud b = scan_sample_scene(o);
  EXPECT_TRUE(a.identical_to(b));
  o.seed = 2;
  EXPECT_FALSE(scan_sample_scene(o).identical_to(a));
}
