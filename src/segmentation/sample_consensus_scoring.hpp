#pragma once
// Private to segmentation/: scoring hypotheses on every point, in parallel over fixed point
// blocks whose partial scores are combined in block order, so a score has the same bits whatever
// the thread count; and the inlier lists of one model.
#include <cstddef>
#include <span>
#include <vector>

#include "cloudforge/segmentation/sample_consensus.hpp"
#include "segmentation/sac_models.hpp"

namespace cloudforge::segmentation::detail {

struct ScoreRule {
  SacMethod method = SacMethod::Ransac;
  double threshold = 0;        // inlier distance
  double sigma = 0;            // MLESAC: the inliers' Gaussian spread (threshold / 2)
  double outlier_density = 0;  // MLESAC: 1 / the distance range an outlier spreads over
};

struct Score {
  std::size_t inliers = 0;  // points within the threshold
  double cost = 0;          // MSAC: sum min(d^2, t^2); MLESAC: -log likelihood; RANSAC: 0
};

// True when a beats b under the rule (ties go to b, the earlier hypothesis).
bool better(const ScoreRule& rule, const Score& a, const Score& b);

// The score of each model on all points. O(models * points), parallel, deterministic.
std::vector<Score> score_models(const ModelSpec& spec, const ScoreRule& rule,
                                const SacPoints& points, std::span<const Coefficients> models);

// Indices (into points, ascending) within `threshold` of the model. O(points), parallel.
std::vector<std::size_t> inliers_of(const ModelSpec& spec, const SacPoints& points,
                                    const Coefficients& model, double threshold);

}  // namespace cloudforge::segmentation::detail
