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
#include "cloudforge/features/histograms.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "features/neighborhood_blocks.hpp"

namespace cloudforge::features::detail {

// Two passes over every neighbourhood (FPFH: SPFH first, then their weighted sums): the lists
// of the first pass are kept for the second while they take at most `cache_bytes`, beyond which
// the second pass searches again. Bodies are called in parallel, in spatial order.
template <typename First, typename Second>
void two_pass_neighborhoods(std::span<const Eigen::Vector3f> points, const Neighborhood& hood,
                            const Progress& progress, std::size_t cache_bytes, First&& first,
                            Second&& second) {
  constexpr std::size_t kBlock = 1 << 14;
  const NeighborhoodBlocks blocks(points, hood);
  const std::size_t n = blocks.size();
  std::vector<NeighborLists> cache;
  std::vector<std::vector<std::uint32_t>> cache_ids;
  std::vector<std::uint32_t> ids;
  bool caching = true;
  std::size_t bytes = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t begin = 0, block = 0; begin < n; begin += kBlock, ++block) {
      progress.check_cancelled();
      const std::size_t end = std::min(n, begin + kBlock);
      const bool cached = pass == 1 && caching;
      if (cached) ids = std::move(cache_ids[block]);
      NeighborLists lists = cached ? std::move(cache[block]) : blocks.block(begin, end, ids);
      parallel_for(end - begin, 64, [&](std::size_t b, std::size_t e) {
        for (std::size_t q = b; q < e; ++q) {
          if (pass == 0) {
            first(static_cast<std::size_t>(ids[q]), lists.of(q));
          } else {
            second(static_cast<std::size_t>(ids[q]), lists.of(q));
          }
        }
      });
      if (pass == 0 && caching) {
        bytes += lists.items.size() * sizeof(Neighbor) +
                 lists.offsets.size() * sizeof(std::size_t) + ids.size() * sizeof(std::uint32_t);
        if (bytes > cache_bytes) {
          caching = false;
          std::vector<NeighborLists>().swap(cache);
          std::vector<std::vector<std::uint32_t>>().swap(cache_ids);
        } else {
          cache.push_back(std::move(lists));
          cache_ids.push_back(std::move(ids));
        }
      }
      progress.update(0.5 * pass + 0.5 * static_cast<double>(end) / static_cast<double>(n),
                      "features");
    }
  }
}

// Calls body(point, neighbours) for every finite point in spatial order, searching in blocks
// of `block` queries (so lists never hold more than a block's worth), each block in parallel.
template <typename Body>
void for_each_neighborhood_blocked(std::span<const Eigen::Vector3f> points,
                                   const Neighborhood& hood, const Progress& progress, double from,
                                   double to, std::size_t block, Body&& body) {
  if (hood.k > 0) {  // straight from the all-points search: no lists built at all
    hood.validate();
    const AllPointsKnn knn(points);
    const float r2 = hood.radius * hood.radius;
    Progress sub = progress;
    if (progress.report) {
      sub.report = [&](double f, std::string_view) {
        progress.update(from + (to - from) * f, "features");
      };
    }
    for_each_knn(knn, hood.k, sub, "features", [&](std::size_t p, std::span<const Neighbor> found) {
      std::size_t m = found.size();
      while (hood.radius > 0 && m > 0 && found[m - 1].squared_distance > r2) --m;  // hybrid
      body(p, found.first(m));
    });
    return;
  }
  const NeighborhoodBlocks blocks(points, hood);
  const std::size_t n = blocks.size();
  std::vector<std::uint32_t> ids;
  for (std::size_t begin = 0; begin < n; begin += block) {
    progress.check_cancelled();
    const std::size_t end = std::min(n, begin + block);
    const NeighborLists lists = blocks.block(begin, end, ids);
    parallel_for(end - begin, 64, [&](std::size_t b, std::size_t e) {
      for (std::size_t q = b; q < e; ++q) body(static_cast<std::size_t>(ids[q]), lists.of(q));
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

// Calls body(point, neighbours) for every finite point, in parallel, searching in blocks so that
// the neighbour lists never hold more than a block's worth. Reports progress from `from` to `to`.
template <typename Body>
void for_each_neighborhood(std::span<const Eigen::Vector3f> points, const Neighborhood& hood,
                           const Progress& progress, double from, double to, Body&& body) {
  for_each_neighborhood_blocked(points, hood, progress, from, to, 1 << 14,
                                std::forward<Body>(body));
}

// Histograms of the points without a valid neighbourhood centre (NaN point or normal; the
// searches never visit non-finite points) become NaN rows, counted in h.invalid.
template <typename Valid>
void mark_invalid_histograms(FeatureHistograms& h, std::size_t n, Valid&& valid) {
  for (std::size_t i = 0; i < n; ++i) {
    if (valid(i)) continue;
    ++h.invalid;
    std::fill_n(h.values.begin() + std::ptrdiff_t(i * h.bins), h.bins,
                std::numeric_limits<float>::quiet_NaN());
  }
}

inline void store_histograms(PointCloud& cloud, std::string_view name, const FeatureHistograms& h) {
  Attribute& a = cloud.extra.add(name, ScalarType::Float32, h.bins, cloud.size());
  std::copy(h.values.begin(), h.values.end(), a.as<float>().begin());
}

// The one place curvature goes into a cloud (add_normals, add_curvature, add_integral_normals).
inline void store_curvature(PointCloud& cloud, std::span<const float> curvature) {
  Attribute& a = cloud.extra.add("curvature", ScalarType::Float32, 1, cloud.size());
  std::copy(curvature.begin(), curvature.end(), a.as<float>().begin());
}

// Normals and curvature of `r` into the cloud (add_normals, add_integral_normals); the normals
// are moved, so `r` keeps only the curvature and the counts.
inline void store_normals(PointCloud& cloud, NormalsResult& r) {
  store_curvature(cloud, r.curvature);
  cloud.normals = std::move(r.normals);
  r.normals.clear();
}

}  // namespace cloudforge::features::detail
