#pragma once
// Synthetic organized depth images for the organized-mesh tests: a pinhole camera (fx = fy = 525,
// cx = 319.5, cy = 239.5) looking along +z from the origin, each pixel's point on its ray at the
// scene's depth (NaN where the ray misses).
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge::test {

inline constexpr double kFocal = 525, kCx = 319.5, kCy = 239.5;

// depth(u, v): z of pixel (u, v)'s point, NaN for none.
inline PointCloud depth_image(std::uint32_t w, std::uint32_t h,
                              const std::function<double(double, double)>& depth) {
  PointCloud cloud;
  cloud.width = w;
  cloud.height = h;
  cloud.points.resize(static_cast<std::size_t>(w) * h);
  for (std::uint32_t v = 0; v < h; ++v) {
    for (std::uint32_t u = 0; u < w; ++u) {
      const double z = depth(u, v);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const bool ok = std::isfinite(z);
      cloud.points[static_cast<std::size_t>(v) * w + u] =
          Eigen::Vector3d(ok ? (u - kCx) * z / kFocal : nan, ok ? (v - kCy) * z / kFocal : nan,
                          ok ? z : nan)
              .cast<float>();
    }
  }
  return cloud;
}

// Depth of the sphere (centre c, radius r) along pixel (u, v)'s ray, NaN when it misses.
inline double sphere_depth(double u, double v, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d d((u - kCx) / kFocal, (v - kCy) / kFocal, 1);
  const double b = d.dot(c), disc = b * b - d.squaredNorm() * (c.squaredNorm() - r * r);
  if (disc < 0) return std::numeric_limits<double>::quiet_NaN();
  return (b - std::sqrt(disc)) / d.squaredNorm();
}

// A 640 x 480 image: a box face at z = 1 (pixels 200..399 x 150..299) before a wall at z = 2.
inline PointCloud box_in_front_of_wall() {
  return depth_image(640, 480, [](double u, double v) {
    return u >= 200 && u < 400 && v >= 150 && v < 300 ? 1.0 : 2.0;
  });
}

}  // namespace cloudforge::test
