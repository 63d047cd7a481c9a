// Cloud summary against direct computation.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "cloudforge/stats/cloud_summary.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

TEST(CloudSummary, CountsBoundsCentroidAndSpacing) {
  PointCloud c = test::random_cloud(3000, 8, false);
  c.points[0] = Eigen::Vector3f::Constant(std::nanf(""));
  c.points[1] = {std::numeric_limits<float>::infinity(), 0, 0};
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
  for (std::size_t i = 2; i < c.size(); ++i) {
    const Eigen::Vector3d p = c.points[i].cast<double>();
    sum += p;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const CloudSummary s = summarize(c, {.spacing_samples = 100000});
  EXPECT_EQ(s.points, 3000u);
  EXPECT_EQ(s.finite, 2998u);
  EXPECT_EQ(s.nan, 1u);
  EXPECT_EQ(s.infinite, 1u);
  EXPECT_EQ(s.min, lo);
  EXPECT_EQ(s.max, hi);
  EXPECT_LT((s.centroid - sum / 2998.0).norm(), 1e-9);
  // With every point sampled the spacing is the exact mean nearest-neighbour distance.
  double nn = 0;
  for (std::size_t i = 2; i < c.size(); ++i) {
    float best = std::numeric_limits<float>::infinity();
    for (std::size_t j = 2; j < c.size(); ++j) {
      if (j != i) best = std::min(best, squared_distance(c.points[i], c.points[j]));
    }
    nn += std::sqrt(static_cast<double>(best));
  }
  EXPECT_EQ(s.spacing_samples, 2998u);
  EXPECT_NEAR(s.mean_spacing, nn / 2998.0, 1e-9);
}

TEST(CloudSummary, DeterministicAcrossThreadCounts) {
  const PointCloud c = test::random_cloud(300000, 9, false);
  set_thread_limit(1);
  const CloudSummary a = summarize(c);
  set_thread_limit(0);
  const CloudSummary b = summarize(c);
  EXPECT_EQ(a.centroid, b.centroid);
  EXPECT_EQ(a.mean_spacing, b.mean_spacing);
}
