#pragma once
// One parallel pass of radius searches, the building block of Euclidean clustering and DBSCAN:
// each point's neighbourhood is visited once and forgotten, so memory stays O(n).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge::segmentation::detail {

// Calls visit(i, neighbours) for every finite point i with wanted(i), in parallel, with the
// indexed points within `radius` of it (itself included, in no particular order). visit must
// only touch state owned by i or thread-safe state. Checks for cancellation between chunks.
template <typename Wanted, typename Visit>
void for_each_neighborhood(const KdTree& tree, std::span<const Eigen::Vector3f> points,
                           float radius, const Progress& progress, Wanted&& wanted, Visit&& visit) {
  parallel_for(points.size(), 256, [&](std::size_t begin, std::size_t end) {
    progress.check_cancelled();
    thread_local std::vector<Neighbor> found;
    for (std::size_t i = begin; i < end; ++i) {
      if (!wanted(i) || !points[i].allFinite()) continue;
      tree.within_unsorted(points[i], radius, found);
      visit(i, std::span<const Neighbor>(found));
    }
  });
}

// The radius as the float the searches use: InvalidArgument(`name`) unless finite and > 0.
float checked_radius(double radius, const char* name);
// InvalidArgument("cloud") for an empty cloud or one with more points than 32-bit indices hold.
void check_cloud_size(std::size_t n);

}  // namespace cloudforge::segmentation::detail
