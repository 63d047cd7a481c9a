#pragma once
// One ICP iteration's pieces: correspondences with their rejections, and the step of each metric.
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/registration/icp.hpp"
#include "registration/icp_cloud.hpp"

namespace cloudforge::registration::detail {

// Kept pairs: source index, target index, distance (metres) under the current transform.
struct Pairs {
  std::vector<std::size_t> source, target;
  std::vector<double> distance;
  std::size_t size() const { return source.size(); }
};

Pairs correspond(const IcpCloud& source, const SimilarityTransform& t, const IcpCloud& target,
                 double max_distance, const IcpOptions& options);

// The next transform from the current one and the kept pairs; `kernel_scale` > 0 when a robust
// kernel applies. Throws InvalidArgument when the pairs cannot fix a transform.
SimilarityTransform icp_step(const IcpCloud& source, const IcpCloud& target,
                             const SimilarityTransform& current, const Pairs& pairs,
                             const IcpOptions& options, double kernel_scale);

// The residual a robust kernel weighs for each pair under `t` (metres for every metric).
std::vector<double> pair_residuals(const IcpCloud& source, const IcpCloud& target,
                                   const SimilarityTransform& t, const Pairs& pairs,
                                   const IcpOptions& options);

// Unconstrained directions of the point-to-plane Hessian of the pairs (target normals needed),
// rotations scaled by `radius`; `relative` is the eigenvalue threshold against the largest.
std::vector<Vector6d> unconstrained_directions(const IcpCloud& source, const IcpCloud& target,
                                               const SimilarityTransform& t, const Pairs& pairs,
                                               double radius, double relative = 1e-6);

}  // namespace cloudforge::registration::detail
