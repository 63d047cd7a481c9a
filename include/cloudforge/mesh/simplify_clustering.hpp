#pragma once
// Fast decimation by vertex clustering (Rossignac and Borrel 1993; Lindstrom 2000): vertices in
// the same voxel merge into one representative placed by the cell's summed face quadrics.
#include <cstddef>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct VertexClusteringOptions {
  double voxel_size = 0.01;  // metres (> 0): edge of the cubic cells, lattice anchored at 0
};

struct VertexClusteringResult {
  TriangleMesh mesh;              // attributes averaged per cell; no UVs
  std::size_t clusters = 0;       // occupied cells (= vertices before unused ones are dropped)
  std::size_t faces_removed = 0;  // collapsed (corners in fewer than three cells) or duplicate
};

// Each occupied cell's vertex goes to the minimiser of the quadrics of the faces around its
// vertices nearest their centroid (a pseudo-inverse: on the crease or plane where it is not
// unique), or to the centroid where that lies outside the cell. Faces whose
// corners fall in fewer than three cells, and repeats of a face, are dropped. Throws
// InvalidArgument for a bad voxel_size, a mesh without triangles, a non-finite vertex or an index
// out of range. Deterministic; O(n log n). Topology may change (the result need not be manifold).
VertexClusteringResult simplify_vertex_clustering(const TriangleMesh& mesh,
                                                  const VertexClusteringOptions& options);

}  // namespace cloudforge
