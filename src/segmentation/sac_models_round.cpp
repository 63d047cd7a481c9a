// 3D circles and spheres: circumscribed samples, geometric least-squares refits.
#include <cmath>

#include <Eigen/LU>

#include "segmentation/sac_least_squares.hpp"
#include "segmentation/sac_models.hpp"

namespace cloudforge::segmentation::detail {
namespace {

constexpr double kDegenerate = 1e-6;

// The unit normal n0 tilted by (alpha, beta) along its perpendicular basis (u, v).
Eigen::Vector3d tilted(const Eigen::Vector3d& n0, const Eigen::Vector3d& u,
                       const Eigen::Vector3d& v, double alpha, double beta) {
  return (n0 + alpha * u + beta * v).normalized();
}

double circle_distance(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& n,
                       const Eigen::Vector3d& p) {
  const Eigen::Vector3d v = p - c;
  const double h = v.dot(n);
  const double q = (v - h * n).norm();
  return std::sqrt(h * h + (q - r) * (q - r));
}

std::optional<Coefficients> circle_through(const ModelSpec& spec, const Eigen::Vector3d& p0,
                                           const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  const Eigen::Vector3d a = p1 - p0, b = p2 - p0;
  const Eigen::Vector3d n = a.cross(b);
  const double n2 = n.squaredNorm();
  if (!(std::sqrt(n2) > kDegenerate * a.norm() * b.norm()) || !(n2 > 0)) return std::nullopt;
  const Eigen::Vector3d c =
      p0 + (a.squaredNorm() * b.cross(n) + b.squaredNorm() * n.cross(a)) / (2 * n2);
  const double r = (c - p0).norm();
  if (!radius_allowed(spec, r)) return std::nullopt;
  const Eigen::Vector3d u = n.normalized();
  return Coefficients{c.x(), c.y(), c.z(), r, u.x(), u.y(), u.z()};
}

std::optional<Coefficients> sphere_through(const ModelSpec& spec, const SacPoints& points,
                                           std::span<const std::size_t> s) {
  const Eigen::Vector3d p0 = points.point(s[0]);
  Eigen::Matrix3d m;
  Eigen::Vector3d rhs;
  double scale = 1;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d pk = points.point(s[static_cast<std::size_t>(k) + 1]);
    const Eigen::Vector3d d = pk - p0;
    m.row(k) = 2 * d.transpose();
    rhs[k] = pk.squaredNorm() - p0.squaredNorm();
    scale *= 2 * d.norm();
  }
  // Coplanar samples make the system singular (relative to the edge lengths).
  if (!(std::abs(m.determinant()) > kDegenerate * scale)) return std::nullopt;
  const Eigen::Vector3d c = m.partialPivLu().solve(rhs);
  const double r = (c - p0).norm();
  if (!c.allFinite() || !radius_allowed(spec, r)) return std::nullopt;
  return Coefficients{c.x(), c.y(), c.z(), r, 0, 0, 0};
}

}  // namespace

std::optional<Coefficients> fit_sample_round(const ModelSpec& spec, const SacPoints& points,
                                             std::span<const std::size_t> sample) {
  if (spec.type == SacModel::Sphere) return sphere_through(spec, points, sample);
  return circle_through(spec, points.point(sample[0]), points.point(sample[1]),
                        points.point(sample[2]));
}

std::optional<Coefficients> refit_round(const ModelSpec& spec, const SacPoints& points,
                                        std::span<const std::size_t> members,
                                        const Coefficients& start) {
  if (spec.type == SacModel::Sphere) {
    Eigen::VectorXd x(4);
    x << start[0], start[1], start[2], start[3];
    x = levenberg_marquardt(
        points, members,
        [](const Eigen::VectorXd& q, const Eigen::Vector3d& p) {
          return (p - Eigen::Vector3d(q[0], q[1], q[2])).norm() - q[3];
        },
        x);
    if (!x.allFinite() || !radius_allowed(spec, x[3])) return std::nullopt;
    return Coefficients{x[0], x[1], x[2], x[3], 0, 0, 0};
  }
  const Eigen::Vector3d n0(start[4], start[5], start[6]);
  Eigen::Vector3d u, v;
  perpendicular_basis(n0, u, v);
  Eigen::VectorXd x(6);
  x << start[0], start[1], start[2], start[3], 0, 0;
  x = levenberg_marquardt(
      points, members,
      [&](const Eigen::VectorXd& q, const Eigen::Vector3d& p) {
        return circle_distance({q[0], q[1], q[2]}, q[3], tilted(n0, u, v, q[4], q[5]), p);
      },
      x);
  const Eigen::Vector3d n = tilted(n0, u, v, x[4], x[5]);
  if (!x.allFinite() || !n.allFinite() || !radius_allowed(spec, x[3])) return std::nullopt;
  return Coefficients{x[0], x[1], x[2], x[3], n.x(), n.y(), n.z()};
}

void distances_round(const ModelSpec& spec, const Coefficients& m, const SacPoints& points,
                     std::size_t begin, std::size_t end, float* out) {
  const float* x = points.x.data();
  const float* y = points.y.data();
  const float* z = points.z.data();
  const auto cx = static_cast<float>(m[0]), cy = static_cast<float>(m[1]),
             cz = static_cast<float>(m[2]), r = static_cast<float>(m[3]);
  if (spec.type == SacModel::Circle3D) {
    const auto nx = static_cast<float>(m[4]), ny = static_cast<float>(m[5]),
               nz = static_cast<float>(m[6]);
    for (std::size_t i = begin; i < end; ++i) {
      const float vx = x[i] - cx, vy = y[i] - cy, vz = z[i] - cz;
      const float h = vx * nx + vy * ny + vz * nz;
      const float qx = vx - h * nx, qy = vy - h * ny, qz = vz - h * nz;
      const float q = std::sqrt(qx * qx + qy * qy + qz * qz) - r;
      out[i - begin] = std::sqrt(h * h + q * q);
    }
    return;
  }
  const auto w = static_cast<float>(spec.normal_weight);
  for (std::size_t i = begin; i < end; ++i) {
    const float vx = x[i] - cx, vy = y[i] - cy, vz = z[i] - cz;
    const float len = std::sqrt(vx * vx + vy * vy + vz * vz);
    const float d = std::abs(len - r);
    out[i - begin] = w > 0 ? blend_normal(d, w, points.nx[i], points.ny[i], points.nz[i], vx / len,
                                          vy / len, vz / len)
                           : d;
  }
}

}  // namespace cloudforge::segmentation::detail
