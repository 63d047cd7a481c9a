#pragma once
// Two scans to one frame with defaults that work on real scans: normals where missing, global
// registration when there is no guess, multi-scale robust symmetric ICP, a verdict on whether the
// result can be trusted, and a search of turned starts when it cannot (what `cloudforge
// register` and registration.icp run).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/registration/global.hpp"
#include "cloudforge/registration/icp.hpp"

namespace cloudforge {

// When a registration may be believed. Each failed test is one reason.
struct TrustThresholds {
  double min_fitness = 0.25;  // fraction of the source paired within the finest distance
  // Times the finest correspondence distance d; pairs spread evenly over [0, d] would give
  // 0.577: a result must at least beat that (sparse scans pair at about their spacing).
  double max_rmse = 0.6;
  // Smallest / largest eigenvalue of the information matrix (rotations scaled by the source's
  // radius): below this a motion is barely constrained.
  double min_information_ratio = 1e-4;
  // Of the paired source points, the share lying within a quarter of the finest distance of the
  // target's tangent plane (surface_fitness / fitness; where the target has normals). Surfaces
  // that cross instead of meeting, a wrong alignment sliding on the other scan with a high
  // fitness, fall below it: on the bunny trials right results gave 0.93-0.96 and bun0 -> bun4
  // 0.90, wrong ones 0.39-0.64.
  double min_surface_share = 0.75;
};

struct Trust {
  bool trusted = false;
  std::vector<std::string> reasons;  // why not, one line each; empty when trusted
};

// The verdict on an ICP result whose finest correspondence distance was `finest_distance` and
// whose source has bounding-box radius `radius` (metres).
Trust assess_registration(const IcpResult& r, double finest_distance, double radius,
                          const TrustThresholds& thresholds = {});

struct PairRegistrationOptions {
  // Source -> target guess; unset = global registration (FPFH + RANSAC or FGR) finds one.
  std::optional<SimilarityTransform> initial;
  // Metres: the finest pyramid level; 0 = from the clouds (auto_voxel_size).
  double voxel_size = 0;
  IcpMetric metric =
      IcpMetric::Symmetric;  // the widest basin of the five (bench/compare_registration.sh)
  RobustKernel kernel = RobustKernel::Tukey;
  GlobalMethod global_method = GlobalMethod::Ransac;  // when there is no guess
  std::uint64_t seed = 1;                             // global registration's draws
  TrustThresholds trust;
  // When the first result fails the trust checks, search more starts: its start turned about the
  // source's centroid by a fixed set of rotations (with a guess, 40 and 80 degrees about 12 axes;
  // after global registration, 90 and 180 degrees about 16 axes), each screened on the two
  // coarsest levels; the best start of each of the 5 best distinct basins runs the finer levels,
  // and the trusted result with the highest surface fitness replaces the first. Deterministic.
  bool search_rotations = true;
};

struct PairRegistration {
  SimilarityTransform transform;  // source -> target
  IcpResult fine;
  bool global_used = false;   // no guess was given, global registration made one
  double global_fitness = 0;  // of the global step on its downsampled clouds
  double voxel_size = 0;      // metres, the finest level used
  // The pyramid used: reaching_levels, less its first level after a valid global result.
  std::vector<IcpLevel> levels;
  bool normals_estimated = false;   // a cloud had none: estimated per level (PCA, k = 20)
  std::size_t starts_searched = 0;  // rotated starts screened (0: the first result was trusted)
  bool search_replaced = false;     // the result is one of them, not the first start's
  Trust trust;
};

// The starts' rotations of the search (search_rotations), identity excluded: `angles_deg` about
// each of `axes` directions spread evenly over the sphere (a Fibonacci lattice). Fixed order.
std::vector<Eigen::Matrix3d> search_rotation_set(const std::vector<double>& angles_deg,
                                                 std::size_t axes);

// The finest voxel size for registering `a` and `b`: the larger of their point spacings
// (estimated from the voxels their surfaces occupy) and 1/100 of the larger bounding-box
// diagonal, so dense scans are thinned and sparse ones kept whole. O(n).
double auto_voxel_size(const PointCloud& a, const PointCloud& b);

// The pyramid for finest voxel v and clouds of bounding-box diagonal d: four levels, voxels from
// max(v, d / 50) down to v, correspondence distances from d / 4 (reaching across large initial
// errors; the robust kernel keeps the far pairs from pulling) down to 2 v.
std::vector<IcpLevel> reaching_levels(double voxel_size, double diagonal);

// Registers `source` to `target` (see the top). InvalidArgument as estimate_icp; an untrusted
// result is returned with its reasons, never thrown. Deterministic for a seed.
PairRegistration register_pair(const PointCloud& source, const PointCloud& target,
                               const PairRegistrationOptions& options = {},
                               const Progress& progress = {});

}  // namespace cloudforge
