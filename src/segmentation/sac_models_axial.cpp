// Cylinders and cones: samples from points with their normals (the normals fix the axis),
// geometric least-squares refits over the axis, the radius or the half-angle.
#include <cmath>

#include <Eigen/LU>

#include "segmentation/sac_least_squares.hpp"
#include "segmentation/sac_models.hpp"

namespace cloudforge::segmentation::detail {
namespace {

constexpr double kDegenerate = 1e-6;

Eigen::Vector3d tilted(const Eigen::Vector3d& a0, const Eigen::Vector3d& u,
                       const Eigen::Vector3d& v, double alpha, double beta) {
  return (a0 + alpha * u + beta * v).normalized();
}

double cylinder_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& a, double r,
                         const Eigen::Vector3d& p) {
  const Eigen::Vector3d w = p - p0;
  return (w - w.dot(a) * a).norm() - r;
}

// Distance to the cone's surface in the half-plane through the axis and the point: to the
// generator line, or to the apex for points behind it (one nappe only).
double cone_distance(const Eigen::Vector3d& apex, const Eigen::Vector3d& a, double angle,
                     const Eigen::Vector3d& p) {
  const Eigen::Vector3d w = p - apex;
  const double h = w.dot(a);
  const double r = (w - h * a).norm();
  const double c = std::cos(angle), s = std::sin(angle);
  if (h * c + r * s < 0) return w.norm();
  return r * c - h * s;
}

std::optional<Coefficients> cylinder_through(const ModelSpec& spec, const SacPoints& points,
                                             std::span<const std::size_t> s) {
  const Eigen::Vector3d p1 = points.point(s[0]), p2 = points.point(s[1]);
  const Eigen::Vector3d n1 = points.normal(s[0]), n2 = points.normal(s[1]);
  Eigen::Vector3d a = n1.cross(n2);
  if (!(a.norm() > 1e-3) || !a.allFinite()) return std::nullopt;  // parallel normals: no axis
  a.normalize();
  // The axis passes nearest to both normal lines p + t n: the midpoint of their closest points.
  const Eigen::Vector3d w0 = p1 - p2;
  const double b = n1.dot(n2), d = n1.dot(w0), e = n2.dot(w0);
  const double denom = n1.squaredNorm() * n2.squaredNorm() - b * b;
  const double t1 = (b * e - n2.squaredNorm() * d) / denom;
  const double t2 = (n1.squaredNorm() * e - b * d) / denom;
  const Eigen::Vector3d p0 = 0.5 * ((p1 + t1 * n1) + (p2 + t2 * n2));
  const double r = 0.5 * (cylinder_distance(p0, a, 0, p1) + cylinder_distance(p0, a, 0, p2));
  if (!p0.allFinite() || !radius_allowed(spec, r)) return std::nullopt;
  return Coefficients{p0.x(), p0.y(), p0.z(), a.x(), a.y(), a.z(), r};
}

std::optional<Coefficients> cone_through(const ModelSpec& spec, const SacPoints& points,
                                         std::span<const std::size_t> s) {
  // The apex lies on the three tangent planes n_i . x = n_i . p_i.
  Eigen::Matrix3d m;
  Eigen::Vector3d rhs;
  for (int k = 0; k < 3; ++k) {
    const auto i = s[static_cast<std::size_t>(k)];
    m.row(k) = points.normal(i).transpose();
    rhs[k] = points.normal(i).dot(points.point(i));
  }
  if (!(std::abs(m.determinant()) > 1e-6)) return std::nullopt;
  const Eigen::Vector3d apex = m.partialPivLu().solve(rhs);
  // Unit steps from the apex toward each point end on a circle around the axis.
  Eigen::Vector3d e[3];
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d g = points.point(s[static_cast<std::size_t>(k)]) - apex;
    if (!(g.norm() > kDegenerate)) return std::nullopt;
    e[k] = g.normalized();
  }
  Eigen::Vector3d a = (e[1] - e[0]).cross(e[2] - e[0]);
  if (!(a.norm() > kDegenerate) || !a.allFinite()) return std::nullopt;
  a.normalize();
  if (a.dot(e[0] + e[1] + e[2]) < 0) a = -a;
  double angle = 0;
  for (const auto& g : e) angle += std::acos(std::min(1.0, g.dot(a))) / 3;
  if (!(angle > spec.min_half_angle && angle < spec.max_half_angle) || !(angle > 0) ||
      !(angle < M_PI / 2)) {
    return std::nullopt;
  }
  return Coefficients{apex.x(), apex.y(), apex.z(), a.x(), a.y(), a.z(), angle};
}

}  // namespace

std::optional<Coefficients> fit_sample_axial(const ModelSpec& spec, const SacPoints& points,
                                             std::span<const std::size_t> sample) {
  if (spec.type == SacModel::Cylinder) return cylinder_through(spec, points, sample);
  return cone_through(spec, points, sample);
}

std::optional<Coefficients> refit_axial(const ModelSpec& spec, const SacPoints& points,
                                        std::span<const std::size_t> members,
                                        const Coefficients& start) {
  const Eigen::Vector3d p0(start[0], start[1], start[2]), a0(start[3], start[4], start[5]);
  Eigen::Vector3d u, v;
  perpendicular_basis(a0, u, v);
  // x = (shift along u, shift along v, tilt along u, tilt along v, radius or half-angle): the
  // shift along the axis is left out (it changes nothing for a cylinder).
  Eigen::VectorXd x(6);
  x << 0, 0, 0, 0, start[6], 0;
  const bool cylinder = spec.type == SacModel::Cylinder;
  const auto origin = [&](const Eigen::VectorXd& q) -> Eigen::Vector3d {
    return p0 + q[0] * u + q[1] * v + (cylinder ? 0.0 : q[5]) * a0;
  };
  const auto residual = [&](const Eigen::VectorXd& q, const Eigen::Vector3d& p) {
    const Eigen::Vector3d a = tilted(a0, u, v, q[2], q[3]);
    return cylinder ? cylinder_distance(origin(q), a, q[4], p)
                    : cone_distance(origin(q), a, q[4], p);
  };
  if (cylinder) x.conservativeResize(5);
  x = levenberg_marquardt(points, members, residual, x);
  if (!x.allFinite()) return std::nullopt;
  const Eigen::Vector3d a = tilted(a0, u, v, x[2], x[3]);
  Eigen::Vector3d o = origin(x);
  if (cylinder) {
    if (!radius_allowed(spec, x[4])) return std::nullopt;
    // Report the axis point nearest the members' centroid (the sample's point is arbitrary).
    const Eigen::Vector3d c = principal_axes(points, members).centroid;
    o += (c - o).dot(a) * a;
  } else if (!(x[4] > spec.min_half_angle && x[4] < spec.max_half_angle && x[4] > 0 &&
               x[4] < M_PI / 2)) {
    return std::nullopt;
  }
  return Coefficients{o.x(), o.y(), o.z(), a.x(), a.y(), a.z(), x[4]};
}

void distances_axial(const ModelSpec& spec, const Coefficients& m, const SacPoints& points,
                     std::size_t begin, std::size_t end, float* out) {
  const auto px = static_cast<float>(m[0]), py = static_cast<float>(m[1]),
             pz = static_cast<float>(m[2]);
  const auto ax = static_cast<float>(m[3]), ay = static_cast<float>(m[4]),
             az = static_cast<float>(m[5]);
  const bool cylinder = spec.type == SacModel::Cylinder;
  const auto c = static_cast<float>(cylinder ? 1.0 : std::cos(m[6]));
  const auto s = static_cast<float>(cylinder ? 0.0 : std::sin(m[6]));
  const auto radius = static_cast<float>(m[6]);
  const auto w = static_cast<float>(spec.normal_weight);
  for (std::size_t i = begin; i < end; ++i) {
    const float vx = points.x[i] - px, vy = points.y[i] - py, vz = points.z[i] - pz;
    const float h = vx * ax + vy * ay + vz * az;
    const float qx = vx - h * ax, qy = vy - h * ay, qz = vz - h * az;
    const float r = std::sqrt(qx * qx + qy * qy + qz * qz);
    float d = 0;
    if (cylinder) {
      d = std::abs(r - radius);
    } else if (h * c + r * s < 0) {
      d = std::sqrt(vx * vx + vy * vy + vz * vz);
    } else {
      d = std::abs(r * c - h * s);
    }
    // The surface normal there: radial for a cylinder, tipped back by the half-angle for a cone.
    const float mx = c * qx / r - s * ax, my = c * qy / r - s * ay, mz = c * qz / r - s * az;
    out[i - begin] =
        w > 0 ? blend_normal(d, w, points.nx[i], points.ny[i], points.nz[i], mx, my, mz) : d;
  }
}

}  // namespace cloudforge::segmentation::detail
