#pragma once
// Boundary points by the angle criterion (as PCL's BoundaryEstimation): a point is on the border
// of a surface when its neighbours, seen in its tangent plane, leave a large angular gap.
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/search/neighborhood.hpp"

namespace cloudforge {

struct BoundaryOptions {
  Neighborhood neighborhood = Neighborhood::knn(30);  // points examined around each query
  double angle_threshold = std::numbers::pi / 2;  // radians, in (0, 2 pi); a larger gap is a border
};

struct BoundaryResult {
  std::vector<std::uint8_t> boundary;  // 1 on a border, else 0 (0 also for invalid points)
  std::size_t boundary_count = 0;
  std::size_t invalid = 0;  // points without a finite position and normal
};

// For each point: the directions to its neighbours (those at the query's own position skipped)
// as angles in the tangent plane of its normal, sorted; the largest gap between consecutive
// angles, the wrap-around included, above angle_threshold marks a border. A point whose
// neighbours are all coincident with it is not a border. Parallel, deterministic; O(n k log k).
// Throws InvalidArgument without normals, for a bad neighbourhood or threshold; Cancelled.
BoundaryResult estimate_boundary(const PointCloud& cloud, const BoundaryOptions& options = {},
                                 const Progress& progress = {});

// estimate_boundary, stored as the extra field "boundary" (uint8). Returns the result (its array
// also kept).
BoundaryResult add_boundary(PointCloud& cloud, const BoundaryOptions& options = {},
                            const Progress& progress = {});

}  // namespace cloudforge
