#pragma once
// Adaptive octree sampling: subdivide an octree cell while its local complexity exceeds tau, down
// to min_cell_size; keep one representative per leaf (its centroid, every attribute averaged
// exactly like VoxelMode::Centroid). The complexity is the lambda3 / (lambda2 - lambda1)
// by default (lambda1 <= lambda2 <= lambda3: eigenvalues of the covariance of the cell's points,
// computed in double).
//
// What that formula measures (checked in tests/filters/test_adaptive_octree.cpp): it is the
// inverse of the "planarity" (lambda2 - lambda1) / lambda3 of the dimensionality features, never
// below 1. A square planar patch gives 1 (lambda1 = 0, lambda2 = lambda3); a line or a volume
// (lambda2 ~ lambda1) gives a large value; a spherical cap of half-angle theta gives about
// 1 + theta^2 / 12 (4/3 for a hemisphere). So it is not inverted: planar regions stop early and
// the sphere of a planes-plus-sphere scene is sampled ~3x denser than the planes. But it is no
// curvature measure: a planar patch that fills its cell unevenly (an a x b rectangle gives
// (a / b)^2) scores as high as a curved one, so a plane that the axis-aligned cells cut obliquely
// is refined as much as the sphere, and sampling noise in small cells splits planes too. Near
// the root, a cell holding several planes can score below tau and stop at once (set
// max_cell_size). AdaptiveCriterion::SurfaceVariation, lambda1 / (lambda1 + lambda2 +
// lambda3), is 0 on every plane whatever its orientation and about theta^2 / 24 on a cap: it
// refines curvature only (~10x denser on the sphere in the same scene).
//
// Guards: when the cell's points coincide (lambda3 <= 1e-12 of their squared spread) the
// complexity is 0 (nothing to resolve: never split); when lambda2 - lambda1 < 1e-9 * lambda3 it
// is +infinity (split). Cells with fewer than min_points points are never split.
#include <cstddef>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

enum class AdaptiveCriterion {
  Complexity,        // lambda3 / (lambda2 - lambda1), the formula; tau > 1
  SurfaceVariation,  // lambda1 / (lambda1 + lambda2 + lambda3) (Pauly et al.); 0 < tau < 1/3
};
inline constexpr NamedValue<AdaptiveCriterion> kAdaptiveCriterionNames[] = {
    {AdaptiveCriterion::Complexity, "complexity"},
    {AdaptiveCriterion::SurfaceVariation, "surface_variation"}};

struct AdaptiveOctreeOptions {
  AdaptiveCriterion criterion = AdaptiveCriterion::Complexity;  // what a cell is scored by
  double tau = 1.1;             // threshold (unitless); a cell scoring above it is split
  float min_cell_size = 0.01f;  // metres; a cell this small or smaller is never split (> 0)
  float max_cell_size = 0;      // metres; a larger cell is always split (0 = no limit)
  std::size_t min_points = 20;  // points; a cell holding fewer is never split (too few for a PCA)
};

// lambda3 / (lambda2 - lambda1) of the points at `indices`, with the guards above. O(indices).
double octree_cell_complexity(std::span<const Eigen::Vector3f> points,
                              std::span<const std::uint32_t> indices);
// lambda1 / (lambda1 + lambda2 + lambda3) of the points at `indices` (0 when they coincide).
double octree_cell_surface_variation(std::span<const Eigen::Vector3f> points,
                                     std::span<const std::uint32_t> indices);

// One point per leaf of the adaptive octree over the finite points, leaves in Morton order;
// unorganized, attributes averaged. O(n * depth), split tests of a level in parallel;
// deterministic. Throws InvalidArgument("tau") outside the criterion's range,
// ("min_cell_size") unless it is finite and > 0, ("max_cell_size") unless finite and >= 0.
PointCloud adaptive_octree_sample(const PointCloud& cloud,
                                  const AdaptiveOctreeOptions& options = {});

}  // namespace cloudforge
