#pragma once
// Rigid and similarity transforms and their application to clouds and meshes.
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

using RigidTransform = Eigen::Isometry3d;

// x -> scale * R x + t.
struct SimilarityTransform {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const {
    return scale * rotation * x + translation;
  }
  SimilarityTransform inverse() const;
  Eigen::Matrix4d matrix() const;
  static SimilarityTransform from_rigid(const RigidTransform& t);
  // The rotation and translation as a rigid transform (the scale dropped).
  RigidTransform rigid() const;
};

// A rigid transform: rotation orthonormal within this (max |R R^T - I|), det R > 0, last row
// exactly 0 0 0 1. Every pose a user gives (matrix4 parameters, pose files) is checked so.
inline constexpr double kRigidTolerance = 1e-4;
// Why the 4x4 `m` (finite numbers) is not rigid, or nullopt when it is.
std::optional<std::string> not_rigid(const Eigen::Matrix4d& m);

// Transforms points and rotates normals; the sensor pose moves with the cloud. Parallel, O(n).
// A cloud with an origin (or a translation beyond kGlobalShiftThreshold) is transformed in its
// true coordinates, in double; its origin becomes the moved origin rounded to whole metres.
void transform_in_place(PointCloud& cloud, const RigidTransform& t);
void transform_in_place(PointCloud& cloud, const SimilarityTransform& t);
void transform_in_place(TriangleMesh& mesh, const RigidTransform& t);

}  // namespace cloudforge
