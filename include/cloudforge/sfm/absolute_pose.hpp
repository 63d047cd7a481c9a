#pragma once
// Absolute pose of a calibrated camera from 2D-3D correspondences: P3P minimal samples in seeded
// LO-RANSAC (OpenCV's USAC), then Levenberg-Marquardt refinement on the inliers.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/sfm/reconstruction.hpp"

namespace cloudforge {

struct AbsolutePoseOptions {
  double max_error = 4;        // pixels at a 3072-pixel image side (scaled like TwoViewOptions)
  double confidence = 0.9999;  // RANSAC confidence, (0, 1)
  std::size_t max_iterations = 10000;  // RANSAC draws at most
  std::size_t min_num_inliers = 15;    // fewer inliers: no pose (success false)
  double min_inlier_ratio = 0.1;       // inliers / correspondences at least this, else no pose
  std::uint64_t seed = 0;              // RANSAC seed; the same seed gives the same result
};

struct AbsolutePoseResult {
  bool success = false;
  SfmPose pose;                        // world to camera
  std::vector<std::uint32_t> inliers;  // indices into the correspondences, increasing
  double rms_error = 0;                // pixels, over the inliers
};

// The pose of `camera` (intrinsics held fixed) seeing world points `points` at `pixels`.
// Deterministic for a seed. InvalidArgument when the sizes differ or the camera is invalid; fewer
// than 4 correspondences give success false.
AbsolutePoseResult estimate_absolute_pose(const SfmCamera& camera,
                                          std::span<const Eigen::Vector2d> pixels,
                                          std::span<const Eigen::Vector3d> points,
                                          const AbsolutePoseOptions& options = {});

}  // namespace cloudforge
