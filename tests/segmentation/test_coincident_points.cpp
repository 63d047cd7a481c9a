// Coincident points count with their multiplicity (one search entry each, so 10^5 copies of one
// point stay linear): cluster sizes, DBSCAN's core test and labels are those of the points.
#include <gtest/gtest.h>

#include "cloudforge/segmentation/dbscan.hpp"
#include "cloudforge/segmentation/euclidean_clusters.hpp"

namespace cloudforge {
namespace {

// `copies` of each position, interleaved, so duplicates are far apart in the input order.
PointCloud copies_of(const std::vector<std::pair<Eigen::Vector3f, std::size_t>>& spots) {
  PointCloud c;
  std::vector<std::size_t> left;
  for (const auto& s : spots) left.push_back(s.second);
  for (bool more = true; more;) {
    more = false;
    for (std::size_t s = 0; s < spots.size(); ++s) {
      if (left[s] == 0) continue;
      c.points.push_back(spots[s].first);
      more = --left[s] > 0 || more;
    }
  }
  c.set_unorganized();
  return c;
}

TEST(CoincidentPoints, EuclideanClustersCountEveryCopy) {
  const PointCloud c =
      copies_of({{{0, 0, 0}, 100000}, {{5, 0, 0}, 60000}, {{5.005f, 0, 0}, 1}, {{9, 9, 9}, 40}});
  const Clusters r = estimate_euclidean_clusters(
      c, {.tolerance = 0.01, .min_cluster_size = 50, .max_cluster_size = 100000});
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.indices[0].size(), 100000u);
  EXPECT_EQ(r.indices[1].size(), 60001u);  // the copies and their neighbour
  EXPECT_EQ(r.dropped, 1u);                // the 40 copies: below min_cluster_size
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f& p = c.points[i];
    EXPECT_EQ(r.labels[i], p.x() == 0 ? 0 : p.x() > 8 ? -1 : 1) << i;
  }
  // The size limit counts copies too: 100000 + 1 is over it.
  PointCloud more = c;
  more.points.emplace_back(0.001f, 0, 0);
  more.set_unorganized();
  const Clusters limited = estimate_euclidean_clusters(
      more, {.tolerance = 0.01, .min_cluster_size = 50, .max_cluster_size = 100000});
  EXPECT_EQ(limited.size(), 1u);
  EXPECT_EQ(limited.dropped, 2u);
}

TEST(CoincidentPoints, DbscanCoreTestCountsCopiesItselfIncluded) {
  // 9 copies + 1 neighbour: 10 within eps, core at min_points 10; 9 copies alone are not.
  const PointCloud c = copies_of({{{0, 0, 0}, 9}, {{0.005f, 0, 0}, 1}, {{3, 0, 0}, 9}});
  const Clusters r = estimate_dbscan(c, {.eps = 0.01, .min_points = 10});
  ASSERT_EQ(r.size(), 1u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(r.labels[i], c.points[i].x() > 1 ? -1 : 0) << i;
  }
  const Clusters big =
      estimate_dbscan(copies_of({{{1, 2, 3}, 200000}}), {.eps = 0.01, .min_points = 10});
  ASSERT_EQ(big.size(), 1u);
  EXPECT_EQ(big.indices[0].size(), 200000u);
}

}  // namespace
}  // namespace cloudforge
