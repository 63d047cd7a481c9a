#include "cloudforge/segmentation/euclidean_clusters.hpp"

#include <algorithm>
#include <numeric>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "segmentation/radius_pass.hpp"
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
  const KdTree tree(cloud.points);
  progress.update(0.1, "kd-tree built");
  ConcurrentUnionFind sets(n);
  // Each pair is united once, from its smaller index: the larger one's search sees it too.
  segmentation::detail::for_each_neighborhood(
      tree, cloud.points, radius, progress, [](std::size_t) { return true; },
      [&](std::size_t i, std::span<const Neighbor> found) {
        const auto self = static_cast<std::uint32_t>(i);
        for (const Neighbor& nb : found) {
          if (nb.index > self) sets.unite(self, nb.index);
        }
      });
  progress.update(0.8, "components joined");

  // Roots are each set's smallest index, so "size descending, then smallest index" is a sort of
  // the roots.
  std::vector<std::uint32_t> root(n);
  std::vector<std::size_t> count(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    root[i] = sets.find(static_cast<std::uint32_t>(i));
    if (cloud.points[i].allFinite()) ++count[root[i]];
  }
  std::vector<std::uint32_t> kept;
  Clusters result;
  for (std::size_t i = 0; i < n; ++i) {
    if (root[i] != i || count[i] == 0) continue;
    if (count[i] < options.min_cluster_size || count[i] > options.max_cluster_size) {
      ++result.dropped;
    } else {
      kept.push_back(static_cast<std::uint32_t>(i));
    }
  }
  std::stable_sort(kept.begin(), kept.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return count[a] > count[b]; });
  std::vector<std::int32_t> label_of_root(n, -1);
  for (std::size_t c = 0; c < kept.size(); ++c)
    label_of_root[kept[c]] = static_cast<std::int32_t>(c);
  result.labels.assign(n, -1);
  result.indices.resize(kept.size());
  for (std::size_t c = 0; c < kept.size(); ++c) result.indices[c].reserve(count[kept[c]]);
  for (std::size_t i = 0; i < n; ++i) {
    if (!cloud.points[i].allFinite()) continue;
    const std::int32_t l = label_of_root[root[i]];
    result.labels[i] = l;
    if (l >= 0) result.indices[static_cast<std::size_t>(l)].push_back(i);
  }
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
