// PCA normals: blocked neighbourhood searches, one plane fit per point in parallel.
#include "cloudforge/features/normals.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "core/fresh_array.hpp"
#include "features/feature_common.hpp"
#include "features/pca.hpp"
#include "features/plane_fit.hpp"

namespace cloudforge {
namespace features::detail {

PlaneFit fit_plane(std::span<const Eigen::Vector3f> points, std::span<const Neighbor> neighbors) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  PlaneFit fit{Eigen::Vector3f::Constant(kNaN), kNaN, Eigen::Vector3d::Zero(), false};
  if (neighbors.size() < 3) return fit;
  const features::detail::Covariance c = features::detail::covariance_of(points, neighbors);
  const features::detail::Eigen3 e = features::detail::symmetric_eigen(c.matrix);
  fit.eigenvalues = e.values;
  const double l0 = e.values(0), l1 = e.values(1), l2 = e.values(2);
  // Coincident points (l2 == 0) and collinear ones (l1 at the level of float rounding of the
  // coordinates) have no plane.
  const double rounding =
      8.0 * FLT_EPSILON * (c.centroid.cwiseAbs().maxCoeff() + std::sqrt(std::max(l2, 0.0)));
  if (!(l2 > 0) || l1 <= std::max(1e-10 * l2, rounding * rounding)) return fit;
  const Eigen::Vector3d n = e.vectors.col(0).normalized();
  if (!n.allFinite()) return fit;
  fit.normal = n.cast<float>();
  const double sum = l0 + l1 + l2;
  fit.curvature = static_cast<float>(sum > 0 ? l0 / sum : 0.0);
  fit.ok = true;
  return fit;
}

}  // namespace features::detail

void orient_normals_toward_viewpoint(std::span<const Eigen::Vector3f> points,
                                     std::span<Eigen::Vector3f> normals,
                                     const Eigen::Vector3f& viewpoint) {
  if (points.size() != normals.size()) throw InvalidArgument("normals", "must match the points");
  parallel_for(points.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if ((viewpoint - points[i]).dot(normals[i]) < 0) normals[i] = -normals[i];
    }
  });
}

void orient_normals_toward_direction(std::span<Eigen::Vector3f> normals,
                                     const Eigen::Vector3f& direction) {
  parallel_for(normals.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (direction.dot(normals[i]) < 0) normals[i] = -normals[i];
    }
  });
}

NormalsResult estimate_normals(const PointCloud& cloud, const NormalOptions& options,
                               const Progress& progress) {
  options.neighborhood.validate();
  if (options.orient == NormalOrientation::MinimumSpanningTree && options.mst_k < 1) {
    throw InvalidArgument("mst_k", "must be at least 1");
  }
  if (options.orient == NormalOrientation::TowardDirection && !options.direction.allFinite()) {
    throw InvalidArgument("direction", "must be finite");
  }
  const std::size_t n = cloud.size();
  NormalsResult result;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  core::detail::assign_array(result.normals, n, Eigen::Vector3f(Eigen::Vector3f::Constant(kNaN)));
  core::detail::assign_array(result.curvature, n, kNaN);
  const std::span<const Eigen::Vector3f> points(cloud.points);
  const bool mst = options.orient == NormalOrientation::MinimumSpanningTree;
  // Blocks bound the neighbour lists' memory to block * k entries whatever the cloud's size.
  features::detail::for_each_neighborhood_blocked(
      points, options.neighborhood, progress, 0.0, mst ? 0.5 : 1.0, 1 << 15,
      [&](std::size_t p, std::span<const Neighbor> hood) {
        features::detail::PlaneFit fit = features::detail::fit_plane(points, hood);
        if (options.refine_iterations > 0) {
          fit = features::detail::refine_plane(points, hood, points[p], fit,
                                               options.refine_iterations);
        }
        result.normals[p] = fit.normal;
        result.curvature[p] = fit.curvature;
      });
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_finite(cloud.points[i])) {
      ++result.non_finite;
    } else if (!result.normals[i].allFinite()) {
      ++result.degenerate;
    }
  }
  result.invalid = result.non_finite + result.degenerate;
  switch (options.orient) {
    case NormalOrientation::None:
      break;
    case NormalOrientation::TowardViewpoint:
      orient_normals_toward_viewpoint(
          points, result.normals,
          options.viewpoint
              // a viewpoint in true coordinates (global shift)
              ? Eigen::Vector3f((options.viewpoint->cast<double>() - cloud.origin).cast<float>())
              : Eigen::Vector3f(cloud.sensor_pose.translation()));
      break;
    case NormalOrientation::TowardDirection:
      orient_normals_toward_direction(result.normals, options.direction);
      break;
    case NormalOrientation::MinimumSpanningTree: {
      Progress sub = progress;
      if (progress.report) {
        sub.report = [&progress](double f, std::string_view m) {
          progress.update(0.5 + 0.5 * f, m);
        };
      }
      orient_normals_mst(points, result.normals, options.mst_k, sub);
      break;
    }
  }
  return result;
}

NormalsResult add_normals(PointCloud& cloud, const NormalOptions& options,
                          const Progress& progress) {
  NormalsResult r = estimate_normals(cloud, options, progress);
  features::detail::store_normals(cloud, r);
  return r;
}

NormalsResult add_curvature(PointCloud& cloud, const NormalOptions& options,
                            const Progress& progress) {
  NormalOptions unoriented = options;
  unoriented.orient = NormalOrientation::None;
  NormalsResult r = estimate_normals(cloud, unoriented, progress);
  features::detail::store_curvature(cloud, r.curvature);
  return r;
}

}  // namespace cloudforge
