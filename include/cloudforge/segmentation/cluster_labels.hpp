#pragma once
// The result every clustering returns: one label per point and one index list per cluster, and
// the helper that stores the labels as a cloud field.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

struct Clusters {
  std::vector<std::int32_t> labels;               // per point: its cluster, or -1 (none)
  std::vector<std::vector<std::size_t>> indices;  // per cluster: its points, ascending
  std::size_t dropped = 0;  // clusters found but outside [min_cluster_size, max_cluster_size]

  std::size_t size() const { return indices.size(); }
};

// The index lists of `labels` (cluster c = every i with labels[i] == c, ascending; clusters
// 0 .. max label, -1 ignored). O(n). Throws InvalidArgument for a label below -1.
std::vector<std::vector<std::size_t>> cluster_indices_from_labels(
    std::span<const std::int32_t> labels);

// Stores `labels` as the int32 field `field` of `cloud` (replacing one of that name). Throws
// InvalidArgument when labels.size() differs from cloud.size() or `field` is empty.
void add_cluster_labels(PointCloud& cloud, std::span<const std::int32_t> labels,
                        std::string_view field = "cluster_id");

}  // namespace cloudforge
