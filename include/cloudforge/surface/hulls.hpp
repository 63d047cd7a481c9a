#pragma once
// Convex and alpha (concave) hulls with Qhull, in space or of points on a plane. A 3D hull is a
// closed (alpha: possibly non-manifold) triangle mesh over the hull's points; a 2D hull is the
// region of the points projected on a plane, triangulated, with its boundary polygons.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct ConvexHullOptions {
  // 3: the hull in space; 2: the hull of the points projected on a plane (PCL ConvexHull's
  // setDimension(2)), for planar or nearly planar input.
  int dimension = 3;
  // Dimension 2: the plane's normal (any length > 0); zero = the points' least-squares plane.
  Eigen::Vector3d plane_normal = Eigen::Vector3d::Zero();
};

struct AlphaHullOptions {
  // Metres, > 0 (infinity allowed): Delaunay simplices (tetrahedra in 3D, triangles in 2D) with
  // a larger circumradius are dropped, as PCL ConcaveHull's alpha; infinity = the convex hull.
  double alpha = 0;
  int dimension = 3;  // 3 or 2, as ConvexHullOptions::dimension
  // 3D: also the Delaunay triangles of circumradius <= alpha that bound no kept tetrahedron (the
  // alpha complex's sheets, which PCL ConcaveHull outputs too): a one-layer scan has few small
  // tetrahedra but many small triangles. The mesh is then no longer closed.
  bool include_sheets = false;
  // Dimension 2: the plane's normal (any length > 0); zero = the points' least-squares plane.
  Eigen::Vector3d plane_normal = Eigen::Vector3d::Zero();
};

struct HullResult {
  // Vertices: the hull's points, in input order. 3D: the surface, counter-clockwise seen from
  // outside; 2D: the enclosed region, counter-clockwise seen from the tip of plane_normal.
  TriangleMesh mesh;
  std::vector<std::uint32_t> input_indices;  // mesh.vertices[i] is input point input_indices[i]
  // 2D: the boundary loops (indices into mesh.vertices), the region on their left: outer loops
  // counter-clockwise about plane_normal, holes clockwise. Empty in 3D.
  std::vector<std::vector<std::uint32_t>> polygons;
  Eigen::Vector3d plane_normal = Eigen::Vector3d::Zero();  // 2D: the plane's unit normal
  double area = 0;    // m^2: 3D the surface's area, 2D the region's area on the plane
  double volume = 0;  // m^3: 3D the enclosed volume (alpha: of the kept tetrahedra); 2D 0
  std::size_t delaunay_simplices = 0;  // alpha hulls: Delaunay simplices of the points
  std::size_t kept_simplices = 0;      // alpha hulls: those with circumradius <= alpha
  std::size_t skipped = 0;             // non-finite input points (ignored)
};

// The convex hull of the finite points (NaN ones skipped). InvalidArgument("dimension" or
// "plane_normal") for bad options, ("points") for fewer than 4 (3D) or 3 (2D) finite points or
// points that span no volume (3D: coplanar, collinear, coincident) or no area (2D). Qhull never
// prints or exits. Deterministic; O(n log n).
HullResult convex_hull(std::span<const Eigen::Vector3f> points,
                       const ConvexHullOptions& options = {});
HullResult convex_hull(const PointCloud& cloud, const ConvexHullOptions& options = {});

// The alpha shape of the finite points: the Delaunay simplices whose circumradius is at most
// alpha; 3D returns the boundary triangles of the kept tetrahedra (faces of one kept tetrahedron
// only; with include_sheets also the small triangles of no kept one), 2D the kept triangles and
// their boundary loops. Points no kept simplex touches are not
// vertices. A flat tetrahedron (exactly cospherical points) counts with its largest face's
// circumradius. Errors as convex_hull, plus InvalidArgument("alpha") unless alpha > 0.
HullResult alpha_hull(std::span<const Eigen::Vector3f> points, const AlphaHullOptions& options);
HullResult alpha_hull(const PointCloud& cloud, const AlphaHullOptions& options);

inline constexpr double kAlphaInfinity = std::numeric_limits<double>::infinity();

}  // namespace cloudforge
