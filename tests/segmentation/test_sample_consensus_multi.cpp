// Multi-model extraction on the three planes of a box corner with noise and 30% outliers.
#include <gtest/gtest.h>

#include <algorithm>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/segmentation/sample_consensus.hpp"
#include "segmentation/sac_scenes.hpp"

namespace cloudforge {
namespace {

// Faces x = 0, y = 0, z = 0 of the unit cube's corner, 3000 points each (noise 2 mm), then 3900
// outliers uniform in [-1, 1]^3 (30% of all).
PointCloud box_corner() {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> noise(0, 0.002);
  PointCloud c;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < 3000; ++i) {
      Eigen::Vector3d p(unit(rng), unit(rng), unit(rng));
      p[axis] = noise(rng);
      c.points.push_back(p.cast<float>());
    }
  }
  const PointCloud outliers = test::shape_scene(test::plane_surface({0, 0, 1}, 0), 0, 3900, 0, 18);
  c.points.insert(c.points.end(), outliers.points.begin(), outliers.points.end());
  return c;
}

TEST(SacMultiModel, FindsTheThreePlanesOfABoxCorner) {
  const PointCloud cloud = box_corner();
  const MultiModelResult r =
      extract_models(cloud, {.sac = {.distance_threshold = 0.01}, .min_inliers = 1000});
  ASSERT_EQ(r.models.size(), 3u);
  std::vector<int> axes;
  std::size_t total = 0;
  for (const SacResult& m : r.models) {
    const Eigen::Vector3d n(m.coefficients[0], m.coefficients[1], m.coefficients[2]);
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    axes.push_back(axis);
    EXPECT_GT(std::abs(n[axis]), std::cos(0.5 * M_PI / 180));  // within 0.5 degrees
    EXPECT_NEAR(m.coefficients[3], 0.0, 0.002);
    // Each face's own points, less those its earlier neighbours took along their shared edges.
    EXPECT_GT(m.inlier_count, 2900u);
    EXPECT_LT(m.inlier_count, 3200u);
    total += m.inlier_count;
  }
  std::sort(axes.begin(), axes.end());
  EXPECT_EQ(axes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(total + r.remaining.size(), cloud.points.size());
  // No point in two models.
  std::vector<std::size_t> all = r.remaining;
  for (const SacResult& m : r.models) all.insert(all.end(), m.inliers.begin(), m.inliers.end());
  std::sort(all.begin(), all.end());
  EXPECT_EQ(std::adjacent_find(all.begin(), all.end()), all.end());
}

TEST(SacMultiModel, MaxModelsStopsEarlyAndThreadsChangeNothing) {
  const PointCloud cloud = box_corner();
  set_thread_limit(1);
  const MultiModelResult one = extract_models(cloud, {.min_inliers = 1000, .max_models = 2});
  set_thread_limit(0);
  const MultiModelResult all = extract_models(cloud, {.min_inliers = 1000, .max_models = 2});
  ASSERT_EQ(one.models.size(), 2u);
  ASSERT_EQ(all.models.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(one.models[k].coefficients, all.models[k].coefficients);
    EXPECT_EQ(one.models[k].inliers, all.models[k].inliers);
  }
  EXPECT_EQ(one.remaining, all.remaining);
}

}  // namespace
}  // namespace cloudforge
