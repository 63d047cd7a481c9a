#pragma once
// A similarity (or rigid) transform from given point pairs of which many may be wrong: RANSAC on
// minimal 3-pair Umeyama samples, refitted on the inliers. The photogrammetry merge aligns models
// with it (their scales differ).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/transform.hpp"

namespace cloudforge {

struct SimilarityRansacOptions {
  double inlier_threshold = 0.01;      // metres, in the target's units (finite, > 0)
  std::size_t max_iterations = 10000;  // samples drawn at most (> 0)
  double confidence = 0.999;  // (0, 1): stop once 3 inlier pairs were drawn with this probability
  std::uint64_t seed = 1;     // the same seed gives the same result, whatever the thread count
  bool with_scale = true;     // false: a rigid transform
};

struct SimilarityRansacResult {
  SimilarityTransform transform;  // target ~ scale * R * source + t
  std::vector<bool> inliers;      // per pair: |target - transform(source)| <= inlier_threshold
  std::size_t inlier_count = 0;
  double rms = 0;  // metres, RMS residual of the inliers
  std::size_t iterations = 0;
  bool valid = false;  // false: no sample gave a transform with 3 inliers (transform identity)
};

// Best sample by inlier count, then lower RMS, then lower iteration; refitted on its inliers
// until the set stops changing. Non-finite pairs are never inliers. Deterministic whatever the
// thread count. InvalidArgument when the sizes differ, fewer than 3 finite pairs, or bad options.
// O(iterations * n).
SimilarityRansacResult estimate_similarity_ransac(std::span<const Eigen::Vector3f> source,
                                                  std::span<const Eigen::Vector3f> target,
                                                  const SimilarityRansacOptions& options = {});

}  // namespace cloudforge
