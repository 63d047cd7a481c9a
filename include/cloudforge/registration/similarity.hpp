#pragma once
// The least-squares rigid or similarity transform between corresponding points (Umeyama 1991,
// "Least-squares estimation of transformation parameters between two point patterns"): the core
// of point-to-point ICP (weighted SVD) and of the similarity merge of photogrammetric models.
#include <span>

#include <Eigen/Core>

#include "cloudforge/core/transform.hpp"

namespace cloudforge {

struct SimilarityOptions {
  bool with_scale = true;  // false: the scale stays 1 (a rigid transform)
};

struct SimilarityEstimate {
  SimilarityTransform transform;  // target ~ scale * R * source + t; R a proper rotation
  double rms = 0;                 // metres, weighted RMS of |target - transform(source)|
  double weight = 0;              // the total weight the estimate rests on
};

// The transform minimising sum_i w_i |target_i - (s R source_i + t)|^2 over rotations R (det +1,
// never a reflection), translations t and, when asked, scales s > 0. `weights` is empty (all 1)
// or one finite weight >= 0 per pair. Computed in double. InvalidArgument when the sizes differ,
// a weight is negative or not finite, fewer than 3 pairs have weight > 0, or the weighted source
// points are collinear or coincident (the rotation about their line would be arbitrary).
// O(n), one 3x3 SVD.
SimilarityEstimate estimate_similarity(std::span<const Eigen::Vector3f> source,
                                       std::span<const Eigen::Vector3f> target,
                                       std::span<const double> weights = {},
                                       const SimilarityOptions& options = {});

}  // namespace cloudforge
