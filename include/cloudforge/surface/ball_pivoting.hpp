#pragma once
// Ball pivoting (Bernardini et al., IEEE TVCG 1999): a ball of radius r rolls over an oriented
// cloud; every three points it rests on without another point inside become a triangle. Several
// radii, smallest first, close the gaps the smaller balls fall through. Vertices are the input
// points (same indices), so the mesh keeps every point's attributes.
#include <cstddef>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

struct BallPivotingOptions {
  // Metres, increasing, each > 0; empty = auto_balls radii s, 2 s, 4 s, ... for the cloud's
  // mean spacing s (the mean distance to the nearest neighbour, from up to 10000 points).
  std::vector<double> radii;
  std::size_t auto_balls = 3;  // in [1, 12]
  // A triangle's normal must agree with each corner's normal by at least this cosine, so the
  // ball never rolls onto the back of a thin sheet.
  double min_normal_cos = 0.0;
};

inline constexpr double kInconsistentNormals = 0.1;

struct BallPivotingResult {
  TriangleMesh mesh;          // vertices = the cloud's points (non-finite ones unreferenced)
  std::vector<double> radii;  // the radii used, metres
  std::size_t seeds = 0;      // seed triangles found (one per connected patch and radius)
  std::size_t unused = 0;     // finite points no triangle touches
  std::size_t boundary = 0;   // edges with one triangle at the end (holes, borders)
  // Share of sampled neighbour pairs whose normals point more than 90 degrees apart: near 0 when
  // the normals are consistently oriented; above kInconsistentNormals they are not (orient them
  // first: features.normals with an orientation), and the mesh has holes and flipped patches.
  double flipped_normals = 0;
};

// Triangulates `cloud`, which needs unit normals (features.normals, `cloudforge normals`; the
// ball rolls on their side). Deterministic and sequential; O(n k) for k points within a ball.
// InvalidArgument for missing normals, radii not increasing or not > 0, or fewer than 3 finite
// points.
BallPivotingResult ball_pivoting(const PointCloud& cloud, const BallPivotingOptions& options = {},
                                 const Progress& progress = {});

}  // namespace cloudforge
