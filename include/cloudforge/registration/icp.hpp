#pragma once
// Fine registration, the ICP family: nearest-neighbour correspondences (kd-tree, optionally
// reciprocal), rejected by distance, normal angle and trimming, weighted by a robust kernel whose
// scale follows the residuals, on a coarse-to-fine voxel pyramid. Each step minimises one of
// five metrics: point-to-point (weighted SVD, optionally with scale), point-to-plane, symmetric
// (Rusinkiewicz 2019), generalized / plane-to-plane (Segal et al. 2009) or coloured (Park et
// al. 2017: point-to-plane plus a photometric term on the target's tangent planes).
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/registration/information.hpp"
#include "cloudforge/registration/robust_kernel.hpp"

namespace cloudforge {

enum class IcpMetric {
  PointToPoint,  // |T p - q|^2; the only one that can also estimate a scale
  PointToPlane,  // (n_q . (T p - q))^2; needs target normals
  Symmetric,     // ((n_p + n_q) . (T p - q))^2, half the rotation on each side; needs both normals
  Generalized,   // plane-to-plane: d^T (C_q + R C_p R^T)^-1 d from local covariances
  Colored,       // point-to-plane plus intensity along the target's tangent plane; needs colours
};
inline constexpr NamedValue<IcpMetric> kIcpMetricNames[] = {
    {IcpMetric::PointToPoint, "point_to_point"},
    {IcpMetric::PointToPlane, "point_to_plane"},
    {IcpMetric::Symmetric, "symmetric"},
    {IcpMetric::Generalized, "generalized"},
    {IcpMetric::Colored, "colored"}};

// One level of the coarse-to-fine pyramid: both clouds are voxel-downsampled (centroids, normals
// and colours averaged), then ICP runs at this level's distance and iteration budget.
struct IcpLevel {
  double voxel_size = 0;                      // metres; 0 = the clouds as given
  double max_correspondence_distance = 0.05;  // metres (> 0)
  std::size_t max_iterations = 30;
};

struct IcpOptions {
  SimilarityTransform initial;  // source -> target guess (identity by default); must be rigid
                                // unless with_scale
  IcpMetric metric = IcpMetric::PointToPoint;
  double max_correspondence_distance = 0.05;  // metres; pairs farther apart are rejected (> 0)
  bool reciprocal = false;  // keep a pair only if each point is the other's nearest neighbour
  // Degrees; pairs whose normals differ more are rejected (180 = off; needs both normals).
  double max_normal_angle_deg = 180;
  double kept_fraction = 1.0;  // (0, 1]: trimmed ICP keeps this closest fraction of the pairs
  RobustKernel kernel = RobustKernel::None;
  // Metres; 0 = follow the residuals each iteration (adaptive_kernel_scale).
  double kernel_scale = 0;
  std::size_t max_iterations = 50;  // per level when the pyramid is empty
  bool with_scale = false;          // PointToPoint only: also estimate a scale (a similarity)
  // Converged when a step moves the source by less than this (metres, the largest motion of its
  // bounding-box corners).
  double min_step = 1e-6;
  // [0, 1): also converged when, between two iterations, the pairs' RMSE changes by less than
  // this fraction and the fitness by less than this (Open3D's and PCL's test). 0 = off, the
  // default: on partial scans ICP can slide on slowly with a near-constant RMSE.
  double relative_rmse_change = 0;
  // Coarse to fine; empty = one level on the clouds as given, with the distance and iterations
  // above. multiscale_levels() builds the usual three.
  std::vector<IcpLevel> pyramid;
  // true: normals a metric needs but a cloud lacks are estimated at each level from the level's
  // points (PCA of 20 neighbours, facing the cloud's sensor); false: that is an error.
  bool estimate_normals = false;
  std::size_t covariance_neighbors = 20;  // Generalized: neighbours of each local covariance
  std::size_t gradient_neighbors = 20;    // Colored: neighbours of each intensity gradient
  double photometric_weight = 0.032;      // Colored: weight of the intensity term in [0, 1]
};

// The usual pyramid for voxel size v: 4v, 2v, v with correspondence distances 8v, 4v, 2v and
// 40, 30, 20 iterations. InvalidArgument unless v is finite and > 0.
std::vector<IcpLevel> multiscale_levels(double voxel_size);

struct IcpResult {
  SimilarityTransform transform;  // source -> target
  // Scored at the finest level (its clouds and correspondence distance):
  double fitness = 0;      // finite source points with a kept correspondence / finite source points
  double inlier_rmse = 0;  // metres, RMS distance of the kept pairs
  // Where the target has normals (else NaN): metres, RMS distance of the kept pairs along the
  // target's normal. Sampling offsets dominate inlier_rmse; this one sees how well the surfaces
  // meet, so a sliding, wrong alignment shows here first.
  double plane_rmse = std::numeric_limits<double>::quiet_NaN();
  // Where the target has normals (else NaN): finite source points whose pair lies within a
  // quarter of the distance of the target's tangent plane / finite source points.
  double surface_fitness = std::numeric_limits<double>::quiet_NaN();
  std::size_t correspondences = 0;
  std::size_t iterations = 0;  // over all levels
  bool converged = false;      // false: an iteration budget ran out, or too few pairs were left
  // Point-to-point information of the kept pairs at the result on the finest level
  // (point_to_point_information; zero for a similarity): the weight of this pair in a pose graph.
  Matrix6d information = Matrix6d::Zero();
  // Unit directions (same parameter order, rotations scaled by the source's radius so both are
  // metres) the geometry leaves unconstrained, e.g. sliding along a plane; empty when none.
  // Found from the point-to-plane Hessian where the target has normals; the steps never move
  // along them.
  std::vector<Vector6d> unconstrained;
};

// Aligns `source` to `target`; non-finite points (and, for metrics that need them, points with
// non-finite normals) are ignored. Normals of the given clouds are voxel-averaged per level. The
// result is flagged (converged = false), never thrown, when it stops early; InvalidArgument for bad
// options, a cloud with fewer than 3 usable points, or a metric's missing normals or colours
// (naming the stage that computes them). Deterministic whatever the thread count. O(iterations * n
// log m) per level.
IcpResult estimate_icp(const PointCloud& source, const PointCloud& target,
                       const IcpOptions& options = {}, const Progress& progress = {});

}  // namespace cloudforge
