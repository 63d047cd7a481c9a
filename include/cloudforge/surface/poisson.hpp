#pragma once
// Screened Poisson surface reconstruction (Kazhdan & Hoppe, ACM ToG 2013): the indicator
// function chi whose gradient best matches the oriented samples' normal field, screened toward
// the iso value at the samples, solved on an adaptive octree with trilinear (degree-1 B-spline,
// corner-based) finite elements, coarse to fine (cascadic multigrid: conjugate gradients per
// depth, the coarser solution as the finer depth's start and boundary values). The surface is
// extracted at the finest depth wherever it runs (marching tetrahedra on one uniform lattice),
// so it has no cracks between depths: on a closed input every edge is shared by two faces.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct PoissonOptions {
  int depth = 8;       // finest octree depth: a cube of 2^depth cells per side, in [1, 16]
  int full_depth = 5;  // the coarsest depth solved, a complete grid (deeper: adaptive), [1, depth]
  double screening = 4;  // alpha, >= 0: weight pulling chi to 0 at the samples (x 2^depth)
  double scale = 1.1;    // the octree's cube / the samples' largest extent, in [1, 4]
  // [0, 64]: an adaptive depth refines a cell only where its parent holds at least this many
  // samples; sparser regions keep the coarser depth's smoother solution (noise is not fitted).
  double min_samples_to_refine = 3;
  int band = 2;  // cells kept around the sample cells at each adaptive depth, [1, 4]
  std::size_t max_iterations = 60;  // conjugate-gradient iterations per depth (>= 1)
  double tolerance = 1e-4;          // per depth: stop once |residual| <= tolerance |rhs|, in (0, 1)
  // [0, 1): vertices whose density is below trim * the median vertex density are dropped with
  // their faces (no surface bridged over holes); 0 = keep the closed surface.
  double trim = 0;
  // Refuse (InvalidArgument with the estimate) when estimate_poisson_memory exceeds this.
  std::uint64_t max_memory_bytes = 8ULL << 30;
};

struct PoissonSeconds {
  double octree = 0;   // normalising, sorting, levels
  double solve = 0;    // right-hand sides and conjugate gradients over all depths
  double extract = 0;  // iso value, iso-surface, density, trimming, normals
};

struct PoissonResult {
  // Faces counter-clockwise seen from outside (along the normals); vertex_normals from the
  // faces (estimate_vertex_normals); vertex_extra "density" (float32, samples per square metre
  // at depth - 2, trilinear kernel: near 0 over holes).
  TriangleMesh mesh;
  std::vector<std::size_t> nodes_per_depth;  // index = depth: octree cells kept there (0 above)
  std::vector<double> residuals;             // index = depth: |residual| / |rhs| after its solve
  std::vector<std::size_t> iterations;       // index = depth: conjugate-gradient iterations
  double iso_value = 0;                      // mean of chi at the samples (unit weights)
  std::size_t samples = 0;                   // points used (finite, with a finite non-zero normal)
  std::size_t skipped = 0;        // points skipped (non-finite point or normal, zero normal)
  std::size_t trimmed_faces = 0;  // faces removed by trim
  // Share of sampled neighbour pairs whose normals point more than 90 degrees apart (as
  // BallPivotingResult::flipped_normals): above kInconsistentNormals the normals are not
  // consistently oriented, and the surface has sheets and bubbles (orient them first).
  double flipped_normals = 0;
  PoissonSeconds seconds;
};

// Peak bytes a reconstruction of `cloud_size` points with these options is expected to use
// (points, octree levels, solver vectors, the output at the finest depth), from a model of a
// surface spanning the octree's cube; an upper estimate for ordinary scans. Options as
// poisson_reconstruction validates them (InvalidArgument).
std::uint64_t estimate_poisson_memory(std::size_t cloud_size, const PoissonOptions& options = {});

// The surface of `cloud`, which needs outward normals (features.normals, `cloudforge normals`:
// any length, normalised; zero = skipped). Points or normals that are not finite are skipped.
// Parallel, the same mesh whatever the thread count. InvalidArgument for missing normals, fewer
// than 3 usable points, an option out of range, or an estimate above max_memory_bytes (saying
// both).
PoissonResult poisson_reconstruction(const PointCloud& cloud, const PoissonOptions& options = {},
                                     const Progress& progress = {});

}  // namespace cloudforge
