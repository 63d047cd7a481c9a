#pragma once
// Per-vertex colours for a mesh reconstructed from a coloured cloud (Poisson, ball pivoting
// output has none): each vertex takes the distance-weighted colour of its nearest cloud points.
#include <cstddef>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct ColorTransferOptions {
  std::size_t k = 8;        // cloud points blended per vertex, >= 1
  double max_distance = 0;  // metres; vertices farther from every point keep `fallback`; 0 = any
  Rgb8 fallback{128, 128, 128};
};

struct ColorTransferResult {
  std::size_t colored = 0;  // vertices given a colour from the cloud
  std::size_t too_far = 0;  // vertices beyond max_distance (given the fallback)
};

// Sets mesh.vertex_colors from `cloud`'s colours: weights 1 / (d + s) over the k nearest points,
// s = a tenth of the nearest distance's median over the vertices, so a vertex on a point takes
// nearly its colour without a division by zero. Throws InvalidArgument for a cloud without
// colours or finite points, or bad options. Deterministic; O(V k log n), parallel.
ColorTransferResult transfer_vertex_colors(TriangleMesh& mesh, const PointCloud& cloud,
                                           const ColorTransferOptions& options = {});

}  // namespace cloudforge
