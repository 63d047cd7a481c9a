#include "cloudforge/stats/cloud_summary.hpp"

#include <cmath>
#include <limits>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge {
namespace {

struct Partial {
  std::size_t finite = 0, nan = 0, infinite = 0;
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
};

Partial combine(const Partial& a, const Partial& b) {
  Partial r;
  r.finite = a.finite + b.finite;
  r.nan = a.nan + b.nan;
  r.infinite = a.infinite + b.infinite;
  r.min = a.min.cwiseMin(b.min);
  r.max = a.max.cwiseMax(b.max);
  r.sum = a.sum + b.sum;
  return r;
}

}  // namespace

CloudSummary summarize(const PointCloud& cloud, const SummaryOptions& options) {
  CloudSummary s = summarize(std::span<const Eigen::Vector3f>(cloud.points), options);
  if (cloud.has_origin() && s.finite > 0) {  // true coordinates (global shift)
    s.min += cloud.origin;
    s.max += cloud.origin;
    s.centroid += cloud.origin;
  }
  return s;
}

CloudSummary summarize(std::span<const Eigen::Vector3f> pts, const SummaryOptions& options) {
  const Partial total = parallel_reduce(
      pts.size(), 1 << 16, Partial{},
      [&](std::size_t b, std::size_t e) {
        Partial p;
        for (std::size_t i = b; i < e; ++i) {
          const Eigen::Vector3f& v = pts[i];
          if (v.hasNaN()) {
            ++p.nan;
          } else if (!v.allFinite()) {
            ++p.infinite;
          } else {
            const Eigen::Vector3d d = v.cast<double>();
            ++p.finite;
            p.min = p.min.cwiseMin(d);
            p.max = p.max.cwiseMax(d);
            p.sum += d;
          }
        }
        return p;
      },
      combine);

  CloudSummary s;
  s.points = pts.size();
  s.finite = total.finite;
  s.nan = total.nan;
  s.infinite = total.infinite;
  if (total.finite > 0) {
    s.min = total.min;
    s.max = total.max;
    s.centroid = total.sum / static_cast<double>(total.finite);
  }
  if (options.spacing_samples == 0 || total.finite < 2) return s;

  const KdTree tree(pts);
  std::vector<std::size_t> finite_ids;
  finite_ids.reserve(total.finite);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].allFinite()) finite_ids.push_back(i);
  }
  const std::size_t samples = std::min(options.spacing_samples, finite_ids.size());
  std::vector<double> nearest(samples, 0.0);
  parallel_for(samples, 64, [&](std::size_t b, std::size_t e) {
    std::vector<Neighbor> nn;
    for (std::size_t k = b; k < e; ++k) {
      const std::size_t id = finite_ids[k * finite_ids.size() / samples];
      tree.knn(pts[id], 2, nn);
      // nn[0] is the point itself (or a duplicate at distance 0, which is a true spacing of 0).
      nearest[k] = nn.size() > 1 ? std::sqrt(static_cast<double>(nn[1].squared_distance)) : 0.0;
    }
  });
  double sum = 0;
  for (double d : nearest) sum += d;
  s.mean_spacing = sum / static_cast<double>(samples);
  s.spacing_samples = samples;
  return s;
}

}  // namespace cloudforge
