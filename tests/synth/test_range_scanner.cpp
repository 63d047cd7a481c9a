// The virtual range scanner against the scene's analytic geometry.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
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

// Outliers are returns in front of the true surface, about the fraction asked for, on pixels
// chosen by (seed, pixel) alone.
TEST(RangeScanner, OutliersAreFalseReturnsInFrontOfTheSurface) {
  RangeScanOptions clean{.noise_sigma = 0};
  clean.sensor_to_world = sample_scene_viewpoints(3)[0];
  RangeScanOptions noisy = clean;
  noisy.outlier_fraction = 0.05;
  const PointCloud a = scan_sample_scene(clean), b = scan_sample_scene(noisy);
  const Eigen::Vector3f eye = clean.sensor_to_world.translation().cast<float>();
  std::size_t hits = 0, outliers = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!is_finite(a.points[i])) continue;
    ++hits;
    const float ra = (a.points[i] - eye).norm(), rb = (b.points[i] - eye).norm();
    if (std::abs(ra - rb) < 1e-5f) continue;
    ++outliers;
    EXPECT_LT(rb, ra);
    EXPECT_GE(rb, 0.3f * ra - 1e-4f);
  }
  EXPECT_NEAR(static_cast<double>(outliers) / static_cast<double>(hits), 0.05, 0.005);
  noisy.outlier_fraction = 1.5;
  EXPECT_THROW(scan_sample_scene(noisy), InvalidArgument);
}

// The levelled scanner frame: z up, x the heading, origin at the sensor; a scan moved into it
// and back by the returned pose is the world scan.
TEST(RangeScanner, ScannerFrameIsLevelAndRoundTrips) {
  RangeScanOptions o;
  o.sensor_to_world = sample_scene_viewpoints(4)[2];
  const PointCloud world = scan_sample_scene(o);
  PointCloud local = world;
  const Eigen::Isometry3d frame = to_scanner_frame(local);
  EXPECT_TRUE(frame.linear().col(2).isApprox(Eigen::Vector3d::UnitZ()));
  // x is the view's heading: perpendicular to the image's (horizontal) x axis, and ahead.
  EXPECT_NEAR(frame.linear().col(0).dot(o.sensor_to_world.linear().col(0)), 0.0, 1e-6);
  EXPECT_GT(frame.linear().col(0).dot(o.sensor_to_world.linear().col(2)), 0.5);
  EXPECT_LT((frame.translation() - o.sensor_to_world.translation()).norm(), 1e-5);
  EXPECT_LT(local.sensor_pose.translation().norm(), 1e-5f);
  for (std::size_t i = 0; i < world.size(); i += 97) {
    if (!is_finite(world.points[i])) continue;
    const Eigen::Vector3d back = frame * local.points[i].cast<double>();
    EXPECT_LT((back - world.points[i].cast<double>()).norm(), 1e-4);
  }
  // Looking straight down has no heading: world x is used.
  const Eigen::Isometry3d down = level_scanner_frame(look_at({0, 0, 5}, {0, 0, 0}));
  EXPECT_TRUE(down.linear().isApprox(Eigen::Matrix3d::Identity()));
}
