#pragma once
// 2.5D Delaunay triangulation for height fields (terrain, building roofs, tabletop scans): the
// Delaunay triangulation of the points projected on a plane, lifted back to the points' own 3D
// positions. Vertices are the input points (same indices), so the mesh keeps every attribute.
#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct Delaunay2d5Options {
  // The height axis (any length > 0): points are triangulated by their projection on the plane
  // perpendicular to it (+z: the xy plane). Zero = the normal of the points' least-squares plane.
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // Metres, >= 0, measured in the projection plane (so steep slopes keep their triangles):
  // triangles with a longer edge are dropped, which opens holes and concave borders that the
  // convex Delaunay triangulation bridges. 0 = keep every triangle.
  double max_edge_length = 0;
};

struct Delaunay2d5Result {
  // Vertices = the input points (non-finite ones unreferenced); triangles counter-clockwise
  // seen from the tip of `up`.
  TriangleMesh mesh;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the unit height axis used
  std::size_t long_triangles = 0;                 // dropped by max_edge_length
  // Dropped for no area in the projection: their height is below 4 float roundings of the
  // largest coordinate (slivers along straight borders).
  std::size_t degenerate_triangles = 0;
  // Finite points no triangle touches: points at the same projected position as another (the
  // first one is used) or whose triangles were all dropped.
  std::size_t unused = 0;
  std::size_t skipped = 0;  // non-finite points
};

// InvalidArgument("up", "max_edge_length") for bad options, ("points") for fewer than 3 finite
// points or points whose projection spans no area (all on one line, or one position).
// Deterministic; O(n log n).
Delaunay2d5Result delaunay_2d5(std::span<const Eigen::Vector3f> points,
                               const Delaunay2d5Options& options = {});
// As above, the mesh carrying the cloud's normals, colours and extra fields.
Delaunay2d5Result delaunay_2d5(const PointCloud& cloud, const Delaunay2d5Options& options = {});

}  // namespace cloudforge
