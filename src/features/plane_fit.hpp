#pragma once
// Private to features/: the PCA plane fit of one neighbourhood and its robust re-fit.
#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "cloudforge/search/neighborhood.hpp"

namespace cloudforge::features::detail {

// Fit of one neighbourhood (shared by normals.cpp and normals_refine.cpp).
struct PlaneFit {
  Eigen::Vector3f normal;       // NaN when degenerate
  float curvature;              // NaN when degenerate
  Eigen::Vector3d eigenvalues;  // ascending
  bool ok;
};
// Fits a plane to points[indices]; needs >= 3 points that are neither coincident nor collinear.
PlaneFit fit_plane(std::span<const Eigen::Vector3f> points, std::span<const Neighbor> neighbors);
// The robust re-fit of NormalOptions::refine_iterations, from `fit` of the point `at`; returns
// `fit` unchanged when it is degenerate or a weighted fit is.
PlaneFit refine_plane(std::span<const Eigen::Vector3f> points, std::span<const Neighbor> neighbors,
                      const Eigen::Vector3f& at, const PlaneFit& fit, std::size_t iterations);

}  // namespace cloudforge::features::detail
