#pragma once
// How well a registered pair pins down its transform: the 6x6 information matrix J^T J of the
// pair's residuals (the weight of a pose-graph edge) and the directions it leaves unconstrained
// (a plane on a plane slides and spins; those directions are reported, not hidden).
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Which residual the information matrix sums.
enum class InformationResidual {
  // Every coordinate of target - moved source (Open3D's GetInformationMatrixFromPointClouds):
  // the pose-graph weight. Counts sliding along a surface as constrained.
  PointToPoint,
  // The distance along the target's normal (needs target normals): reveals the degenerate
  // directions of flat or round geometry.
  PointToPlane,
};

// The information matrix of `source` registered to `target` by `source_to_target`: the sum over
// correspondences (each finite source point moved by source_to_target, paired with its nearest
// finite target point q within max_correspondence_distance metres) of J^T J, where J is the
// Jacobian of the residual with respect to a small motion delta = (rx, ry, rz, tx, ty, tz)
// applied on the left, in the TARGET's frame: source_to_target -> Exp(delta) * source_to_target,
// rotation in radians about the target's origin, then translation in metres; J is evaluated at q,
// so a point-to-point pair adds [-[q]x  I]^T [-[q]x  I]. Its translation block is the
// correspondence count times I (point-to-point). InvalidArgument for a distance that is not
// finite and > 0, a non-rigid transform, or PointToPlane without target normals. Deterministic;
// O(n log m).
Matrix6d estimate_information_matrix(
    const PointCloud& source, const PointCloud& target, const Eigen::Isometry3d& source_to_target,
    double max_correspondence_distance,
    InformationResidual residual = InformationResidual::PointToPoint);

// The point-to-point information of pairs already found: the sum over their target points q of
// [-[q]x  I]^T [-[q]x  I] (what estimate_information_matrix adds up after its own search).
// Deterministic. O(n).
Matrix6d point_to_point_information(std::span<const Eigen::Vector3f> paired_target_points);

struct DegenerateDirections {
  // Unit eigenvectors (rx, ry, rz, tx, ty, tz) of the information matrix whose eigenvalue is at
  // most relative_threshold times the largest one, smallest eigenvalue first.
  std::vector<Vector6d> directions;
  Vector6d eigenvalues = Vector6d::Zero();  // all six, ascending
  bool degenerate() const { return !directions.empty(); }
};

// The unconstrained directions of `information` (symmetric, positive semi-definite). The
// comparison mixes radians and metres: rotation eigenvalues scale with the squared distance of the
// points from the target's origin, so express clouds of very different sizes in comparable units.
// A zero matrix is degenerate in every direction. InvalidArgument for a non-finite matrix or a
// relative_threshold outside [0, 1). O(1).
DegenerateDirections degenerate_directions(const Matrix6d& information,
                                           double relative_threshold = 1e-3);

}  // namespace cloudforge
