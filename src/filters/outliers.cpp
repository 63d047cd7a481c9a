#include "cloudforge/filters/outliers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/all_points_knn.hpp"

namespace cloudforge {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void check_statistical(const StatisticalOutlierOptions& o) {
  if (o.k == 0) throw InvalidArgument("k", "must be >= 1 neighbour");
  if (!std::isfinite(o.std_ratio)) throw InvalidArgument("std_ratio", "must be finite");
}

void check_radius(const RadiusOutlierOptions& o) {
  if (!(o.radius > 0) || !std::isfinite(o.radius)) {
    throw InvalidArgument("radius", "must be a finite distance > 0 metres");
  }
}

// The cloud of `indices`: selected, or the input layout with every other point made NaN.
PointCloud extract(const PointCloud& cloud, const std::vector<std::size_t>& indices,
                   bool keep_organized) {
  if (!keep_organized) return cloud.select(indices);
  PointCloud out = cloud;
  std::vector<std::uint8_t> keep(cloud.size(), 0);
  for (std::size_t i : indices) keep[i] = 1;
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(kNaN);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (keep[i]) continue;
    out.points[i] = nan;
    if (out.has_normals()) out.normals[i] = nan;
  }
  return out;
}

std::vector<std::size_t> positions_where(const std::vector<std::uint8_t>& flag, std::uint8_t want) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < flag.size(); ++i) {
    if (flag[i] == want) out.push_back(i);
  }
  return out;
}

}  // namespace

NeighborDistanceStats mean_neighbor_distances(const PointCloud& cloud,
                                              const StatisticalOutlierOptions& options,
                                              const Progress& progress) {
  check_statistical(options);
  NeighborDistanceStats stats;
  stats.mean_distance.assign(cloud.size(), kNaN);
  stats.threshold = std::numeric_limits<double>::quiet_NaN();
  const AllPointsKnn knn(cloud.points);
  const std::size_t m = knn.size();
  if (m < 2) return stats;

  // The k + 1 nearest include the point itself (or a duplicate of it): both at distance 0.
  const std::size_t want = std::min(options.k, m - 1) + 1;  // never wraps (k may be SIZE_MAX)
  for_each_knn(knn, want, progress, "mean neighbour distances",
               [&](std::size_t point, std::span<const Neighbor> found) {
                 double sum = 0;
                 for (std::size_t i = 1; i < found.size(); ++i) {
                   sum += std::sqrt(double(found[i].squared_distance));
                 }
                 stats.mean_distance[point] = static_cast<float>(sum / double(found.size() - 1));
               });

  // In index order, in double, with each square rounded to float, as PCL sums: the threshold
  // comes out bit-identical to PCL's. O(n) and sequential, a small share of the searches' cost.
  double sum = 0, squares = 0;
  std::size_t valid = 0;
  for (const float d : stats.mean_distance) {
    if (std::isnan(d)) continue;
    sum += d;
    squares += d * d;
    ++valid;
  }
  const double n = double(valid);
  stats.valid = valid;
  stats.mean = sum / n;
  stats.stddev = std::sqrt((squares - sum * sum / n) / (n - 1));
  stats.threshold = stats.mean + options.std_ratio * stats.stddev;
  return stats;
}

std::vector<std::size_t> statistical_outlier_removal_indices(
    const PointCloud& cloud, const StatisticalOutlierOptions& options, const Progress& progress) {
  const NeighborDistanceStats stats = mean_neighbor_distances(cloud, options, progress);
  std::vector<std::size_t> out;
  const auto& d = stats.mean_distance;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!is_finite(cloud.points[i])) continue;
    // A NaN threshold (fewer than two valid points) compares false: everything is kept.
    const bool outlier = double(d[i]) > stats.threshold;
    if (outlier == options.return_removed) out.push_back(i);
  }
  return out;
}

PointCloud statistical_outlier_removal(const PointCloud& cloud,
                                       const StatisticalOutlierOptions& options,
                                       const Progress& progress) {
  return extract(cloud, statistical_outlier_removal_indices(cloud, options, progress),
                 options.keep_organized);
}

std::vector<std::size_t> radius_outlier_removal_indices(const PointCloud& cloud,
                                                        const RadiusOutlierOptions& options,
                                                        const Progress& progress) {
  check_radius(options);
  // 0 = non-finite, 1 = inlier, 2 = outlier.
  std::vector<std::uint8_t> state(cloud.size(), 0);
  const AllPointsKnn knn(cloud.points);
  const std::size_t m = knn.size();
  // The point itself comes first; more neighbours than the cloud holds removes every point.
  const bool too_many = options.min_neighbors >= m;
  const std::size_t want = too_many ? m : options.min_neighbors + 1;
  if (options.min_neighbors == 0 || too_many) {
    const std::uint8_t all = options.min_neighbors == 0 ? 1 : 2;
    for (std::size_t j = 0; j < m; ++j) state[knn.point_of(j)] = all;
  } else {
    const double r2 = options.radius * options.radius;
    for_each_knn(knn, want, progress, "radius outliers",
                 [&](std::size_t point, std::span<const Neighbor> found) {
                   const bool inlier =
                       found.size() == want && double(found.back().squared_distance) <= r2;
                   state[point] = inlier ? 1 : 2;
                 });
  }
  return positions_where(state, options.return_removed ? 2 : 1);
}

PointCloud radius_outlier_removal(const PointCloud& cloud, const RadiusOutlierOptions& options,
                                  const Progress& progress) {
  return extract(cloud, radius_outlier_removal_indices(cloud, options, progress),
                 options.keep_organized);
}

}  // namespace cloudforge
