// The all-points kNN must give, for every point, exactly what brute force gives (same neighbours,
// same order, ties by index), whatever the thread count.
#include <gtest/gtest.h>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/all_points_knn.hpp"
#include "neighbor_reference.hpp"
#include "search/knn_kernel.hpp"

using namespace cloudforge;

TEST(AllPointsKnn, MatchesBruteForceOnRandomAndTiedClouds) {
  for (bool grid : {false, true}) {
    auto pts = test::random_points(3000, 11, grid);
    pts[5] = Eigen::Vector3f::Constant(std::nanf(""));
    pts[6] = pts[7];  // an exact duplicate: the lower index comes first for both
    for (std::size_t k : {1, 2, 10, 31}) test::expect_knn_all_is_brute_force(pts, k);
  }
}

TEST(AllPointsKnn, SmallCloudsAndKAboveSize) {
  for (std::size_t n : {0, 1, 2, 7, 8, 17, 40}) {
    const auto pts = test::random_points(n, 3, false);
    test::expect_knn_all_is_brute_force(pts, 5);
    test::expect_knn_all_is_brute_force(pts, 50);  // every point gets all n points
  }
}

TEST(AllPointsKnn, AllPointsEqualAndClusteredExtremes) {
  std::vector<Eigen::Vector3f> same(100, Eigen::Vector3f(1, 2, 3));
  test::expect_knn_all_is_brute_force(same, 12);
  // Far-apart clusters: bounds must not overflow or lose points at large coordinates.
  auto pts = test::random_points(600, 4, false);
  for (std::size_t i = 0; i < pts.size(); i += 3) pts[i] += Eigen::Vector3f(1e6f, -1e6f, 0);
  test::expect_knn_all_is_brute_force(pts, 9);
}

TEST(AllPointsKnn, SameResultsAsKdTreeAndAnyThreadCount) {
  const auto pts = test::random_points(70000, 21, false);
  set_thread_limit(1);
  const NeighborLists one = knn_all(pts, 10);
  set_thread_limit(0);
  const NeighborLists all = knn_all(pts, 10);
  EXPECT_EQ(one.offsets, all.offsets);
  EXPECT_EQ(one.items, all.items);
  const KdTree tree(pts);
  std::vector<Neighbor> single;
  for (std::size_t i = 0; i < pts.size(); i += 997) {
    tree.knn(pts[i], 10, single);
    ASSERT_TRUE(std::equal(single.begin(), single.end(), all.of(i).begin(), all.of(i).end()));
  }
}

// Every compiled variant of the kernel this CPU runs gives the same lists as brute force.
TEST(AllPointsKnn, EveryKernelVariantMatchesBruteForce) {
  const auto kernels = search::detail::available_knn_kernels();
  EXPECT_GE(kernels.size(), 2u);  // the portable ones run everywhere
  auto pts = test::random_points(2500, 17, true);
  pts[3] = Eigen::Vector3f::Constant(std::nanf(""));
  for (std::size_t i = 0; i < pts.size(); i += 9) pts[i] += Eigen::Vector3f(1e5f, 0, -1e5f);
  for (const search::detail::KnnKernel kernel : kernels) {
    SCOPED_TRACE(static_cast<int>(kernel));
    search::detail::force_knn_kernel(kernel);
    for (std::size_t k : {1, 7, 16, 17, 51}) test::expect_knn_all_is_brute_force(pts, k);
  }
  search::detail::force_knn_kernel(std::nullopt);
}

// Shapes that stress the tree's middle-of-box splits: points spaced geometrically (each split
// peels one point off, so the depth limit's count splits take over), extreme coordinates whose
// box width overflows, and a cluster of repeated points beside a few distinct ones.
TEST(AllPointsKnn, DeepLopsidedAndExtremeClouds) {
  std::vector<Eigen::Vector3f> geometric;
  for (int i = 0; i < 360; ++i)
    geometric.emplace_back(std::pow(2.5f, float(i % 90)), float(i / 90), 0);
  test::expect_knn_all_is_brute_force(geometric, 6);
  auto extreme = test::random_points(300, 8, false);
  extreme[0] = Eigen::Vector3f(3e38f, 0, 0);
  extreme[1] = Eigen::Vector3f(-3e38f, 0, 0);
  extreme[2] = Eigen::Vector3f(0, -3e38f, 3e38f);
  test::expect_knn_all_is_brute_force(extreme, 4);
  std::vector<Eigen::Vector3f> repeated(90, Eigen::Vector3f(0.5f, 0.5f, 0.5f));
  for (int i = 0; i < 10; ++i) repeated.emplace_back(float(i), 0, 0);
  test::expect_knn_all_is_brute_force(repeated, 40);
}
