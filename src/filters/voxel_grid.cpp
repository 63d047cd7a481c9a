#include "cloudforge/filters/voxel_grid.hpp"

#include "cloudforge/search/voxel_hash.hpp"
#include "group_average.hpp"

namespace cloudforge {
namespace {

VoxelHashGrid make_grid(const PointCloud& cloud, const VoxelGridOptions& options) {
  cloud.validate();
  std::optional<Eigen::Vector3f> origin = options.origin;
  if (origin && cloud.has_origin()) {  // a lattice origin in true coordinates (global shift)
    origin = (origin->cast<double>() - cloud.origin).cast<float>();
  }
  return VoxelHashGrid(cloud.points, VoxelLattice{options.voxel_size, origin});
}

}  // namespace

PointCloud voxel_downsample(const PointCloud& cloud, const VoxelGridOptions& options) {
  const VoxelHashGrid grid = make_grid(cloud, options);
  std::vector<std::uint32_t> storage;
  const filters::detail::PointGroups groups = filters::detail::groups_from_rows(
      grid.order(), grid.offsets(), options.min_points_per_voxel, storage);
  if (options.mode == VoxelMode::NearestToCentroid) {
    return cloud.select(filters::detail::nearest_to_centroids(cloud, groups));
  }
  return filters::detail::average_groups(cloud, groups);
}

std::vector<std::size_t> voxel_downsample_indices(const PointCloud& cloud,
                                                  const VoxelGridOptions& options) {
  const VoxelHashGrid grid = make_grid(cloud, options);
  std::vector<std::uint32_t> storage;
  const filters::detail::PointGroups groups = filters::detail::groups_from_rows(
      grid.order(), grid.offsets(), options.min_points_per_voxel, storage);
  return filters::detail::nearest_to_centroids(cloud, groups);
}

}  // namespace cloudforge
