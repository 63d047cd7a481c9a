#include "registration/global_common.hpp"

#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/registration/icp.hpp"

namespace cloudforge::registration::detail {

std::vector<Eigen::Vector3f> finite_points_of(const PointCloud& cloud, const std::string& which) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : cloud.points) {
    if (is_finite(p)) out.push_back(p);
  }
  if (out.size() < 3) {
    throw InvalidArgument(which,
                          "needs at least 3 finite points, has " + std::to_string(out.size()));
  }
  return out;
}

void check_features(const PointCloud& cloud, const FeatureHistograms& features,
                    const std::string& which) {
  const std::size_t count = features.bins == 0 ? 0 : features.values.size() / features.bins;
  if (features.bins == 0 || count * features.bins != features.values.size() ||
      count != cloud.size()) {
    throw InvalidArgument(which, "has " + std::to_string(count) + " histograms for " +
                                     std::to_string(cloud.size()) + " points");
  }
}

void check_distance(double d, const std::string& which) {
  if (!(d > 0) || !std::isfinite(d)) {
    throw InvalidArgument(which, "must be a finite distance > 0 metres");
  }
}

std::vector<FeatureCorrespondence> usable_matches(const PointCloud& source,
                                                  const PointCloud& target,
                                                  const FeatureHistograms& source_features,
                                                  const FeatureHistograms& target_features,
                                                  bool mutual) {
  check_features(source, source_features, "source_features");
  check_features(target, target_features, "target_features");
  std::vector<FeatureCorrespondence> out;
  for (const auto& m : match_features(source_features, target_features, {.mutual = mutual})) {
    if (is_finite(source.points[m.source]) && is_finite(target.points[m.target])) {
      out.push_back(m);
    }
  }
  if (out.size() < 3) {
    throw InvalidArgument("correspondences", "only " + std::to_string(out.size()) +
                                                 " feature matches between finite points (at "
                                                 "least 3 needed)");
  }
  return out;
}

Score score_transform(std::span<const Eigen::Vector3f> source, const KdTree& target,
                      const SimilarityTransform& t, double max_distance, std::size_t bound) {
  thread_local std::vector<Neighbor> nearest;
  const double max2 = max_distance * max_distance;
  Score s;
  double sum = 0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    if (s.inliers + (source.size() - i) < bound) return s;  // cannot reach the bound any more
    nearest.clear();
    target.knn(t.apply(source[i].cast<double>()).cast<float>(), 1, nearest);
    if (nearest.empty() || !(nearest[0].squared_distance <= max2)) continue;
    ++s.inliers;
    sum += nearest[0].squared_distance;
  }
  s.rmse = s.inliers == 0 ? 0 : std::sqrt(sum / static_cast<double>(s.inliers));
  s.complete = true;
  return s;
}

SimilarityTransform polish(std::span<const Eigen::Vector3f> source,
                           std::span<const Eigen::Vector3f> target, const SimilarityTransform& t,
                           double max_distance, std::size_t iterations) {
  if (iterations == 0) return t;
  PointCloud from, to;
  from.points.assign(source.begin(), source.end());
  to.points.assign(target.begin(), target.end());
  SimilarityTransform out = t;
  // At the inlier distance, then at half of it: the wide stage gathers the overlap, the narrow one
  // lets go of the pairs across its border, which bias the wide one on partial overlap by degrees.
  for (const double d : {max_distance, max_distance / 2}) {
    const IcpResult r = estimate_icp(
        from, to, {.initial = out, .max_correspondence_distance = d, .max_iterations = iterations});
    if (r.correspondences < 3) break;
    out = r.transform;
  }
  return out;
}

GlobalResult finish(std::span<const Eigen::Vector3f> source, const KdTree& target,
                    const SimilarityTransform& t, double max_distance) {
  const Score s = score_transform(source, target, t, max_distance);
  GlobalResult r;
  r.transform = t;
  r.inliers = s.inliers;
  r.inlier_rmse = s.rmse;
  r.fitness = static_cast<double>(s.inliers) / static_cast<double>(source.size());
  r.valid = s.inliers >= 3;
  return r;
}

}  // namespace cloudforge::registration::detail
