#pragma once
// What the surface methods measure about their input cloud before they start (spacing, extent,
// orientation), and the ball geometry of ball pivoting.
#include <optional>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge::surface::detail {

// Centre of the radius-r ball through a, b, c on the side of the unit normal n, if the
// triangle's circumcircle is small enough for it.
std::optional<Eigen::Vector3d> ball_center(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           const Eigen::Vector3d& c, const Eigen::Vector3d& n,
                                           double r);

// The mean distance to the nearest neighbour over up to 10000 sampled finite points (0 when
// they all sit on duplicates).
double mean_spacing(const PointCloud& c, const KdTree& tree);

// The bounding-box diagonal of the finite points, in double (0 for none).
double finite_diagonal(const PointCloud& c);

// The share of sampled neighbour pairs (a point and its 6 nearest, from up to 2000 points) whose
// normals point more than 90 degrees apart: near 0 on an oriented surface, ~0.5 when the signs
// are random. The cloud must have normals.
double flipped_share(const PointCloud& c, const KdTree& tree);

}  // namespace cloudforge::surface::detail
