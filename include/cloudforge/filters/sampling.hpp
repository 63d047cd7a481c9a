#pragma once
// Subsampling: uniform (one point per voxel), random (seeded), farthest-point and every n-th.
// Non-finite points are never selected. Each has an _indices variant; the cloud variants keep
// every attribute of the selected points (unorganized result, sensor_pose kept).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"

namespace cloudforge {

struct UniformSamplingOptions {
  float voxel_size = 0.01f;               // metres, edge of a cubic voxel (finite, > 0)
  std::optional<Eigen::Vector3f> origin;  // metres; unset = PCL's lattice (see voxel_grid.hpp)
};

struct RandomSamplingOptions {
  std::size_t count = 1000;  // points wanted; all finite points when the cloud has no more
  std::uint64_t seed = 0;    // the same seed gives the same sample on every platform
};

struct FarthestPointOptions {
  std::size_t count = 1000;  // points wanted; all finite points when the cloud has no more
  // The first point selected (a finite point); unset: the first finite point, so the default
  // works on organized scans whose first pixels are NaN.
  std::optional<std::size_t> start_index;
};

struct EveryNthOptions {
  std::size_t n = 10;      // keep indices offset, offset + n, offset + 2n, ... (n >= 1)
  std::size_t offset = 0;  // first index kept
};

// Per occupied voxel, the point nearest the voxel's centre (ties: lowest index), as PCL's
// UniformSampling; in ascending voxel key order. O(n) (a VoxelHashGrid build). Throws
// InvalidArgument for a bad voxel_size or origin.
std::vector<std::size_t> uniform_sample_indices(const PointCloud& cloud,
                                                const UniformSamplingOptions& options = {});
PointCloud uniform_sample(const PointCloud& cloud, const UniformSamplingOptions& options = {});

// `count` distinct finite points drawn uniformly without replacement, returned in ascending index
// order. Deterministic for a seed (own generator: SplitMix64 with unbiased bounded draws). O(finite
// points) time and memory.
std::vector<std::size_t> random_sample_indices(const PointCloud& cloud,
                                               const RandomSamplingOptions& options = {});
PointCloud random_sample(const PointCloud& cloud, const RandomSamplingOptions& options = {});

// Farthest-point sampling: start_index first, then repeatedly the finite point whose distance to
// the nearest selected point is largest (ties: lowest index); indices in selection order.
// O(n * count) time with parallel distance updates, 4 bytes per point. Empty for a cloud without
// finite points; otherwise throws InvalidArgument("start_index") when it is out of range or not a
// finite point. Reports progress per selection and throws Cancelled when progress.cancel is set.
std::vector<std::size_t> farthest_point_sample_indices(const PointCloud& cloud,
                                                       const FarthestPointOptions& options = {},
                                                       const Progress& progress = {});
PointCloud farthest_point_sample(const PointCloud& cloud, const FarthestPointOptions& options = {},
                                 const Progress& progress = {});

// Every n-th index from offset on (by position in the cloud, so an organized cloud is subsampled
// regularly), skipping non-finite points. Throws InvalidArgument("n") when n == 0.
std::vector<std::size_t> every_nth_indices(const PointCloud& cloud, const EveryNthOptions& options);
PointCloud every_nth(const PointCloud& cloud, const EveryNthOptions& options);

}  // namespace cloudforge
