#pragma once
// Euclidean cluster extraction (PCL's EuclideanClusterExtraction): the connected components of
// the graph joining points at most `tolerance` apart, kept when their size is in [min, max].
#include <cstddef>
#include <limits>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/segmentation/cluster_labels.hpp"

namespace cloudforge {

struct EuclideanClusterOptions {
  double tolerance = 0.02;           // metres: points at most this far apart join (finite, > 0)
  std::size_t min_cluster_size = 1;  // points; smaller clusters are dropped
  // Points; larger clusters are dropped, not split (PCL's rule). >= min_cluster_size.
  std::size_t max_cluster_size = std::numeric_limits<std::size_t>::max();
};

// The clusters of the finite points (non-finite points get label -1), ordered by size
// descending, then by their smallest index: cluster 0 is the largest. The same clusters as PCL's
// EuclideanClusterExtraction except that a pair exactly `tolerance` apart joins here (PCL's
// radius search is strict). One parallel radius search per point into a lock-free union-find;
// the same labels whatever the thread count. Memory O(n) (a Morton-ordered copy of the
// points, the tree, the sets). Throws InvalidArgument for bad
// options or an empty cloud, Cancelled when progress.cancel is raised.
Clusters estimate_euclidean_clusters(const PointCloud& cloud,
                                     const EuclideanClusterOptions& options = {},
                                     const Progress& progress = {});

// estimate_euclidean_clusters, stored as the int32 field "cluster_id". Returns the result.
Clusters add_euclidean_clusters(PointCloud& cloud, const EuclideanClusterOptions& options = {},
                                const Progress& progress = {});

}  // namespace cloudforge
