#include "cloudforge/segmentation/dbscan.hpp"

#include <algorithm>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "segmentation/radius_pass.hpp"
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
  const KdTree tree(cloud.points);
  progress.update(0.05, "kd-tree built");

  // Pass 1: which points are core. The min_points nearest within eps decide it, a far cheaper
  // search than the whole neighbourhood on dense clouds (and nothing is stored).
  std::vector<std::uint8_t> core(n, 0);
  const Neighborhood enough = Neighborhood::hybrid(options.min_points, eps);
  parallel_for(n, 256, [&](std::size_t begin, std::size_t end) {
    progress.check_cancelled();
    thread_local std::vector<Neighbor> found;
    for (std::size_t i = begin; i < end; ++i) {
      if (!cloud.points[i].allFinite()) continue;
      tree.search(cloud.points[i], enough, found);
      core[i] = found.size() >= options.min_points ? 1 : 0;
    }
  });
  progress.update(0.35, "core points counted");

  // Pass 2: core points within eps of each other share a set (each pair once, from its
  // smaller index).
  ConcurrentUnionFind sets(n);
  for_each_neighborhood(
      tree, cloud.points, eps, progress, [&](std::size_t i) { return core[i] != 0; },
      [&](std::size_t i, std::span<const Neighbor> found) {
        const auto self = static_cast<std::uint32_t>(i);
        for (const Neighbor& nb : found) {
          if (nb.index > self && core[nb.index]) sets.unite(self, nb.index);
        }
      });
  progress.update(0.7, "core points joined");

  // Roots are the smallest core index of each set: numbering clusters by root is Open3D's order.
  std::vector<std::uint32_t> owner(n, kNone);  // a core point's root, a border point's chosen one
  std::vector<std::int32_t> label_of_root(n, -1);
  std::int32_t clusters = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!core[i]) continue;
    owner[i] = sets.find(static_cast<std::uint32_t>(i));
    if (owner[i] == i) label_of_root[i] = clusters++;
  }

  // Pass 3: a border point joins its core neighbours' smallest root, the cluster that Open3D's
  // expansion, running cluster by cluster in root order, reaches first.
  for_each_neighborhood(
      tree, cloud.points, eps, progress, [&](std::size_t i) { return core[i] == 0; },
      [&](std::size_t i, std::span<const Neighbor> found) {
        std::uint32_t best = kNone;
        for (const Neighbor& nb : found) {
          if (core[nb.index]) best = std::min(best, owner[nb.index]);
        }
        owner[i] = best;
      });
  progress.update(0.95, "border points attached");

  Clusters result;
  result.labels.assign(n, -1);
  std::vector<std::size_t> counts(static_cast<std::size_t>(clusters), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (owner[i] == kNone) continue;
    result.labels[i] = label_of_root[owner[i]];
    ++counts[static_cast<std::size_t>(result.labels[i])];
  }
  result.indices.resize(counts.size());
  for (std::size_t c = 0; c < counts.size(); ++c) result.indices[c].reserve(counts[c]);
  for (std::size_t i = 0; i < n; ++i) {
    if (result.labels[i] >= 0)
      result.indices[static_cast<std::size_t>(result.labels[i])].push_back(i);
  }
  progress.update(1.0, "clusters labelled");
  return result;
}

Clusters add_dbscan(PointCloud& cloud, const DbscanOptions& options, const Progress& progress) {
  Clusters result = estimate_dbscan(cloud, options, progress);
  add_cluster_labels(cloud, result.labels);
  return result;
}

}  // namespace cloudforge
