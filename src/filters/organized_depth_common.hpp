#pragma once
// Private to the organized depth filters: the sensor frame depth is measured in, and the checks
// every filter makes.
#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge::filters::detail {

// Depth along the sensor's viewing axis and moves along a point's viewing ray. With an identity
// sensor pose (the usual depth-camera cloud) depth is exactly p.z.
class SensorFrame {
 public:
  explicit SensorFrame(const Eigen::Isometry3f& sensor_pose);
  // The frame of `cloud`'s sensor pose, unless its coordinates are visibly already in the sensor
  // frame: PCL files such as table_scene_mug_stereo_textured.pcd and the RGB-D frames carry a
  // VIEWPOINT rotation (a half turn about x) that their camera-frame coordinates do not use, so
  // when the pose puts most points behind the sensor while z > 0 does not, the pose is ignored.
  static SensorFrame of(const PointCloud& cloud);

  // z of p in the sensor frame; NaN for a non-finite point.
  double depth(const Eigen::Vector3f& p) const {
    if (identity_) return double(p.z());
    return (p.cast<double>() - origin_).dot(axis_);
  }
  // p moved along its ray from the sensor origin from depth `from` to depth `to` (both > 0).
  Eigen::Vector3f at_depth(const Eigen::Vector3f& p, double from, double to) const {
    const double s = to / from;
    if (identity_) return (p.cast<double>() * s).cast<float>();
    return (origin_ + (p.cast<double>() - origin_) * s).cast<float>();
  }
  // The sensor-frame point q in cloud coordinates.
  Eigen::Vector3f to_cloud(const Eigen::Vector3d& q) const {
    if (identity_) return q.cast<float>();
    return (pose_ * q).cast<float>();
  }
  // p in the sensor frame.
  Eigen::Vector3d to_sensor(const Eigen::Vector3f& p) const {
    if (identity_) return p.cast<double>();
    return pose_.inverse() * p.cast<double>();
  }

 private:
  Eigen::Isometry3d pose_;
  Eigen::Vector3d origin_;
  Eigen::Vector3d axis_;
  bool identity_;
};

// Throws InvalidArgument unless the cloud is organized (height > 1) and consistent.
void require_organized(const PointCloud& cloud);

// Depth of every pixel in the sensor frame; NaN where the point is not finite or not in front of
// the sensor (depth <= 0): such pixels take no part in any filter. Parallel.
std::vector<double> pixel_depths(const PointCloud& cloud, const SensorFrame& frame);

}  // namespace cloudforge::filters::detail
