#pragma once
// Garland-Heckbert error quadrics: the sum of squared distances to a set of weighted planes as a
// symmetric 4x4 matrix (10 doubles), and the point that minimises it.
#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace cloudforge::mesh::detail {

struct Quadric {
  // Upper triangle of [A b; b^T c], row-major: a00 a01 a02 b0 a11 a12 b1 a22 b2 c.
  std::array<double, 10> m{};

  // w * (n . x + d)^2 for the plane n . x + d = 0 (n unit length).
  static Quadric plane(const Eigen::Vector3d& n, double d, double w) {
    Quadric q;
    q.m = {w * n.x() * n.x(), w * n.x() * n.y(), w * n.x() * n.z(), w * n.x() * d,
           w * n.y() * n.y(), w * n.y() * n.z(), w * n.y() * d,     w * n.z() * n.z(),
           w * n.z() * d,     w * d * d};
    return q;
  }
  Quadric& operator+=(const Quadric& o) {
    for (int i = 0; i < 10; ++i) m[i] += o.m[i];
    return *this;
  }
  friend Quadric operator+(Quadric a, const Quadric& b) { return a += b; }

  double error(const Eigen::Vector3d& p) const {
    const double x = p.x(), y = p.y(), z = p.z();
    return m[0] * x * x + 2 * m[1] * x * y + 2 * m[2] * x * z + 2 * m[3] * x + m[4] * y * y +
           2 * m[5] * y * z + 2 * m[6] * y + m[7] * z * z + 2 * m[8] * z + m[9];
  }
  // Sum of the plane weights (the trace of A is that for unit normals).
  double weight() const { return m[0] + m[4] + m[7]; }

  // The minimiser of the error, or false when A is (nearly) singular: planar or cylindrical
  // neighbourhoods, whose minimisers form a plane or a line.
  bool minimizer(Eigen::Vector3d& out) const {
    Eigen::Matrix3d a;
    a << m[0], m[1], m[2], m[1], m[4], m[5], m[2], m[5], m[7];
    const double scale = weight();
    if (!(scale > 0)) return false;
    const double det = a.determinant();
    // Relative to the trace's cube: the product of the eigenvalue ratios.
    if (!(std::abs(det) > 1e-9 * scale * scale * scale)) return false;
    out = a.inverse() * Eigen::Vector3d(-m[3], -m[6], -m[8]);
    return out.allFinite();
  }

  // The minimiser nearest `start` (a pseudo-inverse step): along directions whose eigenvalue is
  // below `relative` times the largest the error is flat, and the point stays at `start`.
  Eigen::Vector3d minimizer_near(const Eigen::Vector3d& start, double relative) const {
    Eigen::Matrix3d a;
    a << m[0], m[1], m[2], m[1], m[4], m[5], m[2], m[5], m[7];
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(a);
    const Eigen::Vector3d residual = -Eigen::Vector3d(m[3], m[6], m[8]) - a * start;
    const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
    Eigen::Vector3d x = start;
    for (int i = 0; i < 3; ++i) {
      const double lambda = eigen.eigenvalues()[i];
      if (!(lambda > relative * largest)) continue;
      const Eigen::Vector3d v = eigen.eigenvectors().col(i);
      x += v * (v.dot(residual) / lambda);
    }
    return x.allFinite() ? x : start;
  }
};

}  // namespace cloudforge::mesh::detail
