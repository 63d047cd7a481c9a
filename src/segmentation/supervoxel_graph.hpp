#pragma once
// The voxel adjacency graph supervoxels grow over: the finite points bucketed into voxels, each
// voxel's mean position, colour and normal, and its occupied 26-neighbours.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/search/voxel_hash.hpp"

namespace cloudforge::segmentation::detail {

// What the supervoxel distance compares: a voxel, or the centre of a supervoxel.
struct VoxelFeature {
  Eigen::Vector3f xyz = Eigen::Vector3f::Zero();
  Eigen::Vector3f rgb = Eigen::Vector3f::Zero();     // 0..255 per channel; zero without colours
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // unit, or zero when it is unknown
};

struct VoxelGraph {
  VoxelHashGrid grid;  // the points of each voxel (voxels in ascending key order)
  std::vector<VoxelFeature> voxels;
  std::vector<std::uint32_t> offsets;      // voxel v's neighbours: adjacent[offsets[v] ..]
  std::vector<std::uint32_t> adjacent;     // ascending per voxel, itself excluded
  std::vector<Eigen::Vector3f> centroids;  // voxels[v].xyz, contiguous for the kd-tree

  std::size_t size() const { return voxels.size(); }
  std::span<const std::uint32_t> neighbours(std::size_t v) const {
    return {adjacent.data() + offsets[v], offsets[v + 1] - offsets[v]};
  }
};

// The graph of `cloud`'s finite points at `voxel_size` metres (lattice origin 0). Normals: the
// normalised mean of the voxel's finite cloud normals when the cloud has normals, otherwise (or
// when none is finite) the least-variance direction of the centroids of the voxel, its
// neighbours and theirs, turned towards `viewpoint` (zero with fewer than 3). Parallel,
// deterministic. Throws InvalidArgument("voxel_resolution") when the voxels are too small for the
// cloud's extent, ("colors"/"normals") for arrays of the wrong length.
VoxelGraph build_voxel_graph(const PointCloud& cloud, float voxel_size,
                             const Eigen::Vector3f& viewpoint, const Progress& progress);

}  // namespace cloudforge::segmentation::detail
