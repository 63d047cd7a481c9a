#pragma once
// Registration runs in one local frame, a cloud's global-shift origin subtracted, so scans far
// from the origin (survey coordinates) keep float precision; results go back to true
// coordinates.
#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/transform.hpp"

namespace cloudforge::registration::detail {

// `c` with its true coordinates expressed relative to `origin` (and no origin of its own).
inline PointCloud in_frame_of(const PointCloud& c, const Eigen::Vector3d& origin) {
  PointCloud out = c;
  const Eigen::Vector3f shift = (c.origin - origin).cast<float>();
  if (shift != Eigen::Vector3f::Zero()) {
    for (auto& p : out.points) p += shift;
    out.sensor_pose.translation() += shift;
  }
  out.origin = Eigen::Vector3d::Zero();
  return out;
}

// x -> R (x - o) + t + o: a transform between clouds relative to `o`, in true coordinates.
inline SimilarityTransform to_world(const SimilarityTransform& local, const Eigen::Vector3d& o) {
  SimilarityTransform w = local;
  w.translation = local.translation + o - local.scale * local.rotation * o;
  return w;
}

inline SimilarityTransform to_local(const SimilarityTransform& world, const Eigen::Vector3d& o) {
  SimilarityTransform l = world;
  l.translation = world.translation - o + world.scale * world.rotation * o;
  return l;
}

}  // namespace cloudforge::registration::detail
