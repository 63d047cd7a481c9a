// Robust normal re-fit: iteratively re-weighted PCA that down-weights neighbours far from the
// plane through the point, so a point near a crease takes its own face's normal.
#include <algorithm>
#include <cmath>
#include <vector>

#include "cloudforge/features/normals.hpp"
#include "features/pca.hpp"
#include "features/plane_fit.hpp"

namespace cloudforge::features::detail {

PlaneFit refine_plane(std::span<const Eigen::Vector3f> points, std::span<const Neighbor> neighbors,
                      const Eigen::Vector3f& at, const PlaneFit& fit, std::size_t iterations) {
  if (!fit.ok) return fit;
  const std::size_t m = neighbors.size();
  thread_local std::vector<double> residual, sorted;
  residual.resize(m);
  const Eigen::Vector3d q = at.cast<double>();
  Eigen::Vector3d n = fit.normal.cast<double>();
  PlaneFit out = fit;
  for (std::size_t it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < m; ++i) {
      residual[i] = std::abs((points[neighbors[i].index].cast<double>() - q).dot(n));
    }
    sorted = residual;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(m / 2), sorted.end());
    const double scale = sorted[m / 2];
    if (!(scale > 0)) break;  // at least half the neighbours on the plane already: nothing to fix
    // Weighted centroid, then the weighted covariance around it (two passes, as the plain fit).
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    double total = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const double r = residual[i] / scale, w = 1.0 / (1.0 + r * r);
      residual[i] = w;  // reused as the weight
      centroid += w * points[neighbors[i].index].cast<double>();
      total += w;
    }
    centroid /= total;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < m; ++i) {
      const Eigen::Vector3d d = points[neighbors[i].index].cast<double>() - centroid;
      cov.noalias() += residual[i] * d * d.transpose();
    }
    const features::detail::Eigen3 e = features::detail::symmetric_eigen(cov / total);
    Eigen::Vector3d next = e.vectors.col(0).normalized();
    if (!next.allFinite() || !(e.values(1) > 0)) break;
    if (next.dot(n) < 0) next = -next;
    n = next;
    const double sum = e.values.sum();
    out.normal = n.cast<float>();
    out.eigenvalues = e.values;
    out.curvature = static_cast<float>(sum > 0 ? e.values(0) / sum : 0.0);
  }
  return out;
}

}  // namespace cloudforge::features::detail
