#pragma once
// Pinhole camera intrinsics (with optional Brown-Conrady distortion) and a camera pose.
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cloudforge {

struct PinholeIntrinsics {
  std::uint32_t width = 0, height = 0;  // image size in pixels
  double fx = 0, fy = 0;                // focal lengths in pixels
  double cx = 0, cy = 0;                // principal point in pixels (pixel centres at integers)
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  // distortion (zero: none)

  Eigen::Matrix3d matrix() const;
  // Pixel (u, v) of camera-frame point p (z forward); distortion applied.
  Eigen::Vector2d project(const Eigen::Vector3d& p) const;
  // Camera-frame point at depth z through undistorted pixel (u, v).
  Eigen::Vector3d unproject(double u, double v, double z) const;
  // Throws InvalidArgument unless focal lengths are positive.
  void validate() const;
};

struct Camera {
  PinholeIntrinsics intrinsics;
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
};

}  // namespace cloudforge
