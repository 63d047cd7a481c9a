#include "cloudforge/segmentation/region_growing.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/all_points_knn.hpp"
#include "segmentation/radius_pass.hpp"
#include "segmentation/region_labels.hpp"

namespace cloudforge {
namespace {

void validate(const PointCloud& cloud, const RegionGrowingOptions& o) {
  segmentation::detail::check_cloud_size(cloud.size());
  if (o.k < 2) throw InvalidArgument("k", "must be >= 2 neighbours (the point included)");
  if (!(o.smoothness_deg > 0 && o.smoothness_deg <= 90)) {
    throw InvalidArgument("smoothness_deg", "must be in (0, 90] degrees");
  }
  if (!(o.curvature_threshold >= 0) || std::isnan(o.curvature_threshold)) {
    throw InvalidArgument("curvature_threshold", "must be >= 0 (surface variation)");
  }
  if (o.min_cluster_size < 1) throw InvalidArgument("min_cluster_size", "must be >= 1 point");
  if (o.max_cluster_size < o.min_cluster_size) {
    throw InvalidArgument("max_cluster_size", "must be >= min_cluster_size");
  }
  if (!cloud.has_normals()) {
    throw InvalidArgument("normals",
                          "the cloud has none: region growing needs normals and "
                          "curvature (features.normals computes both)");
  }
  if (cloud.normals.size() != cloud.size()) {
    throw InvalidArgument("normals", "must hold one normal per point");
  }
  const Attribute* curvature = cloud.extra.find("curvature");
  if (!curvature || curvature->type != ScalarType::Float32 || curvature->count != 1 ||
      curvature->element_count() != cloud.size()) {
    throw InvalidArgument("curvature",
                          "the cloud has no float32 field \"curvature\": region "
                          "growing needs it (features.normals computes it)");
  }
}

}  // namespace

Clusters estimate_region_growing(const PointCloud& cloud, const RegionGrowingOptions& options,
                                 const Progress& progress) {
  validate(cloud, options);
  const std::size_t n = cloud.size();
  const std::span<const float> curvature = cloud.extra.find("curvature")->as<float>();
  std::vector<std::uint8_t> usable(n, 0);
  std::vector<std::uint32_t> seeds;
  for (std::size_t i = 0; i < n; ++i) {
    usable[i] =
        cloud.points[i].allFinite() && cloud.normals[i].allFinite() && std::isfinite(curvature[i]);
    if (usable[i]) seeds.push_back(static_cast<std::uint32_t>(i));
  }
  // Flattest first, ties by index (PCL sorts by curvature alone, unstably: its order of tied
  // seeds is std::sort's).
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return curvature[a] < curvature[b]; });
  // The kNN graph's search (KdTree::knn's lists, ties by index, several times faster).
  const NeighborLists lists = knn_all(cloud.points, options.k, progress.part(0, 0.6));
  progress.update(0.6, "neighbours found");
  progress.check_cancelled();

  const float cos_limit = static_cast<float>(std::cos(options.smoothness_deg * M_PI / 180.0));
  const auto curvature_limit = static_cast<float>(options.curvature_threshold);
  std::vector<std::int32_t> region(n, -1);
  std::vector<std::uint32_t> queue;
  std::int32_t regions = 0;
  for (const std::uint32_t seed : seeds) {
    if (region[seed] >= 0) continue;
    queue.assign(1, seed);
    region[seed] = regions;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::uint32_t current = queue[head];
      const Eigen::Vector3f& normal = cloud.normals[current];
      for (const Neighbor& nb : lists.of(current)) {
        if (region[nb.index] >= 0 || !usable[nb.index]) continue;
        if (std::abs(cloud.normals[nb.index].dot(normal)) < cos_limit) continue;
        region[nb.index] = regions;
        if (curvature[nb.index] <= curvature_limit) queue.push_back(nb.index);
      }
    }
    ++regions;
  }
  progress.update(1.0, "regions grown");
  return segmentation::detail::keep_regions(region, static_cast<std::size_t>(regions),
                                            options.min_cluster_size, options.max_cluster_size);
}

}  // namespace cloudforge
