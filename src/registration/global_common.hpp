#pragma once
// What the global searches share: input checks, the usable feature matches, and the score of a
// transform over the whole source (inliers within a distance, found by a kd-tree of the target).
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/features/histograms.hpp"
#include "cloudforge/registration/feature_matching.hpp"
#include "cloudforge/registration/global.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge::registration::detail {

// The finite points of `cloud`; InvalidArgument naming `which` when fewer than 3.
std::vector<Eigen::Vector3f> finite_points_of(const PointCloud& cloud, const std::string& which);

// InvalidArgument unless `features` holds one histogram per point of `cloud`.
void check_features(const PointCloud& cloud, const FeatureHistograms& features,
                    const std::string& which);

// InvalidArgument unless d is a finite distance > 0.
void check_distance(double d, const std::string& which);

// Feature matches whose two points are finite; InvalidArgument when fewer than 3 are left.
std::vector<FeatureCorrespondence> usable_matches(const PointCloud& source,
                                                  const PointCloud& target,
                                                  const FeatureHistograms& source_features,
                                                  const FeatureHistograms& target_features,
                                                  bool mutual);

struct Score {
  std::size_t inliers = 0;
  double rmse = 0;
  bool complete = false;  // false: stopped once fewer than the bound could still be reached
};

// Inliers of `t` over `source` (points within max_distance of their nearest target point).
// Stops early, incomplete, as soon as `bound` inliers can no longer be reached.
Score score_transform(std::span<const Eigen::Vector3f> source, const KdTree& target,
                      const SimilarityTransform& t, double max_distance, std::size_t bound = 0);

// `t` refined by point-to-point ICP at max_distance, then at half of it (`iterations` steps at
// most each; 0 = unchanged). A stage that keeps fewer than 3 pairs is dropped.
SimilarityTransform polish(std::span<const Eigen::Vector3f> source,
                           std::span<const Eigen::Vector3f> target, const SimilarityTransform& t,
                           double max_distance, std::size_t iterations);

// The result of `t` scored over the source (not valid when fewer than 3 inliers).
GlobalResult finish(std::span<const Eigen::Vector3f> source, const KdTree& target,
                    const SimilarityTransform& t, double max_distance);

}  // namespace cloudforge::registration::detail
