#include "segmentation/spatial_order.hpp"

#include <algorithm>
#include <limits>
#include <utility>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/morton.hpp"

namespace cloudforge::segmentation::detail {

SpatialCloud spatially_sorted(std::span<const Eigen::Vector3f> points) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  std::vector<std::uint32_t> finite;
  finite.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    finite.push_back(static_cast<std::uint32_t>(i));
    lo = lo.cwiseMin(points[i]);
    hi = hi.cwiseMax(points[i]);
  }
  // 2^21 cells per axis over the bounding box (in double: no overflow for any float extent).
  const Eigen::Vector3d origin = lo.cast<double>();
  const double extent = std::max((hi - lo).cast<double>().maxCoeff(), 1e-30);
  const double scale = double(0x1fffff) / extent;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(finite.size());
  parallel_for(finite.size(), 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const Eigen::Vector3d q = (points[finite[k]].cast<double>() - origin) * scale;
      const auto cell = [&](int axis) { return static_cast<std::uint64_t>(q[axis]); };
      keyed[k] = {morton_encode(cell(0), cell(1), cell(2)), finite[k]};
    }
  });
  std::vector<std::uint32_t>().swap(finite);
  std::sort(keyed.begin(), keyed.end());
  SpatialCloud out;
  out.points.resize(keyed.size());
  out.original.resize(keyed.size());
  parallel_for(keyed.size(), 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      out.original[k] = keyed[k].second;
      out.points[k] = points[keyed[k].second];
    }
  });
  return out;
}

}  // namespace cloudforge::segmentation::detail
