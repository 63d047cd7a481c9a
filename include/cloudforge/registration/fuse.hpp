#pragma once
// The merged model of registered scans: every scan moved by its pose and the points fused by
// voxel, each fused point remembering which scan it mostly came from.
#include <span>

#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

struct FuseOptions {
  float voxel_size = 0.01f;  // metres, edge of the fusion voxel (finite, > 0)
};

// One point per occupied voxel (voxel (i, j, k) covers [i, i+1) * voxel_size on each axis, in the
// fused cloud's coordinates), in ascending voxel order: the mean position of the voxel's points;
// finite normals summed and renormalised (NaN where none or they cancel), colours (rounded) and
// finite intensities averaged, each only when every scan has it; other extra fields are dropped.
// The extra field "scan" (uint32) is the index of the scan contributing most points to the voxel,
// ties to the lower index. scans[i] is moved by poses[i] (scan -> world); non-finite points are
// skipped. A cloud with an origin fuses in the first scan's origin (concatenate). InvalidArgument
// for counts that differ, a pose that is not rigid or a bad voxel size. Parallel over voxels;
// deterministic. O(total points).
PointCloud fuse_scans(std::span<const PointCloud> scans, std::span<const Eigen::Isometry3d> poses,
                      const FuseOptions& options = {});

}  // namespace cloudforge
