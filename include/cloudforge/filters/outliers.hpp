#pragma once
// Statistical and radius outlier removal, defined exactly as PCL 1.13's StatisticalOutlierRemoval
// and RadiusOutlierRemoval (the exact kd-tree path) so that results can be compared point for
// point.
//
// Non-finite points are never kept and never reported as removed: they are not points. Results
// are unorganized (select()) unless `keep_organized` is set, which keeps the input's layout and
// makes every point that is not returned NaN instead (colours, intensity and extra fields stay).
#include <cstddef>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"

namespace cloudforge {

struct StatisticalOutlierOptions {
  std::size_t k = 50;      // neighbours whose distances are averaged (the point itself excluded)
  double std_ratio = 1.0;  // outlier when mean distance > mean + std_ratio * stddev (unitless)
  bool return_removed = false;  // return the outliers instead of the inliers
  bool keep_organized = false;  // cloud variant: keep the layout, points not returned become NaN
};

struct RadiusOutlierOptions {
  double radius = 0.05;           // metres, > 0
  std::size_t min_neighbors = 2;  // other points within `radius` a point needs to be kept
  bool return_removed = false;    // return the outliers instead of the inliers
  bool keep_organized = false;    // cloud variant: keep the layout, points not returned become NaN
};

// Per-point mean distance to the k nearest other points and the statistics SOR thresholds on.
struct NeighborDistanceStats {
  std::vector<float> mean_distance;  // metres, per input point; NaN for non-finite (or lone) points
  std::size_t valid = 0;             // points that entered the statistics (finite, >= 1 neighbour)
  double mean = 0;                   // metres, mean of mean_distance over the valid points
  double stddev = 0;                 // metres, sample standard deviation (divides by valid - 1)
  double threshold = 0;              // metres, mean + std_ratio * stddev; NaN when valid < 2
};

// The statistics statistical outlier removal uses (PCL's semantics, to the bit):
//   d_i = float(sum over the k nearest others of sqrt(double(squared distance)) / k'), k' =
//   min(k, finite points - 1); the k + 1 nearest are searched and the nearest (the point itself, or
//   a duplicate at distance 0) dropped, so ties and duplicates never change d_i;
//   mean and stddev are summed in index order in double, stddev = sqrt((sum d^2 - (sum d)^2 / n) /
//   (n - 1)) with each d^2 rounded to float as PCL does.
// Cost: one kd-tree build and n k-nearest searches, in parallel; O(n) memory besides the tree.
// Throws InvalidArgument when k == 0 or std_ratio is not finite.
NeighborDistanceStats mean_neighbor_distances(const PointCloud& cloud,
                                              const StatisticalOutlierOptions& options = {},
                                              const Progress& progress = {});

// Indices (ascending) of the finite points whose mean neighbour distance d_i <= threshold (or, when
// return_removed, of those with d_i > threshold). With fewer than two valid points there are no
// statistics and every finite point is kept. Cost and throws: as mean_neighbor_distances.
std::vector<std::size_t> statistical_outlier_removal_indices(
    const PointCloud& cloud, const StatisticalOutlierOptions& options = {},
    const Progress& progress = {});

// The points statistical_outlier_removal_indices returns, with every attribute (unorganized, or
// the input layout with the others NaN when keep_organized).
PointCloud statistical_outlier_removal(const PointCloud& cloud,
                                       const StatisticalOutlierOptions& options = {},
                                       const Progress& progress = {});

// Indices (ascending) of the finite points that have at least min_neighbors other finite points
// within `radius` (distance <= radius, compared in double as PCL's k-nearest path does), or of the
// other finite points when return_removed. Cost: one kd-tree build and n searches for the
// min_neighbors + 1 nearest, in parallel. Throws InvalidArgument unless radius is finite and > 0.
std::vector<std::size_t> radius_outlier_removal_indices(const PointCloud& cloud,
                                                        const RadiusOutlierOptions& options,
                                                        const Progress& progress = {});

// The points radius_outlier_removal_indices returns, with every attribute.
PointCloud radius_outlier_removal(const PointCloud& cloud, const RadiusOutlierOptions& options,
                                  const Progress& progress = {});

}  // namespace cloudforge
