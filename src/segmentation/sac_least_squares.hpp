#pragma once
// Private to segmentation/: the least-squares tools the model refits share: the principal axes
// of a point set and a small Levenberg-Marquardt solver for the geometric (nonlinear) fits.
#include <cstddef>
#include <functional>
#include <span>

#include <Eigen/Core>

#include "segmentation/sac_models.hpp"

namespace cloudforge::segmentation::detail {

struct PrincipalAxes {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d values = Eigen::Vector3d::Zero();       // ascending eigenvalues of the covariance
  Eigen::Matrix3d vectors = Eigen::Matrix3d::Identity();  // matching unit columns
};

// Centroid then covariance of the centred members (two passes in double, fixed order).
PrincipalAxes principal_axes(const SacPoints& points, std::span<const std::size_t> members);

// The residual of member point p under parameters x.
using Residual = std::function<double(const Eigen::VectorXd& x, const Eigen::Vector3d& p)>;

// Minimises sum residual^2 over the members from x (forward-difference Jacobian, damped normal
// equations, at most `iterations` steps). Returns the parameters with the lowest cost seen.
Eigen::VectorXd levenberg_marquardt(const SacPoints& points, std::span<const std::size_t> members,
                                    const Residual& residual, Eigen::VectorXd x,
                                    int iterations = 30);

// A unit vector perpendicular to the unit vector a, and a second completing a right-handed basis.
void perpendicular_basis(const Eigen::Vector3d& a, Eigen::Vector3d& u, Eigen::Vector3d& v);

}  // namespace cloudforge::segmentation::detail
