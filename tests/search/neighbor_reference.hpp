#pragma once
// Brute-force neighbour references shared by the search tests (their random clouds:
// test::random_points in support/shapes.hpp).
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "cloudforge/search/all_points_knn.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "support/shapes.hpp"

namespace cloudforge::test {

inline std::vector<Neighbor> brute_force(const std::vector<Eigen::Vector3f>& pts,
                                         const Eigen::Vector3f& q, const Neighborhood& hood) {
  std::vector<Neighbor> all;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    const float d = squared_distance(pts[i], q);
    if (hood.radius > 0 && d > hood.radius * hood.radius) continue;
    all.push_back({static_cast<std::uint32_t>(i), d});
  }
  std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance != b.squared_distance ? a.squared_distance < b.squared_distance
                                                    : a.index < b.index;
  });
  if (hood.k > 0 && all.size() > hood.k) all.resize(hood.k);
  return all;
}

// knn_all's lists equal brute force for every `step`-th point (non-finite points: empty lists).
inline void expect_knn_all_is_brute_force(const std::vector<Eigen::Vector3f>& pts, std::size_t k,
                                          std::size_t step = 1) {
  const NeighborLists lists = knn_all(pts, k);
  ASSERT_EQ(lists.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); i += step) {
    if (!pts[i].allFinite()) {
      EXPECT_TRUE(lists.of(i).empty());
      continue;
    }
    const auto want = brute_force(pts, pts[i], Neighborhood::knn(k));
    const auto got = lists.of(i);
    ASSERT_TRUE(std::equal(want.begin(), want.end(), got.begin(), got.end()))
        << "point " << i << " k=" << k << " n=" << pts.size();
  }
}

}  // namespace cloudforge::test
