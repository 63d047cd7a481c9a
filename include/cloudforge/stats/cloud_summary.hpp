#pragma once
// Summary statistics of a cloud, as `cloudforge info` prints them.
#include <cstddef>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

struct CloudSummary {
  std::size_t points = 0;
  std::size_t finite = 0;    // all three coordinates finite
  std::size_t nan = 0;       // some coordinate NaN (invalid points of organized clouds)
  std::size_t infinite = 0;  // some coordinate +-inf and none NaN
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();  // finite points
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();                            // finite points
  // Mean distance from a point to its nearest neighbour, estimated over `spacing_samples`
  // evenly spaced finite points; 0 when there are fewer than two finite points.
  double mean_spacing = 0;
  std::size_t spacing_samples = 0;
};

struct SummaryOptions {
  std::size_t spacing_samples = 2000;  // points whose nearest neighbour is measured (0: skip)
};

// O(n) for the counts, bbox and centroid (deterministic ordered double sums), plus a kd-tree
// build for the spacing estimate. bbox and centroid are true coordinates (cloud.origin added).
CloudSummary summarize(const PointCloud& cloud, const SummaryOptions& options = {});
// The same over bare positions (a mesh's vertices), without building a cloud.
CloudSummary summarize(std::span<const Eigen::Vector3f> points, const SummaryOptions& options = {});

}  // namespace cloudforge
