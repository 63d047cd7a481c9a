#pragma once
// What one ICP level works on: a cloud's usable points and, as the metric needs them, normals,
// intensities, local covariances (generalized ICP) and intensity gradients (coloured ICP).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/registration/icp.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge::registration::detail {

struct IcpCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;      // empty unless the metric or rejection needs them
  std::vector<float> intensity;              // Colored: mean of r, g, b in [0, 1]
  std::vector<Eigen::Matrix3d> covariances;  // Generalized: regularised local covariances
  std::vector<Eigen::Vector3d> gradients;    // Colored target: intensity gradient, tangent plane
  std::unique_ptr<KdTree> tree;              // target only
};

bool needs_source_normals(const IcpOptions& o);
bool needs_target_normals(const IcpOptions& o);

// The usable points of `cloud` downsampled to `voxel_size` (0: as given) with what the metric
// needs; `which` ("source" or "target") names the cloud in errors. InvalidArgument when fewer
// than 3 points are usable or normals or colours are missing.
IcpCloud prepare_icp_cloud(const PointCloud& cloud, double voxel_size, const IcpOptions& options,
                           bool is_target, const std::string& which);

}  // namespace cloudforge::registration::detail
