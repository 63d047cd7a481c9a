#pragma once
// Voxel grid downsampling: one point per occupied voxel, either the voxel's centroid (every
// attribute averaged) or the real point nearest to it.
//
// Voxels: with `origin` unset, PCL's lattice and arithmetic (key = floor(p * (1.0f / voxel_size))
// in float, origin 0), so the voxel count equals PCL 1.13's VoxelGrid for the same leaf size; with
// `origin` set, voxel (i, j, k) covers [origin + i*size, origin + (i+1)*size) exactly (computed in
// double). Keys are 64-bit per axis: any extent works (PCL refuses when its 32-bit index would
// overflow and passes the cloud through).
//
// Cost: O(n) time (parallel key computation, one parallel radix sort, a parallel reduction per
// voxel). Extra memory: 16 bytes per point while sorting (a packed key+index word and the sort's
// second buffer; 32 bytes per point for boxes of more than 2^64 / n voxels), then 4 bytes per point
// and 28 bytes per voxel for the grid, besides the output. Deterministic for any thread count.
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

enum class VoxelMode {
  // The mean position. Normals: the mean of the finite normals, renormalised (NaN when none is
  // finite or they cancel out). Colours: per-channel mean of the stored sRGB-encoded 8-bit values,
  // rounded half up (plain averaging, as PCL and Open3D do; not in linear light). Intensity and
  // every floating extra field: mean of the finite values (NaN when none); integer extra fields:
  // mean rounded to nearest, half away from zero.
  Centroid,
  // The input point nearest to the voxel's centroid (ties: lowest index), all attributes copied.
  NearestToCentroid,
};
inline constexpr NamedValue<VoxelMode> kVoxelModeNames[] = {
    {VoxelMode::Centroid, "centroid"}, {VoxelMode::NearestToCentroid, "nearest"}};

struct VoxelGridOptions {
  float voxel_size = 0.01f;               // metres, edge of a cubic voxel (finite, > 0)
  std::optional<Eigen::Vector3f> origin;  // metres; unset = PCL's lattice (see the top comment)
  VoxelMode mode = VoxelMode::Centroid;   // what represents a voxel
  std::size_t min_points_per_voxel = 1;   // points; voxels holding fewer produce nothing
};

// One point per voxel holding at least min_points_per_voxel finite points, in ascending voxel key
// order (x, then y, then z); non-finite points are ignored. The result is unorganized and keeps
// the input's attribute set and sensor_pose. Throws InvalidArgument for a voxel_size that is not
// finite and > 0, a non-finite origin, voxel indices beyond +-2^62, or an inconsistent cloud.
PointCloud voxel_downsample(const PointCloud& cloud, const VoxelGridOptions& options = {});

// Indices of the points NearestToCentroid keeps, in the same order (options.mode is not consulted:
// a centroid is no input point). Same cost and throws.
std::vector<std::size_t> voxel_downsample_indices(const PointCloud& cloud,
                                                  const VoxelGridOptions& options = {});

}  // namespace cloudforge
