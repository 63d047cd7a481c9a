#pragma once
// Mesh smoothing with the umbrella (uniform) Laplacian: Taubin's lambda/mu filter (1995), which
// removes noise without the shrinking of plain Laplacian smoothing, and the plain one.
#include <cstddef>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct TaubinOptions {
  double lambda = 0.5;          // (0, 1]: the shrinking step, x += lambda * L(x)
  double mu = -0.53;            // [-1, 0]: the inflating step (|mu| > lambda); 0 = Laplacian only
  std::size_t iterations = 10;  // lambda and mu steps each
  bool pin_boundary = false;    // vertices on open borders stay where they are
};

// Each step moves every vertex towards (lambda) or away from (mu) the mean of its edge
// neighbours; isolated vertices stay. Normals are recomputed when the mesh has them; topology,
// colours and extra fields are kept. Throws InvalidArgument for options out of range, an index out
// of range or a non-finite vertex. Deterministic whatever the thread count; O(iterations * n).
TriangleMesh smooth_taubin(const TriangleMesh& mesh, const TaubinOptions& options = {});

// Plain Laplacian smoothing: smooth_taubin with mu = 0 (shrinks closed surfaces).
TriangleMesh smooth_laplacian(const TriangleMesh& mesh, double lambda, std::size_t iterations,
                              bool pin_boundary = false);

}  // namespace cloudforge
