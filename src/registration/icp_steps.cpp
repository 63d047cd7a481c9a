// The step of each ICP metric. The linearised metrics solve a 6x6 Gauss-Newton system for a small
// motion about the paired source points' centroid (rotations scaled by the cloud's radius so the
// system is well conditioned far from the origin); directions the pairs leave unconstrained are
// not moved along.
#include <cmath>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/registration/similarity.hpp"
#include "registration/icp_steps.hpp"

namespace cloudforge::registration::detail {
namespace {

constexpr double kSolverRelativeEigenvalue = 1e-9;  // below this (vs the largest) a direction is
                                                    // left alone by the solver

struct System {
  Matrix6d h = Matrix6d::Zero();  // sum w J^T J
  Vector6d g = Vector6d::Zero();  // sum w J^T r
  System operator+(const System& o) const { return {h + o.h, g + o.g}; }
  void add(const Vector6d& j, double r, double w) {
    h.noalias() += w * j * j.transpose();
    g.noalias() += w * r * j;
  }
};

Eigen::Vector3d moved(const IcpCloud& c, std::size_t i, const SimilarityTransform& t) {
  return t.apply(c.points[i].cast<double>());
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// A row for residual a . (p - q) with the motion x -> R (x - c) + c + t: J = [(p - c) x a, a].
Vector6d plane_row(const Eigen::Vector3d& p_centred, const Eigen::Vector3d& a) {
  Vector6d j;
  j << p_centred.cross(a), a;
  return j;
}

// The weighted centroid of the moved source points of the pairs.
Eigen::Vector3d pair_centroid(const IcpCloud& s, const SimilarityTransform& t, const Pairs& p,
                              const std::vector<double>& w) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    sum += w[k] * moved(s, p.source[k], t);
    total += w[k];
  }
  return total > 0 ? Eigen::Vector3d(sum / total) : Eigen::Vector3d::Zero();
}

// The RMS distance of the moved source points from `c`: the length scale of rotations.
double pair_radius(const IcpCloud& s, const SimilarityTransform& t, const Pairs& p,
                   const Eigen::Vector3d& c) {
  double sum = 0;
  for (std::size_t k = 0; k < p.size(); ++k) sum += (moved(s, p.source[k], t) - c).squaredNorm();
  return std::max(std::sqrt(sum / static_cast<double>(std::max<std::size_t>(1, p.size()))), 1e-9);
}

// Minimises |J x + r|^2 within the directions the system constrains: x = -H^+ g with H's tiny
// eigenvalues dropped. `radius` makes rotations and translations comparable.
Vector6d solve(const System& s, double radius) {
  Vector6d scale;
  scale << radius, radius, radius, 1, 1, 1;
  const Matrix6d h = scale.cwiseInverse().asDiagonal() * s.h * scale.cwiseInverse().asDiagonal();
  const Vector6d g = scale.cwiseInverse().asDiagonal() * s.g;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(h);
  const double largest = eig.eigenvalues().maxCoeff();
  if (!(largest > 0)) throw InvalidArgument("pairs", "constrain no motion");
  Vector6d x = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    const double l = eig.eigenvalues()[k];
    if (l <= kSolverRelativeEigenvalue * largest) continue;
    const Vector6d v = eig.eigenvectors().col(k);
    x -= v * (v.dot(g) / l);
  }
  return scale.cwiseInverse().asDiagonal() * x;
}

// The motion x -> R(w) (x - c) + c + t, composed after `current`.
SimilarityTransform apply_motion(const SimilarityTransform& current, const Vector6d& x,
                                 const Eigen::Vector3d& c) {
  const Eigen::Vector3d w = x.head<3>();
  const double angle = w.norm();
  const Eigen::Matrix3d r =
      angle > 0 ? Eigen::AngleAxisd(angle, w / angle).matrix() : Eigen::Matrix3d::Identity();
  SimilarityTransform out = current;
  out.rotation = r * current.rotation;
  out.translation = r * (current.translation - c) + c + x.tail<3>();
  return out;
}

template <typename Row>
System accumulate(std::size_t n, Row row) {
  return parallel_reduce(
      n, 1024, System{},
      [&](std::size_t b, std::size_t e) {
        System s;
        for (std::size_t k = b; k < e; ++k) row(k, s);
        return s;
      },
      [](const System& a, const System& b) { return a + b; });
}

// GICP's combined information of a pair, scaled so the along-normal residual is in metres.
Eigen::Matrix3d gicp_information(const IcpCloud& s, const IcpCloud& d, std::size_t i, std::size_t j,
                                 const Eigen::Matrix3d& r) {
  const Eigen::Matrix3d c = d.covariances[j] + r * s.covariances[i] * r.transpose();
  return 2e-3 * c.inverse();
}

SimilarityTransform point_to_point_step(const IcpCloud& s, const IcpCloud& d, const Pairs& p,
                                        const IcpOptions& o, const std::vector<double>& w) {
  std::vector<Eigen::Vector3f> a(p.size()), b(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    a[k] = s.points[p.source[k]];
    b[k] = d.points[p.target[k]];
  }
  return estimate_similarity(a, b, w, {.with_scale = o.with_scale}).transform;
}

SimilarityTransform linear_step(const IcpCloud& s, const IcpCloud& d, const SimilarityTransform& t,
                                const Pairs& p, const IcpOptions& o, const std::vector<double>& w) {
  const Eigen::Vector3d c = pair_centroid(s, t, p, w);
  const double lambda = o.photometric_weight;
  const System sys = accumulate(p.size(), [&](std::size_t k, System& acc) {
    const std::size_t i = p.source[k], j = p.target[k];
    const Eigen::Vector3d pm = moved(s, i, t), q = d.points[j].cast<double>();
    switch (o.metric) {
      case IcpMetric::PointToPlane: {
        const Eigen::Vector3d n = d.normals[j].cast<double>();
        acc.add(plane_row(pm - c, n), n.dot(pm - q), w[k]);
        break;
      }
      case IcpMetric::Colored: {
        const Eigen::Vector3d n = d.normals[j].cast<double>(), grad = d.gradients[j];
        acc.add(plane_row(pm - c, n), n.dot(pm - q), w[k] * (1 - lambda));
        const double r = d.intensity[j] + grad.dot(pm - q) - s.intensity[i];
        acc.add(plane_row(pm - c, grad), r, w[k] * lambda);
        break;
      }
      case IcpMetric::Generalized: {
        const Eigen::Matrix3d m = gicp_information(s, d, i, j, t.rotation);
        Eigen::Matrix<double, 3, 6> jac;
        jac << -skew(pm - c), Eigen::Matrix3d::Identity();
        acc.h.noalias() += w[k] * jac.transpose() * m * jac;
        acc.g.noalias() += w[k] * jac.transpose() * (m * (pm - q));
        break;
      }
      default:
        break;
    }
  });
  return apply_motion(t, solve(sys, pair_radius(s, t, p, c)), c);
}

// Rusinkiewicz 2019: both clouds rotate halfway towards each other about their centroids, so
// the linearisation holds for larger rotations; the composed motion is R T R.
SimilarityTransform symmetric_step(const IcpCloud& s, const IcpCloud& d,
                                   const SimilarityTransform& t, const Pairs& p,
                                   const std::vector<double>& w) {
  const Eigen::Vector3d cp = pair_centroid(s, t, p, w);
  Eigen::Vector3d cq = Eigen::Vector3d::Zero();
  double total = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    cq += w[k] * d.points[p.target[k]].cast<double>();
    total += w[k];
  }
  if (total > 0) cq /= total;
  const System sys = accumulate(p.size(), [&](std::size_t k, System& acc) {
    const std::size_t i = p.source[k], j = p.target[k];
    const Eigen::Vector3d pc = moved(s, i, t) - cp, qc = d.points[j].cast<double>() - cq;
    const Eigen::Vector3d n =
        t.rotation * s.normals[i].cast<double>() + d.normals[j].cast<double>();
    Vector6d row;
    row << (pc + qc).cross(n), n;
    acc.add(row, n.dot(pc - qc), w[k]);
  });
  const Vector6d x = solve(sys, pair_radius(s, t, p, cp));
  const Eigen::Vector3d a = x.head<3>();
  const double theta = std::atan(a.norm());
  const Eigen::Matrix3d half = a.norm() > 0 ? Eigen::AngleAxisd(theta, a.normalized()).matrix()
                                            : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d shift = x.tail<3>() * std::cos(theta);
  SimilarityTransform out = t;
  out.rotation = half * half * t.rotation;
  out.translation = half * (half * (t.translation - cp) + shift) + cq;
  return out;
}

}  // namespace

std::vector<double> pair_residuals(const IcpCloud& s, const IcpCloud& d,
                                   const SimilarityTransform& t, const Pairs& p,
                                   const IcpOptions& o) {
  std::vector<double> r(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::size_t i = p.source[k], j = p.target[k];
    const Eigen::Vector3d diff = moved(s, i, t) - d.points[j].cast<double>();
    switch (o.metric) {
      case IcpMetric::PointToPlane:
      case IcpMetric::Colored:
        r[k] = std::abs(d.normals[j].cast<double>().dot(diff));
        break;
      case IcpMetric::Symmetric: {
        const Eigen::Vector3d n =
            t.rotation * s.normals[i].cast<double>() + d.normals[j].cast<double>();
        r[k] = n.norm() > 1e-12 ? std::abs(n.normalized().dot(diff)) : diff.norm();
        break;
      }
      case IcpMetric::Generalized:
        r[k] = std::sqrt(std::max(0.0, diff.dot(gicp_information(s, d, i, j, t.rotation) * diff)));
        break;
      default:
        r[k] = p.distance[k];
    }
  }
  return r;
}

SimilarityTransform icp_step(const IcpCloud& s, const IcpCloud& d, const SimilarityTransform& t,
                             const Pairs& p, const IcpOptions& o, double kernel_scale) {
  std::vector<double> w(p.size(), 1.0);
  if (o.kernel != RobustKernel::None) {
    const std::vector<double> r = pair_residuals(s, d, t, p, o);
    for (std::size_t k = 0; k < p.size(); ++k) w[k] = robust_weight(o.kernel, r[k], kernel_scale);
  }
  switch (o.metric) {
    case IcpMetric::PointToPoint:
      return point_to_point_step(s, d, p, o, w);
    case IcpMetric::Symmetric:
      return symmetric_step(s, d, t, p, w);
    default:
      return linear_step(s, d, t, p, o, w);
  }
}

std::vector<Vector6d> unconstrained_directions(const IcpCloud& s, const IcpCloud& d,
                                               const SimilarityTransform& t, const Pairs& p,
                                               double radius, double relative) {
  if (d.normals.empty() || p.size() == 0) return {};
  const Eigen::Vector3d c = pair_centroid(s, t, p, std::vector<double>(p.size(), 1.0));
  System sys = accumulate(p.size(), [&](std::size_t k, System& acc) {
    const Eigen::Vector3d n = d.normals[p.target[k]].cast<double>();
    if (n.allFinite()) acc.add(plane_row(moved(s, p.source[k], t) - c, n), 0, 1);
  });
  Vector6d scale;
  scale << radius, radius, radius, 1, 1, 1;
  const Matrix6d h = scale.cwiseInverse().asDiagonal() * sys.h * scale.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(h);
  const double largest = eig.eigenvalues().maxCoeff();
  std::vector<Vector6d> out;
  for (int k = 0; k < 6; ++k) {
    if (eig.eigenvalues()[k] <= relative * largest) out.push_back(eig.eigenvectors().col(k));
  }
  return out;
}

}  // namespace cloudforge::registration::detail
