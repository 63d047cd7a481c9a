#pragma once
// Greedy projection triangulation (Marton, Rusu & Beetz, ICRA 2009; PCL's
// GreedyProjectionTriangulation): a mesh grows from a seed triangle along its fringe; each fringe
// point projects its nearest neighbours onto its tangent plane, drops those the mesh's edges hide,
// sorts the rest by angle and fans triangles to them within the angle limits. One pass over the
// points, no implicit surface: fast, keeps every point where it is, leaves holes where the
// sampling is too sparse for the limits. Vertices are the input points (same indices).
#include <cstddef>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct GreedyProjectionOptions {
  // Multiple of a point's nearest-neighbour distance that bounds its new edges (adapts to the
  // density), in (0, 1000]; typical 2.5 to 3 (1.5 on grids).
  double mu = 2.5;
  // Metres, > 0: the longest edge of any triangle. 0 = 3 x the cloud's mean spacing (the mean
  // distance to the nearest neighbour, from up to 10000 points).
  double search_radius = 0;
  std::size_t maximum_nearest_neighbors = 100;  // neighbours considered per point, in [3, 1000]
  // Degrees in (0, 180]: neighbours whose normals deviate more are never connected (sharp edges,
  // the two sides of a thin sheet).
  double maximum_surface_angle_deg = 45;
  double minimum_angle_deg = 10;   // of every triangle corner, degrees in [0, 60)
  double maximum_angle_deg = 120;  // of every triangle corner, degrees in (60, 180)
  // true: the normals point consistently (one side of the surface), so a neighbour whose normal
  // points the other way deviates by more than 90 degrees. false (PCL's default): only the
  // normals' lines count, and each point's normal is flipped to agree with the mesh growing
  // around it.
  bool normal_consistency = false;
  // true: each triangle is wound counter-clockwise about the sum of its corners' normals (PCL's
  // setConsistentVertexOrdering). false: the growth's own winding, consistent over each patch
  // and counter-clockwise about its seed point's normal.
  bool consistent_vertex_ordering = false;
};

struct GreedyProjectionResult {
  TriangleMesh mesh;               // vertices = the cloud's points (unused ones unreferenced)
  double search_radius = 0;        // metres, the radius used (the option or the automatic one)
  std::size_t patches = 0;         // seed triangles that started a patch
  std::size_t completed = 0;       // points whose fan of triangles closed all around them
  std::size_t boundary = 0;        // points in triangles with an open side (borders, holes)
  std::size_t free = 0;            // usable points (finite, with a normal) in no triangle
  std::size_t boundary_edges = 0;  // edges with one triangle
};

// Triangulates `cloud`, which needs normals (features.normals, `cloudforge normals`); points or
// normals that are not finite are skipped. Deterministic, the same mesh whatever the thread count
// (the neighbour search is parallel, the growth sequential); O(n k log k). InvalidArgument naming
// the option for one out of range, for missing normals, or fewer than 3 usable points.
GreedyProjectionResult greedy_projection(const PointCloud& cloud,
                                         const GreedyProjectionOptions& options = {},
                                         const Progress& progress = {});

}  // namespace cloudforge
