// DBSCAN against a literal brute-force transcription of Open3D's cluster_dbscan (labels equal,
// numbering included), on blobs with noise and on a cloud full of border points, plus
// determinism and bad options.
#include <cmath>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/segmentation/dbscan.hpp"
#include "scenes.hpp"
#include "support/shapes.hpp"

namespace cloudforge {
namespace {

// Three dense blobs and 200 points of uniform noise around them, shuffled by construction.
PointCloud blobs_and_noise() {
  PointCloud cloud;
  test::add_ball(cloud, {0, 0, 0}, 0.05f, 400, 1);
  test::add_ball(cloud, {0.4f, 0, 0}, 0.05f, 300, 2);
  test::add_ball(cloud, {0, 0.4f, 0.1f}, 0.08f, 500, 3);
  for (const Eigen::Vector3f& p : test::uniform_points(200, 4, 0.6f, 0.1f))
    cloud.points.push_back(p);
  cloud.set_unorganized();
  return cloud;
}

TEST(Dbscan, BlobsWithNoiseEqualTheReference) {
  const PointCloud cloud = blobs_and_noise();
  const Clusters c = estimate_dbscan(cloud, {.eps = 0.025, .min_points = 6});
  const auto expected = test::reference_dbscan(cloud.points, 0.025f, 6);
  EXPECT_EQ(c.labels, expected);
  EXPECT_GE(c.size(), 3u);
  // The noise is mostly noise; the blobs are mostly clustered.
  std::size_t noise = 0;
  for (std::size_t i = 1200; i < 1400; ++i) noise += c.labels[i] == -1;
  EXPECT_GT(noise, 150u);
  EXPECT_EQ(c.labels[0], 0);
  EXPECT_EQ(c.labels[400], c.labels[401]);
  for (std::size_t k = 0; k < c.size(); ++k) {
    for (const std::size_t i : c.indices[k]) EXPECT_EQ(c.labels[i], static_cast<int>(k));
  }
}

TEST(Dbscan, BorderPointsBetweenClustersMatchTheReference) {
  // Sparse uniform points near the density threshold: many border points touch two clusters.
  PointCloud cloud;
  cloud.points = test::uniform_points(3000, 9, 1.0f);
  cloud.set_unorganized();
  for (const std::size_t min_points : {1u, 2u, 3u, 4u, 6u}) {
    const Clusters c = estimate_dbscan(cloud, {.eps = 0.12, .min_points = min_points});
    EXPECT_EQ(c.labels, test::reference_dbscan(cloud.points, 0.12f, min_points))
        << "min_points " << min_points;
  }
}

TEST(Dbscan, MinPointsOneIsEuclideanClustering) {
  PointCloud cloud;
  cloud.points = test::uniform_points(1500, 7, 1.0f);
  cloud.set_unorganized();
  const Clusters c = estimate_dbscan(cloud, {.eps = 0.09, .min_points = 1});
  EXPECT_EQ(test::as_sets(c.indices), test::reference_components(cloud.points, 0.09f));
}

TEST(Dbscan, SameLabelsForOneThreadAndAll) {
  PointCloud cloud;
  cloud.points = test::uniform_points(60000, 5, 1.0f, 0, 97);  // with NaN points
  cloud.set_unorganized();
  set_thread_limit(1);
  const Clusters one = estimate_dbscan(cloud, {.eps = 0.04, .min_points = 4});
  set_thread_limit(0);
  const Clusters all = add_dbscan(cloud, {.eps = 0.04, .min_points = 4});
  EXPECT_GT(one.size(), 10u);
  EXPECT_EQ(one.labels, all.labels);
  EXPECT_EQ(one.labels[5], -1);  // a NaN point
  ASSERT_NE(cloud.extra.find("cluster_id"), nullptr);
}

TEST(Dbscan, BadOptionsNameTheOption) {
  const PointCloud cloud = blobs_and_noise();
  const auto option_of = [&](const DbscanOptions& o, const PointCloud& c) {
    try {
      estimate_dbscan(c, o);
    } catch (const InvalidArgument& e) {
      return e.option();
    }
    return std::string("none");
  };
  EXPECT_EQ(option_of({.eps = 0}, cloud), "eps");
  EXPECT_EQ(option_of({.eps = std::nan("")}, cloud), "eps");
  EXPECT_EQ(option_of({.eps = INFINITY}, cloud), "eps");
  EXPECT_EQ(option_of({.min_points = 0}, cloud), "min_points");
  EXPECT_EQ(option_of({}, PointCloud{}), "cloud");
}

}  // namespace
}  // namespace cloudforge
