#pragma once
// Fine registration by point-to-point ICP: nearest-neighbour correspondences (kd-tree), rejected
// beyond a distance and optionally trimmed to the closest fraction, each step solved by weighted
// SVD (estimate_similarity). The first of the ICP family; robust kernels, point-to-plane and the
// others build on the same correspondence step.
#include <cstddef>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/transform.hpp"

namespace cloudforge {

struct IcpOptions {
  SimilarityTransform initial;                // source -> target guess (identity by default)
  double max_correspondence_distance = 0.05;  // metres; pairs farther apart are rejected (> 0)
  double kept_fraction = 1.0;  // (0, 1]: trimmed ICP keeps this closest fraction of the pairs
  std::size_t max_iterations = 50;
  bool with_scale = false;  // also estimate a scale (a similarity, not a rigid transform)
  // Converged when a step moves the source by less than this (metres, the largest motion of its
  // bounding-box corners).
  double min_step = 1e-6;
};

struct IcpResult {
  SimilarityTransform transform;  // source -> target
  double fitness = 0;      // finite source points with a kept correspondence / finite source points
  double inlier_rmse = 0;  // metres, RMS distance of the kept pairs
  std::size_t correspondences = 0;
  std::size_t iterations = 0;
  bool converged = false;  // false: max_iterations ran out, or too few pairs were left
};

// Aligns `source` to `target` (points only; non-finite points ignored). The result is flagged
// (converged = false), never thrown, when it stops early; InvalidArgument for bad options or a
// cloud with fewer than 3 finite points. Deterministic whatever the thread count.
// O(iterations * n log m).
IcpResult estimate_icp(const PointCloud& source, const PointCloud& target,
                       const IcpOptions& options = {}, const Progress& progress = {});

}  // namespace cloudforge
