// Planes (free, across or along an axis) and lines: closed-form samples, PCA refits.
#include <cmath>

#include "segmentation/sac_least_squares.hpp"
#include "segmentation/sac_models.hpp"

namespace cloudforge::segmentation::detail {
namespace {

// Relative size below which a cross product or a difference counts as zero (a degenerate draw).
constexpr double kDegenerate = 1e-6;

std::optional<Coefficients> plane_through(const ModelSpec& spec, const Eigen::Vector3d& p0,
                                          const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  const Eigen::Vector3d a = p1 - p0, b = p2 - p0;
  Eigen::Vector3d n = a.cross(b);
  const double scale = a.norm() * b.norm();
  if (!(n.norm() > kDegenerate * scale) || !(scale > 0)) return std::nullopt;
  n.normalize();
  if (!plane_normal_allowed(spec, n)) return std::nullopt;
  return Coefficients{n.x(), n.y(), n.z(), -n.dot(p0), 0, 0, 0};
}

}  // namespace

std::optional<Coefficients> fit_sample_planar(const ModelSpec& spec, const SacPoints& points,
                                              std::span<const std::size_t> sample) {
  const Eigen::Vector3d p0 = points.point(sample[0]), p1 = points.point(sample[1]);
  if (spec.type == SacModel::Line) {
    const Eigen::Vector3d d = p1 - p0;
    if (!(d.norm() > kDegenerate * std::max(1.0, p0.norm()))) return std::nullopt;
    const Eigen::Vector3d u = d.normalized();
    return Coefficients{p0.x(), p0.y(), p0.z(), u.x(), u.y(), u.z(), 0};
  }
  return plane_through(spec, p0, p1, points.point(sample[2]));
}

std::optional<Coefficients> refit_planar(const ModelSpec& spec, const SacPoints& points,
                                         std::span<const std::size_t> members,
                                         const Coefficients& start) {
  const PrincipalAxes axes = principal_axes(points, members);
  if (spec.type == SacModel::Line) {
    Eigen::Vector3d u = axes.vectors.col(2);
    if (!(axes.values[2] > 0) || !u.allFinite()) return std::nullopt;
    if (u.dot(Eigen::Vector3d(start[3], start[4], start[5])) < 0) u = -u;
    const Eigen::Vector3d& c = axes.centroid;
    return Coefficients{c.x(), c.y(), c.z(), u.x(), u.y(), u.z(), 0};
  }
  // Collinear members leave the plane's normal undetermined.
  if (!(axes.values[1] > kDegenerate * kDegenerate * axes.values[2])) return std::nullopt;
  Eigen::Vector3d n = axes.vectors.col(0);
  if (!n.allFinite()) return std::nullopt;
  if (n.dot(Eigen::Vector3d(start[0], start[1], start[2])) < 0) n = -n;
  if (!plane_normal_allowed(spec, n)) return std::nullopt;
  return Coefficients{n.x(), n.y(), n.z(), -n.dot(axes.centroid), 0, 0, 0};
}

void distances_planar(const ModelSpec& spec, const Coefficients& m, const SacPoints& points,
                      std::size_t begin, std::size_t end, float* out) {
  const float* x = points.x.data();
  const float* y = points.y.data();
  const float* z = points.z.data();
  if (spec.type == SacModel::Line) {
    const auto px = static_cast<float>(m[0]), py = static_cast<float>(m[1]),
               pz = static_cast<float>(m[2]);
    const auto dx = static_cast<float>(m[3]), dy = static_cast<float>(m[4]),
               dz = static_cast<float>(m[5]);
    for (std::size_t i = begin; i < end; ++i) {
      const float ax = x[i] - px, ay = y[i] - py, az = z[i] - pz;
      const float cx = ay * dz - az * dy, cy = az * dx - ax * dz, cz = ax * dy - ay * dx;
      out[i - begin] = std::sqrt(cx * cx + cy * cy + cz * cz);
    }
    return;
  }
  const auto a = static_cast<float>(m[0]), b = static_cast<float>(m[1]),
             c = static_cast<float>(m[2]), d = static_cast<float>(m[3]);
  for (std::size_t i = begin; i < end; ++i) {
    out[i - begin] = std::abs(a * x[i] + b * y[i] + c * z[i] + d);
  }
  if (spec.normal_weight > 0) {
    const auto w = static_cast<float>(spec.normal_weight);
    for (std::size_t i = begin; i < end; ++i) {
      out[i - begin] =
          blend_normal(out[i - begin], w, points.nx[i], points.ny[i], points.nz[i], a, b, c);
    }
  }
}

}  // namespace cloudforge::segmentation::detail
