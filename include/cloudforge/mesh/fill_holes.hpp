#pragma once
// Small-hole filling: border loops of at most a given number of edges are closed with triangles
// that keep the mesh's orientation, no new vertices (scanner drop-outs, gaps a reconstruction
// left). Larger loops (the real border of an open scan) stay open.
#include <cstddef>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct FillHolesOptions {
  std::size_t max_edges = 30;  // loops with more border edges are left open (>= 3)
};

struct FillHolesResult {
  TriangleMesh mesh;       // the input with the new faces appended (their UVs zero)
  std::size_t filled = 0;  // loops closed
  // Loops longer than max_edges, through a non-manifold vertex, or that no ear clipping closes
  // without repeating an edge the mesh has.
  std::size_t left_open = 0;
  std::size_t faces_added = 0;
};

// A border edge is a directed edge a -> b of a face with no face using b -> a. Loops are followed
// edge to edge; a loop through a vertex with two outgoing border edges is left open (ambiguous).
// Each loop is closed by ear clipping in 3D, the sharpest ear first (ties to the lower vertex),
// so the new faces use the reversed border edges and never an edge the mesh already has: the
// result stays edge-manifold and consistently oriented.
// InvalidArgument for max_edges < 3, an index out of range or a non-finite vertex.
// Deterministic; O(faces + sum of loop length^2).
FillHolesResult fill_small_holes(const TriangleMesh& mesh, const FillHolesOptions& options = {});

}  // namespace cloudforge
