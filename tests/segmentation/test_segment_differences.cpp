// Segment differences against brute force, the strict distance test and bad input.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/neighborhood.hpp"
#include "cloudforge/segmentation/segment_differences.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

PointCloud cloud_of(std::vector<Eigen::Vector3f> points) {
  PointCloud c;
  c.points = std::move(points);
  c.set_unorganized();
  return c;
}

TEST(SegmentDifferences, EqualsBruteForce) {
  const PointCloud a = cloud_of(test::uniform_points(3000, 1, 1.0f, 0, 50));  // with NaN points
  const PointCloud b = cloud_of(test::uniform_points(2000, 2, 1.0f));
  const double d = 0.1;
  std::vector<std::size_t> expected;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a.points[i].allFinite()) continue;
    float best = INFINITY;
    for (const auto& q : b.points) best = std::min(best, squared_distance(a.points[i], q));
    if (best > static_cast<float>(d * d)) expected.push_back(i);
  }
  EXPECT_GT(expected.size(), 100u);
  EXPECT_LT(expected.size(), 2900u);
  EXPECT_EQ(estimate_segment_differences(a, b, {.distance = d}).indices, expected);
}

TEST(SegmentDifferences, APointExactlyAtTheDistanceIsExplained) {
  const PointCloud a = cloud_of({{0, 0, 0}, {0.5f, 0, 0}, {2, 0, 0}});
  const PointCloud b = cloud_of({{0.25f, 0, 0}});
  const auto r = estimate_segment_differences(a, b, {.distance = 0.25});
  EXPECT_EQ(r.indices, (std::vector<std::size_t>{2}));
}

TEST(SegmentDifferences, BadInputNamesTheOption) {
  const PointCloud a = cloud_of({{0, 0, 0}});
  const PointCloud nan_only = cloud_of({{NAN, 0, 0}});
  const auto option_of = [&](const PointCloud& x, const PointCloud& y, double d) {
    try {
      estimate_segment_differences(x, y, {.distance = d});
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("none");
  };
  EXPECT_EQ(option_of(a, a, 0), "distance");
  EXPECT_EQ(option_of(a, a, std::nan("")), "distance");
  EXPECT_EQ(option_of(PointCloud{}, a, 0.1), "a");
  EXPECT_EQ(option_of(a, nan_only, 0.1), "b");
}

}  // namespace
}  // namespace cloudforge
