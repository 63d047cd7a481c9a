#pragma once
// Brute-force neighbour references and random test clouds shared by the search tests.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "cloudforge/search/kdtree.hpp"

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

inline std::vector<Eigen::Vector3f> random_points(std::size_t n, std::uint32_t seed, bool on_grid) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> gi(-4, 4);
  auto g = [&] { return static_cast<float>(gi(rng)); };
  std::vector<Eigen::Vector3f> pts(n);
  for (auto& p : pts) {
    // Grid points create many exactly tied distances.
    p = on_grid ? Eigen::Vector3f(g(), g(), g()) * 0.25f : Eigen::Vector3f(u(rng), u(rng), u(rng));
  }
  return pts;
}

}  // namespace cloudforge::test
