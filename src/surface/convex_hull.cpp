#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/surface/hulls.hpp"
#include "surface/hull_geometry.hpp"
#include "surface/qhull_runner.hpp"

namespace cloudforge {

using surface::detail::Tri;

HullResult convex_hull(std::span<const Eigen::Vector3f> points, const ConvexHullOptions& options) {
  if (options.dimension != 2 && options.dimension != 3) {
    throw InvalidArgument("dimension", "must be 2 or 3, got " + std::to_string(options.dimension));
  }
  if (options.dimension == 3) {
    const auto finite = surface::detail::finite_points(points, 4, "a 3D convex hull");
    const auto triangles =
        surface::detail::qhull_convex_hull_3d(surface::detail::flat(finite), "points");
    return surface::detail::compact_hull(points, finite, triangles, {});
  }
  const auto finite = surface::detail::finite_points(points, 3, "a 2D convex hull");
  const auto frame = surface::detail::plane_frame(finite, options.plane_normal, "plane_normal");
  const std::vector<double> uv = surface::detail::project(finite, frame);
  const std::vector<std::uint32_t> loop = surface::detail::qhull_convex_hull_2d(uv, "points");
  std::vector<Tri> fan;  // the convex polygon, counter-clockwise, as a fan from its first vertex
  double twice_area = 0;
  for (std::size_t i = 1; i + 1 < loop.size(); ++i) {
    fan.push_back({loop[0], loop[i], loop[i + 1]});
    twice_area += surface::detail::twice_area(uv, loop[0], loop[i], loop[i + 1]);
  }
  HullResult out = surface::detail::compact_hull(points, finite, fan, {loop});
  out.area = twice_area / 2;
  out.volume = 0;
  out.plane_normal = frame.normal;
  return out;
}

HullResult convex_hull(const PointCloud& cloud, const ConvexHullOptions& options) {
  return convex_hull(std::span<const Eigen::Vector3f>(cloud.points), options);
}

}  // namespace cloudforge
