#pragma once
// Bounding box and count of the finite points of a cloud (private to search/).
#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::search::detail {

struct FiniteBounds {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f max = Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity());
  std::size_t count = 0;  // finite points
};

// In parallel; exact (min/max), so the same whatever the thread count.
inline FiniteBounds finite_bounds(std::span<const Eigen::Vector3f> points) {
  return parallel_reduce(
      points.size(), std::size_t{1} << 16, FiniteBounds{},
      [&](std::size_t lo, std::size_t hi) {
        FiniteBounds b;
        for (std::size_t i = lo; i < hi; ++i) {
          const Eigen::Vector3f& p = points[i];
          if (!p.allFinite()) continue;
          b.min = b.min.cwiseMin(p);
          b.max = b.max.cwiseMax(p);
          ++b.count;
        }
        return b;
      },
      [](const FiniteBounds& a, const FiniteBounds& b) {
        return FiniteBounds{a.min.cwiseMin(b.min), a.max.cwiseMax(b.max), a.count + b.count};
      });
}

// The same per fixed chunk of `chunk` points: parts[c] covers [c * chunk, (c + 1) * chunk). Lets a
// later pass write the finite points compacted (chunk c starts at the sum of counts before it).
inline FiniteBounds finite_bounds_by_chunk(std::span<const Eigen::Vector3f> points,
                                           std::size_t chunk, std::vector<FiniteBounds>& parts) {
  const std::size_t n = points.size();
  parts.assign((n + chunk - 1) / chunk, FiniteBounds{});
  parallel_for(parts.size(), 1, [&](std::size_t cb, std::size_t ce) {
    for (std::size_t c = cb; c < ce; ++c) {
      FiniteBounds b;
      for (std::size_t i = c * chunk, e = std::min(n, i + chunk); i < e; ++i) {
        const Eigen::Vector3f& p = points[i];
        if (!p.allFinite()) continue;
        b.min = b.min.cwiseMin(p);
        b.max = b.max.cwiseMax(p);
        ++b.count;
      }
      parts[c] = b;
    }
  });
  FiniteBounds all;
  for (const FiniteBounds& b : parts) {
    all.min = all.min.cwiseMin(b.min);
    all.max = all.max.cwiseMax(b.max);
    all.count += b.count;
  }
  return all;
}

}  // namespace cloudforge::search::detail
