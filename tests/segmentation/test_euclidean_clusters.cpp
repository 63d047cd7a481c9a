// Euclidean clusters against scenes with known clusters, a brute-force reference, PCL's drop rule
// for sizes, exact-tolerance contacts, thread-count independence and bad options.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/segmentation/euclidean_clusters.hpp"
#include "scenes.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

// Three balls 0.3 m apart (gaps far above the 0.02 tolerance), dense enough to be connected.
PointCloud three_blobs() {
  PointCloud cloud;
  test::add_ball(cloud, {0, 0, 0}, 0.03f, 600, 1);
  test::add_ball(cloud, {0.3f, 0, 0}, 0.03f, 900, 2);
  test::add_ball(cloud, {0, 0.3f, 0}, 0.03f, 300, 3);
  cloud.set_unorganized();
  return cloud;
}

TEST(EuclideanClusters, FindsSeparatedBlobsLargestFirst) {
  const PointCloud cloud = three_blobs();
  const Clusters c = estimate_euclidean_clusters(cloud, {.tolerance = 0.02});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.indices[0].size(), 900u);  // the second blob: points 600 .. 1499
  EXPECT_EQ(c.indices[0].front(), 600u);
  EXPECT_EQ(c.indices[1].size(), 600u);
  EXPECT_EQ(c.indices[1].front(), 0u);
  EXPECT_EQ(c.indices[2].size(), 300u);
  EXPECT_EQ(c.labels[0], 1);
  EXPECT_EQ(c.labels[700], 0);
  EXPECT_EQ(c.labels[1600], 2);
  EXPECT_EQ(c.dropped, 0u);
}

TEST(EuclideanClusters, PointsExactlyToleranceApartJoin) {
  PointCloud line;
  for (int i = 0; i < 8; ++i) line.points.emplace_back(0.25f * static_cast<float>(i), 0.f, 0.f);
  line.set_unorganized();
  EXPECT_EQ(estimate_euclidean_clusters(line, {.tolerance = 0.25}).size(), 1u);
  EXPECT_EQ(estimate_euclidean_clusters(line, {.tolerance = 0.2499}).size(), 8u);
}

TEST(EuclideanClusters, TooSmallAndTooLargeClustersAreDroppedNotSplit) {
  const PointCloud cloud = three_blobs();
  const Clusters c = estimate_euclidean_clusters(
      cloud, {.tolerance = 0.02, .min_cluster_size = 400, .max_cluster_size = 800});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c.indices[0].size(), 600u);
  EXPECT_EQ(c.dropped, 2u);
  EXPECT_EQ(c.labels[700], -1);   // in the 900-point blob, too large
  EXPECT_EQ(c.labels[1600], -1);  // in the 300-point blob, too small
  EXPECT_EQ(c.labels[5], 0);
}

TEST(EuclideanClusters, EqualsBruteForceComponents) {
  const std::vector<Eigen::Vector3f> points = test::uniform_points(1500, 7, 1.0f);
  PointCloud cloud;
  cloud.points = points;
  cloud.set_unorganized();
  const Clusters c = estimate_euclidean_clusters(cloud, {.tolerance = 0.09});
  const auto expected = test::reference_components(points, 0.09f);
  EXPECT_GT(expected.size(), 20u);  // the scene must have many components to be a test
  EXPECT_EQ(test::as_sets(c.indices), expected);
  for (std::size_t k = 1; k < c.size(); ++k) {
    const bool ordered = c.indices[k - 1].size() > c.indices[k].size() ||
                         (c.indices[k - 1].size() == c.indices[k].size() &&
                          c.indices[k - 1].front() < c.indices[k].front());
    EXPECT_TRUE(ordered) << "cluster " << k;
  }
  for (std::size_t k = 0; k < c.size(); ++k) {
    for (const std::size_t i : c.indices[k]) EXPECT_EQ(c.labels[i], static_cast<int>(k));
  }
}

TEST(EuclideanClusters, SameLabelsForOneThreadAndAll) {
  PointCloud cloud;
  cloud.points = test::uniform_points(40000, 11, 1.0f);
  cloud.set_unorganized();
  set_thread_limit(1);
  const Clusters one = estimate_euclidean_clusters(cloud, {.tolerance = 0.03});
  set_thread_limit(0);
  const Clusters all = estimate_euclidean_clusters(cloud, {.tolerance = 0.03});
  EXPECT_GT(one.size(), 10u);
  EXPECT_EQ(one.labels, all.labels);
  EXPECT_EQ(one.indices, all.indices);
}

TEST(EuclideanClusters, NonFinitePointsAreUnlabelled) {
  PointCloud cloud = three_blobs();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points[10] = Eigen::Vector3f(nan, 0, 0);
  cloud.points[20] = Eigen::Vector3f(0, std::numeric_limits<float>::infinity(), 0);
  const Clusters c = add_euclidean_clusters(cloud, {.tolerance = 0.02});
  EXPECT_EQ(c.labels[10], -1);
  EXPECT_EQ(c.labels[20], -1);
  EXPECT_EQ(c.indices[1].size(), 598u);
  const Attribute* field = cloud.extra.find("cluster_id");
  ASSERT_NE(field, nullptr);
  EXPECT_EQ(field->type, ScalarType::Int32);
  EXPECT_EQ(field->as<std::int32_t>()[700], 0);
  EXPECT_EQ(field->as<std::int32_t>()[10], -1);
}

TEST(EuclideanClusters, BadOptionsNameTheOption) {
  const PointCloud cloud = three_blobs();
  const auto option_of = [&](const EuclideanClusterOptions& o, const PointCloud& c) {
    try {
      estimate_euclidean_clusters(c, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("none");
  };
  EXPECT_EQ(option_of({.tolerance = 0}, cloud), "tolerance");
  EXPECT_EQ(option_of({.tolerance = std::nan("")}, cloud), "tolerance");
  EXPECT_EQ(option_of({.tolerance = -1}, cloud), "tolerance");
  EXPECT_EQ(option_of({.tolerance = 1e300}, cloud), "tolerance");
  EXPECT_EQ(option_of({.min_cluster_size = 0}, cloud), "min_cluster_size");
  EXPECT_EQ(option_of({.min_cluster_size = 10, .max_cluster_size = 9}, cloud), "max_cluster_size");
  EXPECT_EQ(option_of({}, PointCloud{}), "cloud");
}

}  // namespace
}  // namespace cloudforge
