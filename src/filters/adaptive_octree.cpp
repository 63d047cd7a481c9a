#include "cloudforge/filters/adaptive_octree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/octree.hpp"
#include "group_average.hpp"

namespace cloudforge {
namespace {

struct Spectrum {
  Eigen::Vector3d lambda = Eigen::Vector3d::Zero();  // ascending, clamped at 0
  double spread = 0;                                 // largest squared distance from the mean
};

// Eigenvalues of the covariance, two passes in double (mean, then deviations: no cancellation far
// from the origin).
Spectrum spectrum(std::span<const Eigen::Vector3f> points, std::span<const std::uint32_t> indices) {
  Spectrum s;
  if (indices.size() < 2) return s;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const std::uint32_t i : indices) mean += points[i].cast<double>();
  mean /= static_cast<double>(indices.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const std::uint32_t i : indices) {
    const Eigen::Vector3d d = points[i].cast<double>() - mean;
    cov.noalias() += d * d.transpose();
    s.spread = std::max(s.spread, d.squaredNorm());
  }
  cov /= static_cast<double>(indices.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov, Eigen::EigenvaluesOnly);
  s.lambda = eig.eigenvalues().cwiseMax(0.0);
  return s;
}

bool coincident(const Spectrum& s) {
  return s.spread == 0 || !(s.lambda[2] > 1e-12 * s.spread);
}

}  // namespace

double octree_cell_complexity(std::span<const Eigen::Vector3f> points,
                              std::span<const std::uint32_t> indices) {
  const Spectrum s = spectrum(points, indices);
  if (coincident(s)) return 0;
  const double l1 = s.lambda[0], l2 = s.lambda[1], l3 = s.lambda[2];
  if (l2 - l1 < 1e-9 * l3) return std::numeric_limits<double>::infinity();
  return l3 / (l2 - l1);
}

double octree_cell_surface_variation(std::span<const Eigen::Vector3f> points,
                                     std::span<const std::uint32_t> indices) {
  const Spectrum s = spectrum(points, indices);
  if (coincident(s)) return 0;
  return s.lambda[0] / s.lambda.sum();
}

PointCloud adaptive_octree_sample(const PointCloud& cloud, const AdaptiveOctreeOptions& options) {
  const bool complexity = options.criterion == AdaptiveCriterion::Complexity;
  if (complexity && (!(options.tau > 1) || !std::isfinite(options.tau))) {
    throw InvalidArgument("tau",
                          "must be finite and > 1 for the complexity lambda3 / (lambda2 - "
                          "lambda1), which is never below 1; got " +
                              std::to_string(options.tau));
  }
  if (!complexity && !(options.tau > 0 && options.tau < 1.0 / 3.0)) {
    throw InvalidArgument(
        "tau", "must be in (0, 1/3) for the surface variation, got " + std::to_string(options.tau));
  }
  if (!(options.min_cell_size > 0) || !std::isfinite(options.min_cell_size)) {
    throw InvalidArgument("min_cell_size", "must be a finite length > 0 (metres)");
  }
  if (!(options.max_cell_size >= 0) || !std::isfinite(options.max_cell_size)) {
    throw InvalidArgument("max_cell_size", "must be a finite length >= 0 (metres; 0 = no limit)");
  }
  cloud.validate();
  const std::span<const Eigen::Vector3f> points(cloud.points);
  const AdaptiveOctreeOptions o = options;
  const Octree tree(points, {.min_cell_size = o.min_cell_size, .max_depth = 21},
                    [&](const OctreeNode& node, std::span<const std::uint32_t> members) {
                      if (o.max_cell_size > 0 && node.size > o.max_cell_size) return true;
                      if (node.point_count() < o.min_points) return false;
                      const double score = complexity
                                               ? octree_cell_complexity(points, members)
                                               : octree_cell_surface_variation(points, members);
                      return score > o.tau;
                    });
  const std::vector<std::uint32_t> leaves = tree.leaves();
  std::vector<std::uint32_t> offsets(leaves.size() + 1, 0);
  for (std::size_t k = 0; k < leaves.size(); ++k) {
    offsets[k] = tree.node(leaves[k]).begin;
    offsets[k + 1] = tree.node(leaves[k]).end;
  }
  std::vector<std::uint32_t> storage;
  const auto groups = filters::detail::groups_from_rows(tree.point_indices(), offsets, 1, storage);
  return filters::detail::average_groups(cloud, groups);
}

}  // namespace cloudforge
