#pragma once
// A sphere of known centre and radius, rendered analytically as float depth from cameras all
// around it: the ground truth of the TSDF tests.
#include <cmath>
#include <vector>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/image.hpp"
#include "cloudforge/rgbd/tsdf_volume.hpp"

namespace cloudforge::test {

inline constexpr double kRadius = 0.3;
inline const Eigen::Vector3d kCentre(0.05, -0.02, 0.03);  // off the block lattice on purpose
inline const Rgb8 kColour{200, 100, 50};

inline PinholeIntrinsics camera_intrinsics() {
  PinholeIntrinsics k;
  k.width = 200;
  k.height = 160;
  k.fx = k.fy = 220;
  k.cx = 99.5;
  k.cy = 79.5;
  return k;
}

// A camera at `position` looking at the sphere's centre (z forward, y down).
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& position) {
  const Eigen::Vector3d z = (kCentre - position).normalized();
  const Eigen::Vector3d up =
      std::abs(z.y()) > 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = up.cross(z).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() << x, z.cross(x), z;
  pose.translation() = position;
  return pose;
}

// Float depth in metres of the sphere per pixel (0 = the ray misses it).
inline Image render_sphere(const PinholeIntrinsics& k, const Eigen::Isometry3d& camera_to_world) {
  Image depth = Image::make(k.width, k.height, 1, PixelType::Float32);
  const Eigen::Vector3d o = camera_to_world.translation() - kCentre;
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      // Direction with unit camera z, so the ray parameter is the pixel's depth.
      const Eigen::Vector3d d =
          camera_to_world.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
      const double a = d.squaredNorm(), b = 2 * o.dot(d), c = o.squaredNorm() - kRadius * kRadius;
      const double disc = b * b - 4 * a * c;
      depth.at<float>(u, v) =
          disc < 0 ? 0.0f : static_cast<float>((-b - std::sqrt(disc)) / (2 * a));
    }
  }
  return depth;
}

inline Image flat_colour(const PinholeIntrinsics& k) {
  Image c = Image::make(k.width, k.height, 3, PixelType::UInt8);
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      c.at<std::uint8_t>(u, v, 0) = kColour.r;
      c.at<std::uint8_t>(u, v, 1) = kColour.g;
      c.at<std::uint8_t>(u, v, 2) = kColour.b;
    }
  }
  return c;
}

// 14 views 1 m from the centre: the 6 axis directions and the 8 cube diagonals.
inline std::vector<Eigen::Isometry3d> views_around() {
  std::vector<Eigen::Isometry3d> poses;
  for (int axis = 0; axis < 3; ++axis) {
    for (double s : {-1.0, 1.0})
      poses.push_back(look_at(kCentre + s * Eigen::Vector3d::Unit(axis)));
  }
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
    poses.push_back(look_at(kCentre + d.normalized()));
  }
  return poses;
}

inline TsdfVolume fused_sphere(const TsdfOptions& options) {
  TsdfVolume volume(options);
  const PinholeIntrinsics k = camera_intrinsics();
  const Image colour = flat_colour(k);
  for (const Eigen::Isometry3d& pose : views_around()) {
    volume.integrate(render_sphere(k, pose), &colour, k, pose);
  }
  return volume;
}

inline TsdfOptions sphere_options() {
  TsdfOptions o;
  o.voxel_length = 0.01;
  o.sdf_trunc = 0.04;
  return o;
}

}  // namespace cloudforge::test
