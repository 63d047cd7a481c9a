#pragma once
// Private to filters/: the selection step shared by pass_through, crop_box and crop_prism.
#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge::filters::detail {

// Indices i in [0, n) with keep(i), ascending; evaluated in parallel over fixed chunks.
template <typename Keep>
std::vector<std::size_t> indices_where(std::size_t n, const Keep& keep) {
  constexpr std::size_t kChunk = std::size_t{1} << 15;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<std::size_t>> parts(chunks);
  parallel_for(chunks, 1, [&](std::size_t cb, std::size_t ce) {
    for (std::size_t c = cb; c < ce; ++c) {
      for (std::size_t i = c * kChunk, e = std::min(n, i + kChunk); i < e; ++i) {
        if (keep(i)) parts[c].push_back(i);
      }
    }
  });
  std::vector<std::size_t> out;
  std::size_t total = 0;
  for (const auto& p : parts) total += p.size();
  out.reserve(total);
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// The points at `kept` (ascending): selected into an unorganized cloud, or with keep_organized
// the whole cloud in its layout with every other point's coordinates set to NaN (its other
// attributes stay).
inline PointCloud keep_points(const PointCloud& cloud, std::span<const std::size_t> kept,
                              bool keep_organized) {
  if (!keep_organized) return cloud.select(kept);
  PointCloud out = cloud;
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::size_t next = 0;
  for (std::size_t i = 0; i < out.points.size(); ++i) {
    if (next < kept.size() && kept[next] == i) {
      ++next;
      continue;
    }
    out.points[i] = nan;
  }
  return out;
}

}  // namespace cloudforge::filters::detail
