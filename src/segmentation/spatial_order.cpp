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
  const auto coordinates_less = [&](const auto& a, const auto& b) {
    const Eigen::Vector3f &p = points[a.second], &q = points[b.second];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a.second < b.second;
  };
  SpatialCloud out;
  out.entry_of.assign(points.size(), SpatialCloud::kNone);
  // Coincident points share a Morton code: only runs of one code need comparing.
  for (std::size_t run = 0; run < keyed.size();) {
    std::size_t end = run + 1;
    while (end < keyed.size() && keyed[end].first == keyed[run].first) ++end;
    if (end - run > 1) std::sort(keyed.begin() + run, keyed.begin() + end, coordinates_less);
    for (std::size_t k = run; k < end; ++k) {
      const std::uint32_t i = keyed[k].second;
      if (k == run || points[i] != points[keyed[k - 1].second]) {
        out.points.push_back(points[i]);
        out.original.push_back(i);
        out.weight.push_back(0);
      } else {
        out.original.back() = std::min(out.original.back(), i);
      }
      ++out.weight.back();
      out.entry_of[i] = static_cast<std::uint32_t>(out.points.size() - 1);
    }
    run = end;
  }
  return out;
}

}  // namespace cloudforge::segmentation::detail
