#pragma once
// Estimated scan poses against true ones: the frames are aligned by the rigid "gauge" that best
// maps the estimated world onto the true one (a registration fixes its world only up to such a
// transform), then each scan's rotation and translation error is measured.
#include <span>
#include <vector>

#include <Eigen/Geometry>

namespace cloudforge {

struct ScanPoseError {
  double rotation_deg = 0;  // angle of true^-1 * gauge * estimated
  double translation = 0;   // metres, its translation's length
};

struct PoseComparison {
  // Estimated world -> true world: the rotation is the chordal mean of R_true R_est^T, the
  // translation the least-squares fit of the scans' positions under that rotation.
  Eigen::Isometry3d gauge = Eigen::Isometry3d::Identity();
  std::vector<ScanPoseError> scans;  // one per pose pair, in order
  double max_rotation_deg = 0, max_translation = 0;
  double rms_rotation_deg = 0, rms_translation = 0;
};

// Compares estimated[i] with truth[i] (scan -> world each). Throws InvalidArgument for counts
// that differ or are 0, or a pose that is not rigid. O(n).
PoseComparison compare_poses(std::span<const Eigen::Isometry3d> estimated,
                             std::span<const Eigen::Isometry3d> truth);

}  // namespace cloudforge
