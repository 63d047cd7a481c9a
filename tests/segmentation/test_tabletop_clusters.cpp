// The tabletop scene milk_cartoon_all_small_clorox.pcd (CLOUDFORGE_DATA), the table removed by
// a fixed plane: Euclidean clusters equal PCL's and DBSCAN labels Open3D's (fixtures below), and
// the prism over the table's hull holds the objects.
#include <algorithm>
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "cloudforge/io/io.hpp"
#include "cloudforge/segmentation/dbscan.hpp"
#include "cloudforge/segmentation/euclidean_clusters.hpp"
#include "cloudforge/segmentation/polygonal_prism.hpp"
#include "support/test_support.hpp"

namespace cloudforge {
namespace {

// PCL 1.13 SACSegmentation (RANSAC plane, threshold 0.01, 1000 iterations, refined) on the
// file's finite points: `pcl_clusters plane FILE 0.01` (bench/peers/pcl_clusters.cpp).
const Eigen::Vector4d kTable(0.008397, -0.822465, -0.568754, 0.463100);
constexpr double kTableThreshold = 0.01;

struct Scene {
  PointCloud objects;                  // finite points off the table, in file order
  std::vector<Eigen::Vector3f> table;  // finite points on it
  PointCloud finite;
};

Scene load(const std::string& path) {
  const PointCloud file = read_point_cloud(path);
  Scene s;
  for (const auto& p : file.points) {
    if (!p.allFinite()) continue;
    s.finite.points.push_back(p);
    const double h = kTable[0] * p.x() + kTable[1] * p.y() + kTable[2] * p.z() + kTable[3];
    if (std::abs(h) > kTableThreshold) {
      s.objects.points.push_back(p);
    } else {
      s.table.push_back(p);
    }
  }
  s.objects.set_unorganized();
  s.finite.set_unorganized();
  return s;
}

TEST(TabletopClusters, EuclideanClustersEqualPcls) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/milk_cartoon_all_small_clorox.pcd");
  const Scene s = load(path);
  ASSERT_EQ(s.objects.size(), 46283u);  // `pcl_clusters table FILE OUT <kTable> 0.01`
  const Clusters c = estimate_euclidean_clusters(
      s.objects, {.tolerance = 0.02, .min_cluster_size = 100, .max_cluster_size = 25000});
  // `pcl_clusters euclidean OUT 1 0.02 100 25000 LIST`: sizes and smallest index per cluster.
  const std::vector<std::size_t> sizes{13468, 12449, 10496, 5608, 978, 974,
                                       755,   645,   150,   138,  116};
  const std::vector<std::size_t> first{7267, 9382, 18674, 0, 11591, 615, 642, 99, 609, 663, 341};
  ASSERT_EQ(c.size(), sizes.size());
  for (std::size_t k = 0; k < c.size(); ++k) {
    EXPECT_EQ(c.indices[k].size(), sizes[k]) << "cluster " << k;
    EXPECT_EQ(c.indices[k].front(), first[k]) << "cluster " << k;
  }
}

TEST(TabletopClusters, DbscanLabelsEqualOpen3ds) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/milk_cartoon_all_small_clorox.pcd");
  const Scene s = load(path);
  const Clusters c = estimate_dbscan(s.objects, {.eps = 0.02, .min_points = 10});
  // `open3d_clusters.py OUT 1 0.02 10 LABELS` (Open3D 0.16 cluster_dbscan): points per label
  // 0, 1, ... and the noise; our numbering is Open3D's, so sizes compare label by label.
  const std::vector<std::size_t> sizes{5396, 116,   639, 67,    109, 150,   974, 755, 138, 40,
                                       11,   19,    19,  18,    17,  14,    12,  11,  44,  11,
                                       15,   13468, 35,  12449, 978, 10496, 13,  14};
  ASSERT_EQ(c.size(), sizes.size());
  for (std::size_t k = 0; k < c.size(); ++k) EXPECT_EQ(c.indices[k].size(), sizes[k]) << k;
  EXPECT_EQ(std::count(c.labels.begin(), c.labels.end(), -1), 255);
}

TEST(TabletopClusters, ThePrismOverTheTableHoldsTheObjects) {
  CLOUDFORGE_REQUIRE_DATA(path, "clouds/milk_cartoon_all_small_clorox.pcd");
  const Scene s = load(path);
  const auto prism = estimate_polygonal_prism(s.finite, {.polygon = s.table,
                                                         .convex_hull = true,
                                                         .plane = kTable,
                                                         .height_min = kTableThreshold,
                                                         .height_max = 0.5});
  const Clusters c = estimate_euclidean_clusters(s.finite.select(prism.indices),
                                                 {.tolerance = 0.02, .min_cluster_size = 100});
  // The three objects standing on the table (the three largest clusters off it).
  ASSERT_GE(c.size(), 3u);
  EXPECT_EQ(c.indices[0].size(), 13468u);
  EXPECT_EQ(c.indices[1].size(), 12449u);
  EXPECT_EQ(c.indices[2].size(), 10496u);
}

}  // namespace
}  // namespace cloudforge
