#pragma once
// Points drawn uniformly over a mesh's surface: ground-truth clouds with exact normals, and the
// mesh side of cloud-to-mesh comparisons (chamfer_to_mesh).
#include <cstddef>
#include <cstdint>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

// `count` points uniform over the surface: a triangle is picked with probability proportional
// to its area, then a point uniform inside it. normals: the triangle's unit winding normal
// (outward for a counter-clockwise mesh); extra "triangle" (int32): the triangle's index.
// Unorganized. Sample i depends only on (seed, i), so the cloud is the same bits whatever the
// thread count. Zero-area triangles (and any with a non-finite corner) are never picked. Throws
// InvalidArgument for a mesh that fails TriangleMesh::validate() or, when count > 0, has no area.
// O(triangles + count log triangles), parallel.
PointCloud sample_mesh_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed);

}  // namespace cloudforge
