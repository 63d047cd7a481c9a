#pragma once
// Repairs what scanners, reconstructions and file conversions leave in a mesh: duplicate
// vertices, degenerate and duplicate faces, unused vertices; reports what it cannot repair (edges
// and vertices where the surface is not a manifold).
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct CleanMeshOptions {
  // Metres, >= 0: vertices this close are merged into the lowest-indexed one (its normal, colour
  // and extra fields are kept); 0 = only vertices at exactly the same position.
  double merge_distance = 0;
  bool remove_degenerate_faces = true;  // faces with a repeated corner or zero area
  bool remove_duplicate_faces = true;   // faces on the same three vertices (either winding)
};

struct CleanMeshResult {
  TriangleMesh mesh;  // the faces kept in input order, the vertices they use in input order
  std::size_t merged_vertices = 0;        // vertices merged into another one
  std::size_t degenerate_faces = 0;       // removed
  std::size_t duplicate_faces = 0;        // removed
  std::size_t unreferenced_vertices = 0;  // removed (after merging), non-finite ones included
  // Of the cleaned mesh: edges shared by more than two faces (smaller index first, ascending),
  // and vertices whose faces form more than one fan (ascending).
  std::vector<std::array<std::uint32_t, 2>> non_manifold_edges;
  std::vector<std::uint32_t> non_manifold_vertices;
};

// Merges, then removes, then reports, in that order. Faces with a non-finite corner are
// degenerate. Throws InvalidArgument for an index out of range, a mis-sized attribute array or a
// negative or non-finite merge_distance. UVs are kept. Deterministic; O(n log n).
CleanMeshResult clean_mesh(const TriangleMesh& mesh, const CleanMeshOptions& options = {});

}  // namespace cloudforge
