// Clouds with many copies of a few points (merged scans, invalid depth pixels stored as 0,0,0):
// the searches index each position once, yet must give exactly the brute-force lists (distance,
// then index) for every query, and stay fast however many copies there are.
#include <gtest/gtest.h>

#include <cmath>

#include "cloudforge/search/all_points_knn.hpp"
#include "neighbor_reference.hpp"
#include "search/knn_kernel.hpp"

using namespace cloudforge;

namespace {

// `positions` points (on a grid, so that distances tie across positions too, or random) with
// `copies` copies each, interleaved with `spread` random points; includes +0 and -0 copies.
std::vector<Eigen::Vector3f> coincident_cloud(std::size_t positions, std::size_t copies,
                                              std::size_t spread, bool grid) {
  const auto centres = test::random_points(positions, 31, grid);
  const auto others = test::random_points(spread, 32, grid);
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0, o = 0; i < positions * copies; ++i) {
    pts.push_back(centres[i % positions]);
    if (o < spread && i % (positions * copies / spread + 1) == 0) pts.push_back(others[o++]);
  }
  for (std::size_t i = 0; i < copies; i += 2) {
    pts.emplace_back(0.0f, 0.0f, 0.0f);
    pts.emplace_back(-0.0f, 0.0f, -0.0f);
  }
  pts[1] = Eigen::Vector3f::Constant(std::nanf(""));
  return pts;
}

}  // namespace

TEST(CoincidentSearch, KdTreeMatchesBruteForce) {
  for (bool grid : {false, true}) {
    const auto pts = coincident_cloud(5, 3000, 1000, grid);
    const KdTree tree(pts);
    EXPECT_EQ(tree.size(), pts.size() - 1);
    auto queries = test::random_points(60, 33, grid);
    for (std::size_t i = 0; i < pts.size(); i += 331) queries.push_back(pts[i]);
    queries.emplace_back(-0.0f, 0.0f, 0.0f);
    for (const Neighborhood hood :
         {Neighborhood::knn(1), Neighborhood::knn(10), Neighborhood::knn(3500),
          Neighborhood::within(0.05f), Neighborhood::hybrid(8, 0.3f),
          Neighborhood::hybrid(4000, 0.5f), Neighborhood::hybrid(1, 1e-3f)}) {
      std::vector<Neighbor> got;
      for (const auto& q : queries) {
        if (!q.allFinite()) continue;
        tree.search(q, hood, got);
        ASSERT_EQ(got, test::brute_force(pts, q, hood))
            << "k=" << hood.k << " r=" << hood.radius << " grid=" << grid;
      }
    }
  }
}

TEST(CoincidentSearch, AllPointsKnnMatchesBruteForceWithEveryKernel) {
  for (const search::detail::KnnKernel kernel : search::detail::available_knn_kernels()) {
    SCOPED_TRACE(static_cast<int>(kernel));
    search::detail::force_knn_kernel(kernel);
    for (bool grid : {false, true}) {
      // k below, near and above the number of copies of one position.
      const auto small = coincident_cloud(5, 300, 200, grid);
      for (std::size_t k : {1, 10, 299, 301, 700}) test::expect_knn_all_is_brute_force(small, k, 7);
    }
  }
  search::detail::force_knn_kernel(std::nullopt);
  const auto pts = coincident_cloud(5, 3000, 1000, false);
  test::expect_knn_all_is_brute_force(pts, 16, 53);
}

// Copies of two points 1e-30 apart beside one at 1e30: 64 middle-of-box splits cannot separate
// them, so the count splits below must keep each point's copies together (and stay exact).
TEST(CoincidentSearch, DeepCountSplitsKeepCopiesTogether) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 3000; ++i) {
    pts.emplace_back(i % 2 == 0 ? 0.0f : 1e-30f, 0.0f, 0.0f);
    if (i % 100 == 0) pts.emplace_back(1e-30f * float(i % 7 + 2), 0.0f, 0.0f);
  }
  pts.emplace_back(1e30f, 0.0f, 0.0f);
  test::expect_knn_all_is_brute_force(pts, 12, 3);
}

// 200000 copies of one point: every search touches one position, not 200000 (a quadratic
// search would take hours here).
TEST(CoincidentSearch, ManyCopiesOfOnePointStayCheap) {
  std::vector<Eigen::Vector3f> pts(200000, Eigen::Vector3f(1, 2, 3));
  pts.emplace_back(1, 2, 4);
  const NeighborLists lists = knn_all(pts, 10);
  const KdTree tree(pts);
  const NeighborLists hybrid = tree.search_all(pts, Neighborhood::hybrid(10, 0.5f));
  for (std::size_t i = 0; i < pts.size(); i += 1013) {
    for (const NeighborLists* l : {&lists, &hybrid}) {
      const auto got = l->of(i);
      ASSERT_EQ(got.size(), 10u);
      for (std::uint32_t j = 0; j < 10; ++j) {
        EXPECT_EQ(got[j].index, j);
        EXPECT_EQ(got[j].squared_distance, 0.0f);
      }
    }
  }
  const auto last = lists.of(pts.size() - 1);
  EXPECT_EQ(last[0].index, 200000u);
  EXPECT_EQ(last[1].index, 0u);
  EXPECT_EQ(last[1].squared_distance, 1.0f);
  std::vector<Neighbor> within;
  tree.within_unsorted(pts[0], 0.5f, within);
  EXPECT_EQ(within.size(), 200000u);
}
