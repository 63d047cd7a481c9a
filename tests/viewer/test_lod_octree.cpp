// The LOD tree puts every finite point in exactly one node, coarse nodes first.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/viewer/lod_octree.hpp"
#include "support/test_support.hpp"

namespace cloudforge::viewer {
namespace {

void expect_exact_cover(const PointCloud& cloud, const LodTree& tree) {
  std::vector<int> seen(cloud.size(), 0);
  for (const LodNode& n : tree.nodes) {
    for (std::uint32_t k = n.begin; k < n.end; ++k) seen[tree.indices[k]]++;
  }
  std::size_t finite = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int expected = is_finite(cloud.points[i]) ? 1 : 0;
    finite += static_cast<std::size_t>(expected);
    ASSERT_EQ(seen[i], expected) << "point " << i;
  }
  EXPECT_EQ(tree.point_count, finite);
}

TEST(LodOctree, EveryFinitePointInExactlyOneNode) {
  PointCloud cloud = test::random_cloud(200000, 11, false);
  for (std::size_t i = 0; i < cloud.size(); i += 97) {
    cloud.points[i].x() = std::numeric_limits<float>::quiet_NaN();
  }
  const LodTree tree =
      build_lod_tree(cloud.points, {.max_leaf_points = 5000, .grid_resolution = 16});
  ASSERT_GT(tree.nodes.size(), 8u);
  expect_exact_cover(cloud, tree);
}

TEST(LodOctree, NodesAreNestedCoarseToFine) {
  const PointCloud cloud = test::random_cloud(50000, 5, false);
  const LodTree tree =
      build_lod_tree(cloud.points, {.max_leaf_points = 2000, .grid_resolution = 8});
  EXPECT_LE(tree.nodes[0].point_count(), 8u * 8 * 8);  // one point per root grid cell
  for (std::size_t id = 1; id < tree.nodes.size(); ++id) {
    const LodNode& n = tree.nodes[id];
    ASSERT_NE(n.parent, LodNode::kNone);
    const LodNode& p = tree.nodes[n.parent];
    EXPECT_EQ(n.depth, p.depth + 1);
    EXPECT_NEAR(n.size * 2, p.size, 1e-9 * p.size);
    EXPECT_GT(n.point_count() + n.children.size(), 0u);  // no empty leaves
    for (std::uint32_t k = n.begin; k < n.end; ++k) {
      const Eigen::Vector3d q = cloud.points[tree.indices[k]].cast<double>();
      ASSERT_TRUE(((q - n.min).array() >= -1e-6).all() &&
                  ((q - n.min).array() <= n.size + 1e-6).all());
    }
  }
  expect_exact_cover(cloud, tree);
}

// Nodes of a level run in parallel and the root's cells in chunks: the tree must not depend on
// how many threads did it.
TEST(LodOctree, SameTreeWhateverTheThreadCount) {
  PointCloud cloud = test::random_cloud(600000, 3, false);  // root above the chunked size
  for (std::size_t i = 0; i < 5000; ++i) cloud.points[i] = cloud.points[i + 7];  // duplicates
  const LodOptions options{.max_leaf_points = 3000, .grid_resolution = 12};
  set_thread_limit(1);
  const LodTree one = build_lod_tree(cloud.points, options);
  set_thread_limit(4);
  const LodTree several = build_lod_tree(cloud.points, options);
  set_thread_limit(0);
  ASSERT_GT(one.nodes.size(), 50u);
  EXPECT_EQ(one.indices, several.indices);
  ASSERT_EQ(one.nodes.size(), several.nodes.size());
  for (std::size_t i = 0; i < one.nodes.size(); ++i) {
    const LodNode &a = one.nodes[i], &b = several.nodes[i];
    ASSERT_EQ(a.min, b.min) << i;
    ASSERT_EQ(a.size, b.size) << i;
    ASSERT_EQ(a.parent, b.parent) << i;
    ASSERT_EQ(a.children, b.children) << i;
    ASSERT_EQ(a.begin, b.begin) << i;
    ASSERT_EQ(a.end, b.end) << i;
  }
  expect_exact_cover(cloud, one);
}

TEST(LodOctree, SmallCloudIsOneLeafAndDuplicatesTerminate) {
  PointCloud cloud = test::random_cloud(100, 2, false);
  EXPECT_EQ(build_lod_tree(cloud.points).nodes.size(), 1u);
  cloud.points.assign(10000, Eigen::Vector3f(1, 2, 3));  // all at one spot: depth cap, no loop
  const LodTree tree = build_lod_tree(cloud.points, {.max_leaf_points = 10});
  expect_exact_cover(cloud, tree);
}

TEST(LodOctree, BadOptionsAreRefused) {
  const PointCloud cloud = test::random_cloud(10, 2, false);
  EXPECT_THROW(build_lod_tree(cloud.points, {.max_leaf_points = 0}), InvalidArgument);
  EXPECT_THROW(build_lod_tree(cloud.points, {.grid_resolution = 1}), InvalidArgument);
}

}  // namespace
}  // namespace cloudforge::viewer
