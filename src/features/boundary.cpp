// Boundary points: largest angular gap among neighbour directions in the tangent plane.
#include "cloudforge/features/boundary.hpp"

#include <algorithm>
#include <cmath>

#include "cloudforge/core/error.hpp"
#include "features/feature_common.hpp"

namespace cloudforge {

BoundaryResult estimate_boundary(const PointCloud& cloud, const BoundaryOptions& options,
                                 const Progress& progress) {
  features::detail::check_feature_input(cloud, options.neighborhood);
  if (!(options.angle_threshold > 0 && options.angle_threshold < 2 * std::numbers::pi)) {
    throw InvalidArgument("angle_threshold", "must be in (0, 2 pi) radians");
  }
  const std::size_t n = cloud.size();
  const std::span<const Eigen::Vector3f> points(cloud.points);
  BoundaryResult r;
  r.boundary.assign(n, 0);
  features::detail::for_each_neighborhood(
      points, options.neighborhood, progress, 0.0, 1.0,
      [&](std::size_t p, std::span<const Neighbor> hood) {
        const Eigen::Vector3f& q = points[p];
        const Eigen::Vector3f& nq = cloud.normals[p];
        if (!is_finite(q) || !nq.allFinite()) return;
        const Eigen::Vector3f u = nq.unitOrthogonal(), v = nq.cross(u);
        thread_local std::vector<double> angles;
        angles.clear();
        for (const Neighbor& nb : hood) {
          const Eigen::Vector3f d = points[nb.index] - q;
          if (d == Eigen::Vector3f::Zero()) continue;
          angles.push_back(
              std::atan2(static_cast<double>(v.dot(d)), static_cast<double>(u.dot(d))));
        }
        if (angles.empty()) return;
        std::sort(angles.begin(), angles.end());
        double gap = 2 * std::numbers::pi - angles.back() + angles.front();
        for (std::size_t i = 1; i < angles.size(); ++i)
          gap = std::max(gap, angles[i] - angles[i - 1]);
        r.boundary[p] = gap > options.angle_threshold ? 1 : 0;
      });
  for (std::size_t i = 0; i < n; ++i) {
    r.boundary_count += r.boundary[i];
    r.invalid += is_finite(points[i]) && cloud.normals[i].allFinite() ? 0 : 1;
  }
  return r;
}

BoundaryResult add_boundary(PointCloud& cloud, const BoundaryOptions& options,
                            const Progress& progress) {
  BoundaryResult r = estimate_boundary(cloud, options, progress);
  Attribute& a = cloud.extra.add("boundary", ScalarType::UInt8, 1, cloud.size());
  std::copy(r.boundary.begin(), r.boundary.end(), a.as<std::uint8_t>().begin());
  return r;
}

}  // namespace cloudforge
