#pragma once
// Private to filters/: one representative per group of points (a voxel, an octree leaf), shared by
// voxel_downsample, uniform_sample and adaptive_octree_sample.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge::filters::detail {

// Group g holds the cloud points members[begins[g] .. ends[g]) (at least one), in a fixed order:
// ascending for voxels, which nearest_to_* rely on for ties by lowest index.
struct PointGroups {
  std::span<const std::uint32_t> members;
  std::span<const std::uint32_t> begins;
  std::span<const std::uint32_t> ends;

  std::size_t size() const { return begins.size(); }
  std::span<const std::uint32_t> of(std::size_t g) const {
    return members.subspan(begins[g], ends[g] - begins[g]);
  }
  // From group g's first member to the end of all members (for prefetching ahead).
  std::span<const std::uint32_t> tail(std::size_t g) const { return members.subspan(begins[g]); }
};

// Groups given as compressed rows (group g: members[offsets[g] .. offsets[g + 1])), keeping only
// those with at least `min_size` members; `storage` holds the begin/end arrays when some are
// dropped.
PointGroups groups_from_rows(std::span<const std::uint32_t> members,
                             std::span<const std::uint32_t> offsets, std::size_t min_size,
                             std::vector<std::uint32_t>& storage);

// One point per group with every attribute averaged as VoxelMode::Centroid documents. Parallel
// over groups, each summed in member order: deterministic. Unorganized, sensor_pose kept.
PointCloud average_groups(const PointCloud& cloud, const PointGroups& groups);

// Per group, the member nearest to the group's centroid (double), ties by lowest index.
std::vector<std::size_t> nearest_to_centroids(const PointCloud& cloud, const PointGroups& groups);

// Per group, the member nearest to target(g) (double distances), ties by lowest index.
std::vector<std::size_t> nearest_to_targets(const PointCloud& cloud, const PointGroups& groups,
                                            std::span<const Eigen::Vector3d> targets);

}  // namespace cloudforge::filters::detail
