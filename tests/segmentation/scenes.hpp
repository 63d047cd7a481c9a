#pragma once
// Synthetic scenes with known clusters and brute-force references for the segmentation tests.
#include <cstddef>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/search/neighborhood.hpp"

namespace cloudforge::test {

// `count` points uniform in the ball of `radius` around `center`, appended to `cloud`.
inline void add_ball(PointCloud& cloud, const Eigen::Vector3f& center, float radius,
                     std::size_t count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  for (std::size_t added = 0; added < count;) {
    const Eigen::Vector3f d(u(rng), u(rng), u(rng));
    if (d.squaredNorm() > 1) continue;
    cloud.points.push_back(center + radius * d);
    ++added;
  }
}

// Indices within `radius` of point i (itself included), by brute force with the search's distance.
inline std::vector<std::size_t> brute_neighbors(const std::vector<Eigen::Vector3f>& p,
                                                std::size_t i, float radius) {
  std::vector<std::size_t> out;
  if (!p[i].allFinite()) return out;
  for (std::size_t j = 0; j < p.size(); ++j) {
    if (p[j].allFinite() && squared_distance(p[i], p[j]) <= radius * radius) out.push_back(j);
  }
  return out;
}

// Open3D's cluster_dbscan, literally (clusters grown one by one in index order, a border point
// taken by the first cluster that reaches it), over brute-force neighbourhoods.
inline std::vector<std::int32_t> reference_dbscan(const std::vector<Eigen::Vector3f>& p, float eps,
                                                  std::size_t min_points) {
  std::vector<std::vector<std::size_t>> nbs(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) nbs[i] = brute_neighbors(p, i, eps);
  std::vector<std::int32_t> labels(p.size(), -2);
  std::int32_t next = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (labels[i] != -2) continue;
    if (nbs[i].size() < min_points) {
      labels[i] = -1;
      continue;
    }
    std::vector<std::size_t> queue{i};
    labels[i] = next;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      if (nbs[queue[q]].size() < min_points) continue;  // a border point does not expand
      for (const std::size_t j : nbs[queue[q]]) {
        if (labels[j] >= 0) continue;
        labels[j] = next;
        queue.push_back(j);
      }
    }
    ++next;
  }
  return labels;
}

// Connected components of the radius graph as sets (brute force).
inline std::set<std::set<std::size_t>> reference_components(const std::vector<Eigen::Vector3f>& p,
                                                            float radius) {
  std::vector<int> seen(p.size(), 0);
  std::set<std::set<std::size_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (seen[i] || !p[i].allFinite()) continue;
    std::vector<std::size_t> queue{i};
    seen[i] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      for (const std::size_t j : brute_neighbors(p, queue[q], radius)) {
        if (!seen[j]) {
          seen[j] = 1;
          queue.push_back(j);
        }
      }
    }
    out.insert(std::set<std::size_t>(queue.begin(), queue.end()));
  }
  return out;
}

// The clusters as a set of index sets, for comparisons up to renumbering.
inline std::set<std::set<std::size_t>> as_sets(const std::vector<std::vector<std::size_t>>& c) {
  std::set<std::set<std::size_t>> out;
  for (const auto& list : c) out.insert(std::set<std::size_t>(list.begin(), list.end()));
  return out;
}

}  // namespace cloudforge::test
