#pragma once
// Mesh decimation by quadric edge collapse (Garland and Heckbert 1997): the cheapest edge under
// the summed squared distances to the planes of the original faces around it is collapsed to the
// point that minimises them, until a target face count is reached.
#include <cstddef>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct QuadricSimplifyOptions {
  std::size_t target_faces = 0;  // faces to keep; 0 = target_ratio of the input's faces
  double target_ratio = 0.5;     // (0, 1]: the share of faces kept when target_faces is 0
  // >= 0: weight of the planes through each boundary edge, perpendicular to its face, relative to
  // the face planes (per squared edge length); holds open borders in place. 0 = off.
  double boundary_weight = 100;
  // Degrees in (0, 180]: a collapse that turns the normal of a face around it by more than this
  // is refused (90 = only flips).
  double max_normal_change_deg = 60;
  // [0, 1): a collapse that leaves a face around it below this quality (4 sqrt(3) area / sum of
  // squared edge lengths; 1 = equilateral) and worse than before is refused.
  double min_triangle_quality = 0.02;
};

struct QuadricSimplifyResult {
  TriangleMesh mesh;            // vertex normals, colours and extra fields interpolated; no UVs
  std::size_t collapses = 0;    // edges collapsed
  std::size_t rejected = 0;     // candidate collapses refused (manifold, boundary, flip checks)
  bool target_reached = false;  // false: no acceptable collapse was left before the target
};

// Collapses edges, cheapest first (costs compared as floats, ties by queue order: the result
// depends only on the input), each to the minimiser of its two vertices' summed quadrics, or the
// best of the endpoints and the midpoint where that is not unique (planar and cylindrical
// regions) or lies farther than the edge's length from it; an endpoint wins unless the other
// place is clearly cheaper, so corners stay exactly where they were.
// Collapses are refused when they break the link condition (the mesh stays manifold: no edge
// shared by more than two faces), join two boundaries through the inside, flip or nearly
// degenerate a face (the options above), or would leave a closed part with fewer than 4 faces.
// Vertices on edges with more than two faces are never moved. Faces whose corners repeat are
// dropped first. Throws InvalidArgument for a mesh without triangles, with a non-finite vertex or
// an index out of range, and for options out of range. Deterministic; O(n log n).
QuadricSimplifyResult simplify_quadric(const TriangleMesh& mesh,
                                       const QuadricSimplifyOptions& options = {});

}  // namespace cloudforge
