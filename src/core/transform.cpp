#include "cloudforge/core/transform.hpp"

#include <charconv>

#include "cloudforge/core/global_shift.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {

SimilarityTransform SimilarityTransform::inverse() const {
  SimilarityTransform inv;
  inv.scale = 1.0 / scale;
  inv.rotation = rotation.transpose();
  inv.translation = -(inv.scale * (inv.rotation * translation));
  return inv;
}

Eigen::Matrix4d SimilarityTransform::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

RigidTransform SimilarityTransform::rigid() const {
  RigidTransform r = RigidTransform::Identity();
  r.linear() = rotation;
  r.translation() = translation;
  return r;
}

SimilarityTransform SimilarityTransform::from_rigid(const RigidTransform& t) {
  SimilarityTransform s;
  s.rotation = t.rotation();
  s.translation = t.translation();
  return s;
}

namespace {

// The fewest digits that read back to `v`.
std::string number_text(double v) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
}

}  // namespace

std::optional<std::string> not_rigid(const Eigen::Matrix4d& m) {
  if (m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) return "its last row is not 0 0 0 1";
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  const double off = (rot * rot.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= kRigidTolerance)) {
    return "its rotation is not orthonormal (R R^T differs from I by " + number_text(off) +
           ", more than " + number_text(kRigidTolerance) + ")";
  }
  if (rot.determinant() < 0) return "its rotation is a reflection (determinant -1)";
  return std::nullopt;
}

namespace {

// The global shift kept through the transform (docs/FORMATS.md): true coordinates o + p map to
// sR (o + p) + t = o' + (sR p + c), all in double, with o' = sR o + t rounded to whole metres:
// |c| <= 0.5 m, so the points stay as small (as precise) as they were.
void transform_shifted(PointCloud& cloud, const SimilarityTransform& t) {
  const Eigen::Matrix3d sr = t.scale * t.rotation;
  const Eigen::Vector3d moved = sr * cloud.origin + t.translation;
  const Eigen::Vector3d origin = moved.array().round();
  const Eigen::Vector3d c = moved - origin;
  const Eigen::Matrix3f r = t.rotation.cast<float>();
  parallel_for(cloud.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      cloud.points[i] = (sr * cloud.points[i].cast<double>() + c).cast<float>();
      if (!cloud.normals.empty()) cloud.normals[i] = r * cloud.normals[i];
    }
  });
  // The sensor pose is relative to the origin, like the points.
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.translation() = (sr * cloud.sensor_pose.translation().cast<double>() + c).cast<float>();
  pose.linear() = r * cloud.sensor_pose.linear();
  cloud.sensor_pose = pose;
  cloud.origin = origin;
}

}  // namespace

void transform_in_place(PointCloud& cloud, const SimilarityTransform& t) {
  // A translation too large for float shifts the cloud, as a reader would (byte-identical
  // results for everything else).
  if (cloud.has_origin() || t.translation.lpNorm<Eigen::Infinity>() > kGlobalShiftThreshold) {
    transform_shifted(cloud, t);
    return;
  }
  const Eigen::Matrix3f sr = (t.scale * t.rotation).cast<float>();
  const Eigen::Matrix3f r = t.rotation.cast<float>();
  const Eigen::Vector3f tr = t.translation.cast<float>();
  parallel_for(cloud.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      cloud.points[i] = sr * cloud.points[i] + tr;
      if (!cloud.normals.empty()) cloud.normals[i] = r * cloud.normals[i];
    }
  });
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.linear() = r;
  pose.translation() = sr * cloud.sensor_pose.translation() + tr;
  pose.linear() = r * cloud.sensor_pose.linear();
  cloud.sensor_pose = pose;
}

void transform_in_place(PointCloud& cloud, const RigidTransform& t) {
  transform_in_place(cloud, SimilarityTransform::from_rigid(t));
}

void transform_in_place(TriangleMesh& mesh, const RigidTransform& t) {
  const Eigen::Matrix3f r = t.rotation().cast<float>();
  const Eigen::Vector3f tr = t.translation().cast<float>();
  for (auto& v : mesh.vertices) v = r * v + tr;
  for (auto& n : mesh.vertex_normals) n = r * n;
}

}  // namespace cloudforge
