#pragma once
// Principal curvatures and directions from the variation of the normals around each point.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/search/neighborhood.hpp"

namespace cloudforge {

struct PrincipalCurvatureOptions {
  Neighborhood neighborhood = Neighborhood::knn(30);  // points used around each query
};

struct PrincipalCurvatures {
  std::vector<float> k1, k2;                // 1/m, k1 >= k2; NaN where undefined
  std::vector<Eigen::Vector3f> direction1;  // unit tangent of k1 (k2's is normal x direction1)
  std::size_t invalid = 0;                  // points left NaN
};

// Least-squares shape operator S (2x2, symmetric) in each point's tangent plane, from
// S (P (p_j - p)) = P (n_j - n) over the neighbours (P: projection on the tangent plane, each n_j
// first flipped to agree with n). k1, k2 are S's eigenvalues: unlike PCL's PrincipalCurvatures
// (variances of projected normals) they are true curvatures in 1/m; with outward normals a
// convex surface has k > 0 (a sphere of radius R: k1 = k2 = 1/R). Needs 2 neighbours that span
// the tangent plane. Parallel, deterministic, O(n k). Throws InvalidArgument without normals or
// for a bad neighbourhood; Cancelled.
PrincipalCurvatures estimate_principal_curvatures(const PointCloud& cloud,
                                                  const PrincipalCurvatureOptions& options = {},
                                                  const Progress& progress = {});

// estimate_principal_curvatures, stored as extra fields "k1", "k2" (float32) and "k1_direction"
// (float32, count 3). Returns the result (its arrays also kept).
PrincipalCurvatures add_principal_curvatures(PointCloud& cloud,
                                             const PrincipalCurvatureOptions& options = {},
                                             const Progress& progress = {});

}  // namespace cloudforge
