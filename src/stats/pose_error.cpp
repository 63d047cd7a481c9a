#include "cloudforge/stats/pose_error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/SVD>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/transform.hpp"

namespace cloudforge {
namespace {

// The rotation nearest (Frobenius) to `m`: the chordal L2 mean of the rotations summed in it.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

double angle_deg(const Eigen::Matrix3d& r) {
  const double c = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

}  // namespace

PoseComparison compare_poses(std::span<const Eigen::Isometry3d> estimated,
                             std::span<const Eigen::Isometry3d> truth) {
  if (estimated.empty() || estimated.size() != truth.size()) {
    throw InvalidArgument("poses", std::to_string(estimated.size()) + " estimated poses for " +
                                       std::to_string(truth.size()) + " true ones");
  }
  for (std::size_t i = 0; i < truth.size(); ++i) {
    for (const auto* pose : {&estimated[i], &truth[i]}) {
      if (auto why = not_rigid(pose->matrix())) {
        throw InvalidArgument("poses", "pose " + std::to_string(i) + ": " + *why);
      }
    }
  }
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    sum += truth[i].linear() * estimated[i].linear().transpose();
  }
  PoseComparison out;
  out.gauge.linear() = nearest_rotation(sum);
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    t += truth[i].translation() - out.gauge.linear() * estimated[i].translation();
  }
  out.gauge.translation() = t / static_cast<double>(truth.size());
  double sum_r2 = 0, sum_t2 = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Eigen::Isometry3d error = truth[i].inverse() * out.gauge * estimated[i];
    const ScanPoseError e{angle_deg(error.linear()), error.translation().norm()};
    out.max_rotation_deg = std::max(out.max_rotation_deg, e.rotation_deg);
    out.max_translation = std::max(out.max_translation, e.translation);
    sum_r2 += e.rotation_deg * e.rotation_deg;
    sum_t2 += e.translation * e.translation;
    out.scans.push_back(e);
  }
  out.rms_rotation_deg = std::sqrt(sum_r2 / static_cast<double>(truth.size()));
  out.rms_translation = std::sqrt(sum_t2 / static_cast<double>(truth.size()));
  return out;
}

}  // namespace cloudforge
