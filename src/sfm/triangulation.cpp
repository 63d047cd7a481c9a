#include "cloudforge/sfm/triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "cloudforge/core/error.hpp"
#include "cloudforge/sfm/camera_models.hpp"

namespace cloudforge {
namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

Eigen::Vector2d reprojection_residual(const TriangulationView& v, const Eigen::Vector3d& x) {
  return camera_project(*v.camera, v.pose.to_camera(x)) - v.pixel;
}

// Gauss-Newton with numeric derivatives and step halving; keeps the start when nothing improves.
Eigen::Vector3d refine(std::span<const TriangulationView> views, Eigen::Vector3d x,
                       std::size_t iterations) {
  const auto cost = [&](const Eigen::Vector3d& p) {
    double c = 0;
    for (const auto& v : views) {
      if (!(v.pose.to_camera(p).z() > 0)) return std::numeric_limits<double>::infinity();
      c += reprojection_residual(v, p).squaredNorm();
    }
    return c;
  };
  double current = cost(x);
  for (std::size_t it = 0; it < iterations && std::isfinite(current); ++it) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    const double h = 1e-6 * std::max(1.0, x.norm());
    for (const auto& v : views) {
      const Eigen::Vector2d r = reprojection_residual(v, x);
      Eigen::Matrix<double, 2, 3> jac;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[k] = h;
        jac.col(k) = (reprojection_residual(v, x + d) - reprojection_residual(v, x - d)) / (2 * h);
      }
      jtj += jac.transpose() * jac;
      jtr += jac.transpose() * r;
    }
    Eigen::Vector3d step = jtj.ldlt().solve(-jtr);
    if (!step.allFinite()) break;
    bool improved = false;
    for (int halving = 0; halving < 8; ++halving, step *= 0.5) {
      const double next = cost(x + step);
      if (next < current) {
        x += step;
        improved = current - next > 1e-12 * current;
        current = next;
        break;
      }
    }
    if (!improved) break;
  }
  return x;
}

}  // namespace

double triangulation_angle(const Eigen::Vector3d& c1, const Eigen::Vector3d& c2,
                           const Eigen::Vector3d& x) {
  const Eigen::Vector3d a = c1 - x, b = c2 - x;
  const double n = a.norm() * b.norm();
  if (!(n > 0)) return 0;
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegrees;
}

std::optional<Eigen::Vector3d> triangulate_dlt(std::span<const SfmPose> poses,
                                               std::span<const Eigen::Vector2d> normalized) {
  if (poses.size() != normalized.size()) {
    throw InvalidArgument("normalized", "needs one coordinate pair per pose");
  }
  if (poses.size() < 2) return std::nullopt;
  Eigen::MatrixXd a(2 * poses.size(), 4);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Eigen::Matrix<double, 3, 4> p;
    p.leftCols<3>() = poses[i].rotation.toRotationMatrix();
    p.col(3) = poses[i].translation;
    const auto r = static_cast<Eigen::Index>(2 * i);
    a.row(r) = normalized[i].x() * p.row(2) - p.row(0);
    a.row(r + 1) = normalized[i].y() * p.row(2) - p.row(1);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (!(std::abs(h[3]) > 1e-12 * h.head<3>().norm()) || !h.allFinite()) return std::nullopt;
  return Eigen::Vector3d(h.head<3>() / h[3]);
}

TriangulatedPoint triangulate_point(std::span<const TriangulationView> views,
                                    const TriangulationOptions& options) {
  TriangulatedPoint out;
  for (const auto& v : views) {
    if (v.camera == nullptr) throw InvalidArgument("views", "every view needs a camera");
  }
  if (views.size() < 2) return out;
  std::vector<SfmPose> poses;
  std::vector<Eigen::Vector2d> normalized;
  poses.reserve(views.size());
  normalized.reserve(views.size());
  for (const auto& v : views) {
    poses.push_back(v.pose);
    normalized.push_back(camera_pixel_to_normalized(*v.camera, v.pixel));
  }
  const auto x = triangulate_dlt(poses, normalized);
  if (!x) return out;
  out.position = *x;
  for (const auto& v : views) {
    if (!(v.pose.to_camera(out.position).z() > 0)) {
      out.status = TriangulationStatus::BehindCamera;
      return out;
    }
  }
  if (options.refine) out.position = refine(views, out.position, options.refine_iterations);
  std::vector<Eigen::Vector3d> centres;
  for (const auto& v : views) centres.push_back(v.pose.centre());
  for (std::size_t i = 0; i < centres.size(); ++i) {
    for (std::size_t j = i + 1; j < centres.size(); ++j) {
      out.angle = std::max(out.angle, triangulation_angle(centres[i], centres[j], out.position));
    }
  }
  double sum = 0;
  for (const auto& v : views) {
    const double e = reprojection_residual(v, out.position).norm();
    out.max_error = std::max(out.max_error, e);
    sum += e;
  }
  out.mean_error = sum / static_cast<double>(views.size());
  for (const auto& v : views) {
    if (!(v.pose.to_camera(out.position).z() > 0)) {
      out.status = TriangulationStatus::BehindCamera;
      return out;
    }
  }
  if (!(out.angle >= options.min_angle)) {
    out.status = TriangulationStatus::SmallAngle;
  } else if (!(out.max_error <= options.max_error)) {
    out.status = TriangulationStatus::LargeError;
  } else {
    out.status = TriangulationStatus::Ok;
  }
  return out;
}

}  // namespace cloudforge
