#pragma once
// Brute-force neighbour references shared by the search tests (their random clouds:
// test::random_points in support/shapes.hpp).
#include <algorithm>
#include <cmath>
#include <vector>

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

}  // namespace cloudforge::test
