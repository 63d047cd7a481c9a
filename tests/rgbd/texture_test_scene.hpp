#pragma once
// What the rasterizer and texture tests share: look-at cameras and a smooth colour pattern
// defined on space, so the true colour of every surface point is known.
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "cloudforge/core/camera.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge::test {

// A camera at `eye` looking at `target` (z forward, y down, `up` roughly up in the image).
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                 const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = (-up).cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x, pose.linear().col(1) = y, pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

inline PinholeIntrinsics test_intrinsics(std::uint32_t width = 160, std::uint32_t height = 120,
                                         double focal = 150) {
  PinholeIntrinsics k;
  k.width = width, k.height = height, k.fx = k.fy = focal;
  k.cx = (width - 1) / 2.0, k.cy = (height - 1) / 2.0;
  return k;
}

// Smooth in every direction (so bilinear sampling errors stay small), 30..225 per channel.
inline Eigen::Vector3f pattern_value(const Eigen::Vector3f& p) {
  return {127.5f + 97.5f * std::sin(2.0f * p.x() + 0.5f * p.z()),
          127.5f + 97.5f * std::sin(1.7f * p.y() + 1.0f),
          127.5f + 97.5f * std::cos(1.3f * p.z() + 0.8f * p.x())};
}

inline Rgb8 pattern(const Eigen::Vector3f& p) {
  const Eigen::Vector3f c = pattern_value(p);
  auto byte = [](float x) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.f, 255.f)));
  };
  return {byte(c.x()), byte(c.y()), byte(c.z())};
}

}  // namespace cloudforge::test
