#pragma once
// Cutting a reconstructed mesh back to where its points are: Poisson's closed surface, even
// density-trimmed, keeps lips that curl past the data's open borders; a face whose corners are
// far from every input point is such invented surface.
#include <cstddef>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct TrimToPointsOptions {
  double max_distance = 0.05;  // metres, > 0: a corner farther from every point is invented
  int min_near_corners = 3;    // corners of a kept face within max_distance, 1 to 3
};

struct TrimToPointsResult {
  TriangleMesh mesh;  // the faces kept and the vertices they use, attributes carried
  std::size_t removed_faces = 0;
};

// Keeps the faces with at least min_near_corners corners within max_distance of a finite point
// of `cloud`. UVs and per-vertex attributes are carried. Throws
// InvalidArgument for bad options, a cloud without finite points or an invalid mesh.
// Deterministic; O(V log n), parallel.
TrimToPointsResult trim_to_points(const TriangleMesh& mesh, const PointCloud& cloud,
                                  const TrimToPointsOptions& options = {});

}  // namespace cloudforge
