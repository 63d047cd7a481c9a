#include "cloudforge/segmentation/dbscan.hpp"

#include <algorithm>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "segmentation/radius_pass.hpp"
#include "segmentation/spatial_order.hpp"
#include "segmentation/union_find.hpp"

namespace cloudforge {
namespace {

using segmentation::detail::ConcurrentUnionFind;
using segmentation::detail::for_each_neighborhood;

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

void validate(const PointCloud& cloud, const DbscanOptions& o) {
  segmentation::detail::check_cloud_size(cloud.size());
  segmentation::detail::checked_radius(o.eps, "eps");
  if (o.min_points < 1) throw InvalidArgument("min_points", "must be >= 1 point");
}

}  // namespace

Clusters estimate_dbscan(const PointCloud& cloud, const DbscanOptions& options,
                         const Progress& progress) {
  validate(cloud, options);
  const float eps = segmentation::detail::checked_radius(options.eps, "eps");
  const std::size_t n = cloud.size();
  const segmentation::detail::SpatialCloud local =
      segmentation::detail::spatially_sorted(cloud.points);
  const std::size_t m = local.points.size();
  const KdTree tree(local.points);
  progress.update(0.05, "kd-tree built");

  // Pass 1: which points are core. The min_points nearest within eps decide it, a far cheaper
  // search than the whole neighbourhood on dense clouds (and nothing is stored).
  std::vector<std::uint8_t> core(m, 0);
  const Neighborhood enough = Neighborhood::hybrid(options.min_points, eps);
  parallel_for(m, 256, [&](std::size_t begin, std::size_t end) {
    progress.check_cancelled();
    thread_local std::vector<Neighbor> found;
    for (std::size_t k = begin; k < end; ++k) {
      // The nearest min_points distinct points within eps, each counting its coincident copies:
      // fewer than min_points found means every point within eps was counted.
      tree.search(local.points[k], enough, found);
      std::size_t count = 0;
      for (const Neighbor& nb : found) count += local.weight[nb.index];
      core[k] = count >= options.min_points ? 1 : 0;
    }
  });
  progress.update(0.35, "core points counted");

  // Pass 2: core points within eps of each other share a set (each pair once, from its
  // smaller index).
  ConcurrentUnionFind sets(m);
  for_each_neighborhood(
      tree, local.points, eps, progress, [&](std::size_t k) { return core[k] != 0; },
      [&](std::size_t k, std::span<const Neighbor> found) {
        const auto self = static_cast<std::uint32_t>(k);
        for (const Neighbor& nb : found) {
          if (nb.index > self && core[nb.index]) sets.unite(self, nb.index);
        }
      });
  progress.update(0.7, "core points joined");

  // Clusters numbered by their smallest core point index in the input: Open3D's order.
  std::vector<std::uint32_t> root(m, kNone);
  std::vector<std::uint32_t> first(m, kNone);
  for (std::size_t k = 0; k < m; ++k) {
    if (!core[k]) continue;
    root[k] = sets.find(static_cast<std::uint32_t>(k));
    first[root[k]] = std::min(first[root[k]], local.original[k]);
  }
  std::vector<std::uint32_t> roots;
  for (std::size_t k = 0; k < m; ++k) {
    if (core[k] && root[k] == k) roots.push_back(static_cast<std::uint32_t>(k));
  }
  std::sort(roots.begin(), roots.end(),
            [&](std::uint32_t a, std::uint32_t b) { return first[a] < first[b]; });
  std::vector<std::int32_t> label_of_root(m, -1);
  for (std::size_t c = 0; c < roots.size(); ++c) {
    label_of_root[roots[c]] = static_cast<std::int32_t>(c);
  }
  std::vector<std::int32_t> label(m, -1);
  for (std::size_t k = 0; k < m; ++k) {
    if (core[k]) label[k] = label_of_root[root[k]];
  }

  // Pass 3: a border point joins the lowest-numbered cluster among its core neighbours', the
  // one Open3D's expansion, running cluster by cluster in that order, reaches first.
  for_each_neighborhood(
      tree, local.points, eps, progress, [&](std::size_t k) { return core[k] == 0; },
      [&](std::size_t k, std::span<const Neighbor> found) {
        std::int32_t best = std::numeric_limits<std::int32_t>::max();
        for (const Neighbor& nb : found) {
          if (core[nb.index]) best = std::min(best, label[nb.index]);
        }
        if (best != std::numeric_limits<std::int32_t>::max()) label[k] = best;
      });
  progress.update(0.95, "border points attached");

  Clusters result;
  result.labels.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k = local.entry_of[i];
    if (k != local.kNone) result.labels[i] = label[k];
  }
  result.indices = cluster_indices_from_labels(result.labels);
  progress.update(1.0, "clusters labelled");
  return result;
}

Clusters add_dbscan(PointCloud& cloud, const DbscanOptions& options, const Progress& progress) {
  Clusters result = estimate_dbscan(cloud, options, progress);
  add_cluster_labels(cloud, result.labels);
  return result;
}

}  // namespace cloudforge
