// kd-tree results must equal brute force exactly (same neighbours, same order, ties by index).
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "neighbor_reference.hpp"

using namespace cloudforge;

using test::brute_force;
using test::random_points;

TEST(KdTree, MatchesBruteForceForKnnRadiusAndHybrid) {
  for (bool grid : {false, true}) {
    auto pts = random_points(3000, 5, grid);
    pts[17] = Eigen::Vector3f::Constant(std::nanf(""));
    const KdTree tree(pts);
    EXPECT_EQ(tree.size(), 2999u);
    const auto queries = random_points(200, 6, grid);
    for (const Neighborhood hood :
         {Neighborhood::knn(1), Neighborhood::knn(10), Neighborhood::within(0.2f),
          Neighborhood::hybrid(8, 0.3f), Neighborhood::hybrid(1, 0.05f),
          Neighborhood::hybrid(2, 1e-3f)}) {
      std::vector<Neighbor> got;
      for (const auto& q : queries) {
        tree.search(q, hood, got);
        ASSERT_EQ(got, brute_force(pts, q, hood)) << "k=" << hood.k << " r=" << hood.radius;
      }
    }
  }
}

TEST(KdTree, UnsortedRadiusSearchHoldsTheSameNeighbours) {
  const auto pts = random_points(3000, 5, false);
  const KdTree tree(pts);
  std::vector<Neighbor> sorted, unsorted;
  for (const auto& q : random_points(100, 8, false)) {
    tree.search(q, Neighborhood::within(0.3f), sorted);
    tree.within_unsorted(q, 0.3f, unsorted);
    std::sort(unsorted.begin(), unsorted.end(), [](const Neighbor& a, const Neighbor& b) {
      return a.squared_distance < b.squared_distance ||
             (a.squared_distance == b.squared_distance && a.index < b.index);
    });
    ASSERT_EQ(unsorted, sorted);
  }
  EXPECT_THROW(tree.within_unsorted(pts[0], 0, unsorted), InvalidArgument);
}

TEST(KdTree, BatchSearchIsDeterministicAndMatchesSingleQueries) {
  const auto pts = random_points(20000, 9, false);
  const KdTree tree(pts);
  set_thread_limit(1);
  const NeighborLists one = tree.search_all(pts, Neighborhood::knn(10));
  set_thread_limit(0);
  const NeighborLists all = tree.search_all(pts, Neighborhood::knn(10));
  ASSERT_EQ(one.size(), pts.size());
  EXPECT_EQ(one.offsets, all.offsets);
  EXPECT_EQ(one.items, all.items);
  std::vector<Neighbor> single;
  tree.knn(pts[1234], 10, single);
  EXPECT_TRUE(std::equal(single.begin(), single.end(), all.of(1234).begin()));
  EXPECT_EQ(all.of(1234)[0].index, 1234u);  // a point is its own nearest neighbour
}

TEST(KdTree, EmptyTreeAndInvalidNeighborhood) {
  const std::vector<Eigen::Vector3f> none;
  const KdTree tree(none);
  std::vector<Neighbor> out;
  tree.knn(Eigen::Vector3f::Zero(), 5, out);
  EXPECT_TRUE(out.empty());
  EXPECT_THROW(tree.search(Eigen::Vector3f::Zero(), {}, out), InvalidArgument);
  EXPECT_THROW(tree.search(Eigen::Vector3f::Zero(), Neighborhood::within(-1.0f), out),
               InvalidArgument);
}
