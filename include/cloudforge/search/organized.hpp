#pragma once
// Neighbourhoods of an organized cloud (height > 1) by pixel window: no tree to build, the image
// layout is the index. Optionally limited to a 3D radius.
#include <cstddef>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge {

struct OrganizedNeighborhood {
  std::size_t half_window = 1;  // pixels; the window is (2 * half_window + 1) pixels square
  float radius = 0;             // metres; 0 = no 3D limit, else only points within it (inclusive)

  // Throws InvalidArgument("radius") unless radius is finite and >= 0.
  void validate() const;
};

// The valid (finite) points in the pixel window centred on point `index` (row-major: row =
// index / width), clipped at the image border, within hood.radius when it is set; nearest first,
// ties by index, the query point itself first (distance 0). An invalid (NaN) query pixel has no
// neighbours. O(window area). Throws InvalidArgument for an unorganized cloud (height <= 1), a
// width * height that does not match the point count, or an index out of range.
void organized_neighbors(const PointCloud& cloud, std::size_t index,
                         const OrganizedNeighborhood& hood, std::vector<Neighbor>& out);

// The neighbourhood of every point, in parallel; deterministic. Same throws.
NeighborLists organized_neighbors_all(const PointCloud& cloud, const OrganizedNeighborhood& hood);

}  // namespace cloudforge
