// Analytic RGB-D scenes: exact ray-casts of planes and spheres with a world-fixed texture.
#include "rgbd/rgbd_scene.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace cloudforge::test {
namespace {

// Smooth, non-repeating over a room: sums of sines of wavelengths 0.17 to 0.41 m, in [0.1, 0.9].
double texture(const Eigen::Vector3d& x) {
  const double k = 2 * std::numbers::pi;
  return 0.5 + 0.18 * std::sin(k * x.x() / 0.31) * std::sin(k * x.y() / 0.23) +
         0.12 * std::sin(k * (x.x() + x.z()) / 0.17) + 0.1 * std::sin(k * (x.y() - x.z()) / 0.41);
}

}  // namespace

RgbdScene box_room() {
  RgbdScene s;
  s.planes = {{{0, 0, -1}, -3.0}, {{0, 0, 1}, -1.0}, {{1, 0, 0}, 1.4},
              {{-1, 0, 0}, 1.4},  {{0, 1, 0}, 1.1},  {{0, -1, 0}, 1.1}};
  s.spheres = {{{0.5, 0.3, 2.2}, 0.35}, {{-0.7, -0.4, 2.4}, 0.3}, {{0.0, 0.8, 1.6}, 0.25}};
  return s;
}

RgbdScene textured_wall(double distance) {
  RgbdScene s;
  s.planes = {{{0, 0, 1}, distance}};
  return s;
}

RenderedFrame render(const RgbdScene& scene, const PinholeIntrinsics& k,
                     const Eigen::Isometry3d& camera_to_world, double max_range) {
  RenderedFrame out;
  out.depth = Image::make(k.width, k.height, 1, PixelType::Float32);
  out.colour = Image::make(k.width, k.height, 1, PixelType::UInt16);
  const Eigen::Vector3d o = camera_to_world.translation();
  const Eigen::Matrix3d r = camera_to_world.linear();
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      // The camera-frame direction has z = 1, so the ray parameter is the depth.
      const Eigen::Vector3d d = r * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
      double best = std::numeric_limits<double>::infinity();
      for (const ScenePlane& p : scene.planes) {
        const double dn = p.normal.dot(d);
        if (std::abs(dn) < 1e-12) continue;
        const double s = (p.offset - p.normal.dot(o)) / dn;
        if (s > 1e-6 && s < best) best = s;
      }
      for (const SceneSphere& sp : scene.spheres) {
        const Eigen::Vector3d oc = o - sp.centre;
        const double a = d.squaredNorm(), b = 2 * oc.dot(d),
                     c = oc.squaredNorm() - sp.radius * sp.radius;
        const double disc = b * b - 4 * a * c;
        if (disc < 0) continue;
        const double s = (-b - std::sqrt(disc)) / (2 * a);
        if (s > 1e-6 && s < best) best = s;
      }
      if (!(best * d.norm() <= max_range)) continue;
      out.depth.at<float>(u, v) = static_cast<float>(best);
      const double grey = scene.textured ? texture(o + best * d) : 0.5;
      out.colour.at<std::uint16_t>(u, v) = static_cast<std::uint16_t>(std::lround(grey * 65535));
    }
  }
  return out;
}

PinholeIntrinsics kinect_intrinsics(std::uint32_t width, std::uint32_t height) {
  PinholeIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = 525.0 * width / 640.0;
  k.cx = width / 2.0;
  k.cy = height / 2.0;
  return k;
}

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / std::numbers::pi;
}

double translation_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

}  // namespace cloudforge::test
