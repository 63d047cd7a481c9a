#pragma once
// RGB-D odometry's inner loop (private): projective association and the Gauss-Newton normal
// equations of one iteration, summed per row chunk in row order.
#include <cstddef>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/rgbd/odometry.hpp"

namespace cloudforge::detail {

struct AssociationParams {
  double max_distance_squared = 0;
  double min_normal_cos = -2;  // below -1: no normal test
  double photometric_weight = 0;
  OdometryKernel kernel = OdometryKernel::None;
  double geometric_scale = 1, photometric_scale = 1;
};
AssociationParams association_params(const OdometryOptions& options);

// J^T W J and J^T W r over the kept pairs (rotation first, then translation), with their count
// and unweighted squared residual sums.
struct NormalEquations {
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  std::size_t count = 0;
  double geometric_squared = 0, photometric_squared = 0;
};

// One pass over the source pixels at `t` (source -> target). Parallel over row chunks of fixed
// size, combined in row order: the same bits whatever the thread count.
NormalEquations accumulate(const RgbdPyramidLevel& source, const RgbdPyramidLevel& target,
                           const Eigen::Isometry3d& t, const AssociationParams& params);

// Mean depth of the valid points (1 when none): the lever arm that turns radians into metres.
double mean_depth(const RgbdPyramidLevel& level);

}  // namespace cloudforge::detail
