#pragma once
// Private to features/: the neighbourhood covariance and its 3x3 symmetric eigen-decomposition.
#include <cmath>
#include <span>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "cloudforge/search/kdtree.hpp"

namespace cloudforge::features::detail {

struct Covariance {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Zero();  // population covariance (divided by n)
  std::size_t count = 0;
};

// Two passes in double: the centroid, then the covariance of the centred points, so a cloud far
// from the origin (georeferenced scans) loses no precision to cancellation.
inline Covariance covariance_of(std::span<const Eigen::Vector3f> points,
                                std::span<const Neighbor> neighbors) {
  Covariance c;
  c.count = neighbors.size();
  if (c.count == 0) return c;
  for (const Neighbor& nb : neighbors) c.centroid += points[nb.index].cast<double>();
  c.centroid /= static_cast<double>(c.count);
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  for (const Neighbor& nb : neighbors) {
    const Eigen::Vector3d d = points[nb.index].cast<double>() - c.centroid;
    xx += d.x() * d.x();
    xy += d.x() * d.y();
    xz += d.x() * d.z();
    yy += d.y() * d.y();
    yz += d.y() * d.z();
    zz += d.z() * d.z();
  }
  const double inv = 1.0 / static_cast<double>(c.count);
  c.matrix << xx * inv, xy * inv, xz * inv, xy * inv, yy * inv, yz * inv, xz * inv, yz * inv,
      zz * inv;
  return c;
}

struct Eigen3 {
  Eigen::Vector3d values;   // ascending
  Eigen::Matrix3d vectors;  // columns, unit length, matching values
};

// Closed form (Eigen's computeDirect) on the matrix scaled to unit trace, checked by its residual;
// the rare neighbourhood where the closed form is inaccurate (two nearly equal eigenvalues next to
// the one we want) falls back to the iterative QL solver. The smallest eigenvalue is then taken as
// the Rayleigh quotient of its vector, which is accurate even when it is tiny next to the others.
inline Eigen3 symmetric_eigen(const Eigen::Matrix3d& m) {
  Eigen3 r;
  const double scale = m.diagonal().cwiseAbs().maxCoeff();
  if (!(scale > 0) || !std::isfinite(scale)) {
    r.values.setZero();
    r.vectors.setIdentity();
    return r;
  }
  const Eigen::Matrix3d a = m / scale;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(a);
  r.values = solver.eigenvalues();
  r.vectors = solver.eigenvectors();
  const double residual = (a * r.vectors.col(0) - r.values(0) * r.vectors.col(0)).norm();
  if (!(residual <= 1e-9) || !r.vectors.allFinite()) {
    solver.compute(a);
    r.values = solver.eigenvalues();
    r.vectors = solver.eigenvectors();
  }
  const Eigen::Vector3d n = r.vectors.col(0);
  r.values(0) = std::max(0.0, n.dot(a * n));
  r.values *= scale;
  return r;
}

}  // namespace cloudforge::features::detail
