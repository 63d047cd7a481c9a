// FPFH: a pass of simplified histograms (SPFH) per point, then their distance-weighted sum.
#include "cloudforge/features/fpfh.hpp"

#include <algorithm>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "features/feature_common.hpp"
#include "features/pair_features.hpp"

namespace cloudforge {

using features::detail::angle_bin;
using features::detail::cosine_bin;

FeatureHistograms estimate_fpfh(const PointCloud& cloud, const FpfhOptions& options,
                                const Progress& progress) {
  features::detail::check_feature_input(cloud, options.neighborhood);
  constexpr int kSub = 11;
  const std::size_t n = cloud.size();
  const std::span<const Eigen::Vector3f> points(cloud.points);
  const std::span<const Eigen::Vector3f> normals(cloud.normals);
  auto valid = [&](std::size_t i) { return is_finite(points[i]) && normals[i].allFinite(); };

  std::vector<float> spfh(n * kFpfhBins, 0.0f);
  FeatureHistograms out;
  out.bins = kFpfhBins;
  out.values.assign(n * kFpfhBins, 0.0f);
  // Neighbour lists stay cached between the passes up to this size (then searched again).
  constexpr std::size_t kCacheBytes = std::size_t{512} << 20;
  features::detail::two_pass_neighborhoods(
      points, options.neighborhood, progress, kCacheBytes,
      [&](std::size_t p, std::span<const Neighbor> hood) {
        if (!valid(p)) return;
        std::size_t m = 0;
        for (const Neighbor& q : hood) m += normals[q.index].allFinite() ? 1 : 0;
        if (m < 2) return;
        const float incr = 100.0f / static_cast<float>(m - 1);
        float* h = spfh.data() + p * kFpfhBins;
        for (const Neighbor& q : hood) {
          if (q.index == p || !normals[q.index].allFinite()) continue;
          const auto f = features::detail::pair_features(points[p], normals[p], points[q.index],
                                                         normals[q.index]);
          h[angle_bin(f.f1, kSub)] += incr;
          h[kSub + cosine_bin(f.f2, kSub)] += incr;
          h[2 * kSub + cosine_bin(f.f3, kSub)] += incr;
        }
      },
      [&](std::size_t p, std::span<const Neighbor> hood) {
        float* h = out.values.data() + p * kFpfhBins;
        if (!valid(p)) return;  // NaN-filled below
        for (const Neighbor& q : hood) {
          if (q.squared_distance == 0 || !normals[q.index].allFinite()) continue;
          const float weight = 1.0f / q.squared_distance;
          const float* s = spfh.data() + q.index * kFpfhBins;
          for (std::size_t b = 0; b < kFpfhBins; ++b) h[b] += s[b] * weight;  // vectorizes
        }
        // Each sub-histogram's total, in double as PCL (which sums while accumulating: the
        // totals agree to float rounding).
        double sum[3] = {0, 0, 0};
        for (std::size_t b = 0; b < kFpfhBins; ++b) sum[b / kSub] += h[b];
        for (std::size_t b = 0; b < kFpfhBins; ++b) {
          const double factor = sum[b / kSub] != 0 ? 100.0 / sum[b / kSub] : 1.0;
          h[b] = static_cast<float>(static_cast<double>(h[b]) * factor);
        }
      });
  features::detail::mark_invalid_histograms(out, n, valid);
  return out;
}

FeatureHistograms add_fpfh(PointCloud& cloud, const FpfhOptions& options,
                           const Progress& progress) {
  FeatureHistograms h = estimate_fpfh(cloud, options, progress);
  features::detail::store_histograms(cloud, "fpfh", h);
  return h;
}

}  // namespace cloudforge
