#include "cloudforge/segmentation/euclidean_clusters.hpp"

#include <algorithm>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "segmentation/radius_pass.hpp"
#include "segmentation/spatial_order.hpp"
#include "segmentation/union_find.hpp"

namespace cloudforge {
namespace {

using segmentation::detail::ConcurrentUnionFind;

void validate(const PointCloud& cloud, const EuclideanClusterOptions& o) {
  segmentation::detail::check_cloud_size(cloud.size());
  segmentation::detail::checked_radius(o.tolerance, "tolerance");
  if (o.min_cluster_size < 1) throw InvalidArgument("min_cluster_size", "must be >= 1 point");
  if (o.max_cluster_size < o.min_cluster_size) {
    throw InvalidArgument("max_cluster_size", "must be >= min_cluster_size");
  }
}

}  // namespace

Clusters estimate_euclidean_clusters(const PointCloud& cloud,
                                     const EuclideanClusterOptions& options,
                                     const Progress& progress) {
  validate(cloud, options);
  const float radius = segmentation::detail::checked_radius(options.tolerance, "tolerance");
  const std::size_t n = cloud.size();
  const segmentation::detail::SpatialCloud local =
      segmentation::detail::spatially_sorted(cloud.points);
  const std::size_t m = local.points.size();
  const KdTree tree(local.points);
  progress.update(0.1, "kd-tree built");
  ConcurrentUnionFind sets(m);
  // Each pair is united once, from its smaller index: the larger one's search sees it too.
  segmentation::detail::for_each_neighborhood(
      tree, local.points, radius, progress, [](std::size_t) { return true; },
      [&](std::size_t i, std::span<const Neighbor> found) {
        const auto self = static_cast<std::uint32_t>(i);
        for (const Neighbor& nb : found) {
          if (nb.index > self) sets.unite(self, nb.index);
        }
      });
  progress.update(0.8, "components joined");

  // Per set (at its root): its size and its smallest index in the input, the sort keys.
  std::vector<std::uint32_t> root(m);
  std::vector<std::size_t> count(m, 0);
  std::vector<std::uint32_t> first(m, std::numeric_limits<std::uint32_t>::max());
  for (std::size_t k = 0; k < m; ++k) {
    root[k] = sets.find(static_cast<std::uint32_t>(k));
    count[root[k]] += local.weight[k];
    first[root[k]] = std::min(first[root[k]], local.original[k]);
  }
  std::vector<std::uint32_t> kept;
  Clusters result;
  for (std::size_t k = 0; k < m; ++k) {
    if (root[k] != k) continue;
    if (count[k] < options.min_cluster_size || count[k] > options.max_cluster_size) {
      ++result.dropped;
    } else {
      kept.push_back(static_cast<std::uint32_t>(k));
    }
  }
  std::sort(kept.begin(), kept.end(), [&](std::uint32_t a, std::uint32_t b) {
    return count[a] != count[b] ? count[a] > count[b] : first[a] < first[b];
  });
  std::vector<std::int32_t> label_of_root(m, -1);
  for (std::size_t c = 0; c < kept.size(); ++c) {
    label_of_root[kept[c]] = static_cast<std::int32_t>(c);
  }
  result.labels.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k = local.entry_of[i];
    if (k != local.kNone) result.labels[i] = label_of_root[root[k]];
  }
  result.indices = cluster_indices_from_labels(result.labels);
  progress.update(1.0, "clusters labelled");
  return result;
}

Clusters add_euclidean_clusters(PointCloud& cloud, const EuclideanClusterOptions& options,
                                const Progress& progress) {
  Clusters result = estimate_euclidean_clusters(cloud, options, progress);
  add_cluster_labels(cloud, result.labels);
  return result;
}

}  // namespace cloudforge
