// PFH: every pair of each neighbourhood binned jointly (5 x 5 x 5).
#include "cloudforge/features/pfh.hpp"

#include <algorithm>
#include <limits>

#include "features/feature_common.hpp"
#include "features/pair_features.hpp"

namespace cloudforge {

FeatureHistograms estimate_pfh(const PointCloud& cloud, const PfhOptions& options,
                               const Progress& progress) {
  features::detail::check_feature_input(cloud, options.neighborhood);
  constexpr int kSplit = 5;
  const std::size_t n = cloud.size();
  const std::span<const Eigen::Vector3f> points(cloud.points);
  const std::span<const Eigen::Vector3f> normals(cloud.normals);
  auto valid = [&](std::size_t i) { return is_finite(points[i]) && normals[i].allFinite(); };
  FeatureHistograms out;
  out.bins = kPfhBins;
  out.values.assign(n * kPfhBins, 0.0f);
  features::detail::for_each_neighborhood(
      points, options.neighborhood, progress, 0.0, 1.0,
      [&](std::size_t p, std::span<const Neighbor> hood) {
        float* h = out.values.data() + p * kPfhBins;
        if (!valid(p)) return;  // NaN-filled below
        thread_local std::vector<std::uint32_t> idx;
        idx.clear();
        for (const Neighbor& q : hood) {
          if (normals[q.index].allFinite()) idx.push_back(q.index);
        }
        const std::size_t m = idx.size();
        if (m < 2) return;
        const float incr = 100.0f / static_cast<float>(m * (m - 1) / 2);
        for (std::size_t i = 0; i < m; ++i) {
          for (std::size_t j = 0; j < i; ++j) {
            const auto f = features::detail::pair_features(points[idx[i]], normals[idx[i]],
                                                           points[idx[j]], normals[idx[j]]);
            const int bin = features::detail::angle_bin(f.f1, kSplit) +
                            kSplit * features::detail::cosine_bin(f.f2, kSplit) +
                            kSplit * kSplit * features::detail::cosine_bin(f.f3, kSplit);
            h[bin] += incr;
          }
        }
      });
  features::detail::mark_invalid_histograms(out, n, valid);
  return out;
}

FeatureHistograms add_pfh(PointCloud& cloud, const PfhOptions& options, const Progress& progress) {
  FeatureHistograms h = estimate_pfh(cloud, options, progress);
  features::detail::store_histograms(cloud, "pfh", h);
  return h;
}

}  // namespace cloudforge
