// Octree structure invariants (every finite point in exactly one leaf, inside its cube; children
// partition their parent) and radius search against brute force.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/octree.hpp"

using namespace cloudforge;

namespace {

// Clustered points (dense blobs plus a uniform background) with a few NaNs.
std::vector<Eigen::Vector3f> clustered_points(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  std::normal_distribution<float> g(0.0f, 0.05f);
  std::vector<Eigen::Vector3f> pts(n);
  const Eigen::Vector3f centres[3] = {{1, 1, 1}, {-2, 0.5f, 3}, {4, -4, -1}};
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 4 == 0) {
      pts[i] = {u(rng), u(rng), u(rng)};
    } else {
      pts[i] = centres[i % 3] + Eigen::Vector3f(g(rng), g(rng), g(rng));
    }
    if (i % 101 == 7) pts[i].z() = std::nanf("");
  }
  return pts;
}

void expect_valid(const Octree& tree, const std::vector<Eigen::Vector3f>& pts,
                  const OctreeOptions& options) {
  const auto& nodes = tree.nodes();
  ASSERT_FALSE(nodes.empty());
  // Every finite point exactly once in point_indices().
  std::vector<int> seen(pts.size(), 0);
  for (const std::uint32_t i : tree.point_indices()) ++seen[i];
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(seen[i], pts[i].allFinite() ? 1 : 0) << i;
  // Leaves tile point_indices() in order.
  const auto leaves = tree.leaves();
  std::uint32_t next = 0;
  for (const std::uint32_t id : leaves) {
    const OctreeNode& leaf = tree.node(id);
    ASSERT_TRUE(leaf.is_leaf());
    ASSERT_EQ(leaf.begin, next);
    next = leaf.end;
    // A leaf is only over-full when it may not split.
    if (leaf.point_count() > options.max_points_per_leaf) {
      EXPECT_TRUE(leaf.size <= options.min_cell_size || leaf.depth == options.max_depth)
          << "leaf " << id << " holds " << leaf.point_count();
    }
  }
  EXPECT_EQ(next, tree.point_indices().size());
  const double slack = nodes[0].size * 1e-6;
  for (std::size_t id = 0; id < nodes.size(); ++id) {
    const OctreeNode& n = nodes[id];
    for (const std::uint32_t i : tree.points_of(n)) {
      for (int a = 0; a < 3; ++a) {
        ASSERT_GE(pts[i][a], n.min[a] - slack);
        ASSERT_LE(pts[i][a], n.min[a] + n.size + slack);
      }
    }
    if (n.is_leaf()) continue;
    // Children partition the parent's range, in octant order, each in its octant's cube.
    std::uint32_t at = n.begin;
    for (std::uint32_t o = 0; o < 8; ++o) {
      const std::uint32_t c = n.children[o];
      if (c == OctreeNode::kNone) continue;
      const OctreeNode& child = nodes[c];
      EXPECT_EQ(child.parent, id);
      EXPECT_EQ(child.depth, n.depth + 1);
      EXPECT_EQ(child.begin, at);
      EXPECT_GT(child.end, child.begin);
      at = child.end;
      EXPECT_DOUBLE_EQ(child.size, n.size / 2);
      EXPECT_DOUBLE_EQ(child.min.x(), n.min.x() + ((o & 1) ? n.size / 2 : 0));
      EXPECT_DOUBLE_EQ(child.min.y(), n.min.y() + ((o & 2) ? n.size / 2 : 0));
      EXPECT_DOUBLE_EQ(child.min.z(), n.min.z() + ((o & 4) ? n.size / 2 : 0));
      EXPECT_GT(c, id);  // level by level
    }
    EXPECT_EQ(at, n.end);
  }
}

}  // namespace

TEST(Octree, LeavesCoverEveryFinitePointExactlyOnce) {
  const auto pts = clustered_points(40000, 1);
  for (const OctreeOptions options :
       {OctreeOptions{}, OctreeOptions{.max_points_per_leaf = 1},
        OctreeOptions{.max_points_per_leaf = 100, .min_cell_size = 0.5f},
        OctreeOptions{.max_points_per_leaf = 4, .max_depth = 5}}) {
    const Octree tree(pts, options);
    expect_valid(tree, pts, options);
    EXPECT_LE(tree.depth(), options.max_depth);
  }
}

TEST(Octree, DepthQueriesAndLevelOfDetailCut) {
  const auto pts = clustered_points(20000, 2);
  const Octree tree(pts, {.max_points_per_leaf = 16});
  ASSERT_GE(tree.depth(), 4u);
  std::size_t total = 0;
  for (std::size_t d = 0; d <= tree.depth(); ++d) {
    const auto level = tree.nodes_at_depth(d);
    total += level.size();
    for (const std::uint32_t id : level) EXPECT_EQ(tree.node(id).depth, d);
    // Morton order: ranges ascend.
    for (std::size_t k = 1; k < level.size(); ++k) {
      EXPECT_LE(tree.node(level[k - 1]).end, tree.node(level[k]).begin);
    }
    // The cut covers every point once.
    std::uint32_t next = 0;
    for (const std::uint32_t id : tree.cut_at_depth(d)) {
      const OctreeNode& n = tree.node(id);
      EXPECT_TRUE(n.depth == d || (n.is_leaf() && n.depth < d));
      ASSERT_EQ(n.begin, next);
      next = n.end;
    }
    EXPECT_EQ(next, tree.point_indices().size());
  }
  EXPECT_EQ(total, tree.nodes().size());
  EXPECT_EQ(tree.nodes_at_depth(0), std::vector<std::uint32_t>{0});
}

TEST(Octree, RadiusSearchMatchesBruteForce) {
  const auto pts = clustered_points(30000, 3);
  const Octree tree(pts, {.max_points_per_leaf = 8});
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-6.0f, 6.0f);
  std::vector<Neighbor> got;
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3f query =
        q % 2 ? pts[static_cast<std::size_t>(q) * 37] : Eigen::Vector3f(u(rng), u(rng), u(rng));
    if (!query.allFinite()) continue;
    for (const float r : {0.01f, 0.1f, 1.5f}) {
      std::vector<Neighbor> want;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        if (!pts[i].allFinite()) continue;
        const float d = squared_distance(pts[i], query);
        if (d <= r * r) want.push_back({static_cast<std::uint32_t>(i), d});
      }
      std::sort(want.begin(), want.end(), [](const Neighbor& a, const Neighbor& b) {
        return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                        : a.index < b.index;
      });
      tree.radius_search(query, r, got);
      ASSERT_EQ(got, want) << "query " << q << " radius " << r;
    }
  }
  EXPECT_THROW(tree.radius_search({0, 0, 0}, -1.0f, got), InvalidArgument);
}

TEST(Octree, DuplicatesEmptyAndSinglePoint) {
  const std::vector<Eigen::Vector3f> same(500, Eigen::Vector3f(1, 2, 3));
  const Octree dup(same, {.max_points_per_leaf = 4});
  ASSERT_EQ(dup.nodes().size(), 1u);  // a zero-size cube never splits
  EXPECT_EQ(dup.node(0).point_count(), 500u);
  // Two duplicated clusters: splitting stops at max_depth.
  std::vector<Eigen::Vector3f> two(same);
  two.insert(two.end(), 500, Eigen::Vector3f(1, 2, 4));
  const Octree deep(two, {.max_points_per_leaf = 4, .max_depth = 6});
  EXPECT_EQ(deep.depth(), 6u);
  EXPECT_EQ(deep.leaves().size(), 2u);
  const std::vector<Eigen::Vector3f> none;
  EXPECT_TRUE(Octree(none).nodes().empty());
  EXPECT_TRUE(Octree(none).leaves().empty());
  const std::vector<Eigen::Vector3f> one{{0.5f, 0.5f, 0.5f}};
  const Octree single(one);
  ASSERT_EQ(single.nodes().size(), 1u);
  std::vector<Neighbor> got;
  single.radius_search({0.5f, 0.5f, 0.6f}, 0.2f, got);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].index, 0u);
}

TEST(Octree, CustomSplitTestAndBadOptions) {
  const auto pts = clustered_points(5000, 5);
  const Octree never(pts, {},
                     [](const OctreeNode&, std::span<const std::uint32_t>) { return false; });
  EXPECT_EQ(never.nodes().size(), 1u);
  // Split only cells above 1 m: every leaf ends between 0.5 and 1 m (or holds one point).
  const Octree sized(pts, {}, [](const OctreeNode& n, std::span<const std::uint32_t> ids) {
    EXPECT_EQ(ids.size(), n.point_count());
    return n.size > 1.0;
  });
  for (const std::uint32_t id : sized.leaves()) {
    const OctreeNode& leaf = sized.node(id);
    EXPECT_TRUE(leaf.size <= 1.0 || leaf.point_count() == 1);
  }
  EXPECT_THROW((Octree(pts, {.max_depth = 22})), InvalidArgument);
  EXPECT_THROW((Octree(pts, {.min_cell_size = -1.0f})), InvalidArgument);
}

TEST(Octree, SameTreeForAnyThreadCount) {
  const auto pts = clustered_points(200000, 6);
  set_thread_limit(1);
  const Octree one(pts, {.max_points_per_leaf = 10});
  set_thread_limit(0);
  const Octree all(pts, {.max_points_per_leaf = 10});
  ASSERT_EQ(one.nodes().size(), all.nodes().size());
  EXPECT_TRUE(std::equal(one.point_indices().begin(), one.point_indices().end(),
                         all.point_indices().begin()));
  for (std::size_t i = 0; i < one.nodes().size(); ++i) {
    ASSERT_EQ(one.node(i).begin, all.node(i).begin);
    ASSERT_EQ(one.node(i).children, all.node(i).children);
  }
}
