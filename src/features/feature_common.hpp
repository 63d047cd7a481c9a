#pragma once
// Private to features/: input checks, blocked neighbourhood loops and attribute storage.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/features/fpfh.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge::features_detail {

// Indices of the points in Morton (z-order) order of their coordinates, non-finite points last.
// Searching in this order keeps consecutive queries in the same part of the tree (and of memory),
// several times faster on a cloud stored in random order. Results never depend on it.
inline std::vector<std::uint32_t> spatial_order(std::span<const Eigen::Vector3f> points) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f extent = (hi - lo).cwiseMax(Eigen::Vector3f::Constant(1e-30f));
  auto spread = [](std::uint64_t v) {  // 21 bits -> every third bit
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(points.size());
  parallel_for(points.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::uint64_t key = ~0ULL;
      if (points[i].allFinite()) {
        const Eigen::Vector3f t = (points[i] - lo).cwiseQuotient(extent) * 2097151.0f;
        key = spread(static_cast<std::uint64_t>(t.x())) |
              spread(static_cast<std::uint64_t>(t.y())) << 1 |
              spread(static_cast<std::uint64_t>(t.z())) << 2;
      }
      keyed[i] = {key, static_cast<std::uint32_t>(i)};
    }
  });
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = keyed[i].second;
  return order;
}

// Two passes over every neighbourhood (FPFH: SPFH first, then their weighted sums): the lists
// of the first pass are kept for the second while they take at most `cache_bytes`, beyond which
// the second pass searches again. Bodies are called in parallel, in spatial order.
template <typename First, typename Second>
void two_pass_neighborhoods(const KdTree& tree, std::span<const Eigen::Vector3f> points,
                            const Neighborhood& hood, const Progress& progress,
                            std::size_t cache_bytes, First&& first, Second&& second) {
  constexpr std::size_t kBlock = 1 << 14;
  const std::vector<std::uint32_t> order = spatial_order(points);
  const std::size_t n = points.size();
  std::vector<Eigen::Vector3f> queries;
  std::vector<NeighborLists> cache;
  bool caching = true;
  std::size_t bytes = 0;
  auto search_block = [&](std::size_t begin, std::size_t end) {
    queries.resize(end - begin);
    for (std::size_t q = begin; q < end; ++q) queries[q - begin] = points[order[q]];
    return tree.search_all(queries, hood);
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t begin = 0, block = 0; begin < n; begin += kBlock, ++block) {
      progress.check_cancelled();
      const std::size_t end = std::min(n, begin + kBlock);
      NeighborLists lists =
          pass == 1 && caching ? std::move(cache[block]) : search_block(begin, end);
      parallel_for(end - begin, 64, [&](std::size_t b, std::size_t e) {
        for (std::size_t q = b; q < e; ++q) {
          if (pass == 0) {
            first(static_cast<std::size_t>(order[begin + q]), lists.of(q));
          } else {
            second(static_cast<std::size_t>(order[begin + q]), lists.of(q));
          }
        }
      });
      if (pass == 0 && caching) {
        bytes += lists.items.size() * sizeof(Neighbor) + lists.offsets.size() * sizeof(std::size_t);
        if (bytes > cache_bytes) {
          caching = false;
          std::vector<NeighborLists>().swap(cache);
        } else {
          cache.push_back(std::move(lists));
        }
      }
      progress.update(0.5 * pass + 0.5 * static_cast<double>(end) / static_cast<double>(n),
                      "features");
    }
  }
}

// Calls body(point, neighbours) for every point in spatial order, searching in blocks of
// `block` queries (so lists never hold more than a block's worth), each block in parallel.
template <typename Body>
void for_each_neighborhood_ordered(const KdTree& tree, std::span<const Eigen::Vector3f> points,
                                   const Neighborhood& hood, const Progress& progress, double from,
                                   double to, std::size_t block, Body&& body) {
  const std::vector<std::uint32_t> order = spatial_order(points);
  const std::size_t n = points.size();
  std::vector<Eigen::Vector3f> queries;
  for (std::size_t begin = 0; begin < n; begin += block) {
    progress.check_cancelled();
    const std::size_t end = std::min(n, begin + block);
    queries.resize(end - begin);
    for (std::size_t q = begin; q < end; ++q) queries[q - begin] = points[order[q]];
    const NeighborLists lists = tree.search_all(queries, hood);
    parallel_for(end - begin, 64, [&](std::size_t b, std::size_t e) {
      for (std::size_t q = b; q < e; ++q)
        body(static_cast<std::size_t>(order[begin + q]), lists.of(q));
    });
    progress.update(from + (to - from) * static_cast<double>(end) / static_cast<double>(n),
                    "features");
  }
}

inline void check_feature_input(const PointCloud& cloud, const Neighborhood& hood) {
  hood.validate();
  if (cloud.normals.size() != cloud.points.size()) {
    throw InvalidArgument("normals", "the cloud needs normals (estimate them first)");
  }
}

// Calls body(point, neighbours) for every point, in parallel, searching in blocks so that the
// neighbour lists never hold more than a block's worth. Reports progress from `from` to `to`.
template <typename Body>
void for_each_neighborhood(const KdTree& tree, std::span<const Eigen::Vector3f> points,
                           const Neighborhood& hood, const Progress& progress, double from,
                           double to, Body&& body) {
  for_each_neighborhood_ordered(tree, points, hood, progress, from, to, 1 << 14,
                                std::forward<Body>(body));
}

inline void store_histograms(PointCloud& cloud, std::string_view name, const FeatureHistograms& h) {
  Attribute& a = cloud.extra.add(name, ScalarType::Float32, h.bins, cloud.size());
  std::copy(h.values.begin(), h.values.end(), a.as<float>().begin());
}

}  // namespace cloudforge::features_detail
