#pragma once
// Iso-surface extraction from a ScalarGrid. The method is marching tetrahedra on the Kuhn
// (Freudenthal) split of every cube into six tetrahedra around its main diagonal: neighbouring
// cubes split their shared faces along the same diagonal, so the tetrahedra form one simplicial
// complex, the sampled function is linear on each of them, and its iso-surface is a single
// piecewise-linear surface: no cracks and no ambiguous cases, with the triangle tables derived
// from the tetrahedra's geometry rather than typed in. The price is about twice the triangles of
// classic marching cubes, with vertices also on the face and body diagonals of the cubes.
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/surface/scalar_grid.hpp"

namespace cloudforge {

// The surface value == iso of `grid`: one vertex per crossed edge of the tetrahedral grid (at the
// linear interpolation of its two samples, shared by every face around that edge), faces
// counter-clockwise seen from the side of larger values (so for a signed distance, negative
// inside, the normals point out). A sample exactly at iso counts as above it; a tetrahedron with
// an unknown sample gives no faces. The surface is closed wherever it stays clear of the grid's
// border and of unknown samples; it is open there (pad the grid with values above iso to close
// it). Vertex normals are left empty
// (estimate_vertex_normals). Throws InvalidArgument for a non-finite iso, an invalid grid
// (ScalarGrid::validate) or more vertices than 32-bit indices address. O(samples), parallel
// over z slices, the same mesh whatever the thread count.
TriangleMesh marching_cubes(const ScalarGrid& grid, double iso = 0);

}  // namespace cloudforge
