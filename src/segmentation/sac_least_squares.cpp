#include "segmentation/sac_least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace cloudforge::segmentation::detail {

PrincipalAxes principal_axes(const SacPoints& points, std::span<const std::size_t> members) {
  PrincipalAxes a;
  if (members.empty()) return a;
  for (std::size_t i : members) a.centroid += points.point(i);
  a.centroid /= static_cast<double>(members.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (std::size_t i : members) {
    const Eigen::Vector3d d = points.point(i) - a.centroid;
    c.noalias() += d * d.transpose();
  }
  c /= static_cast<double>(members.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(c);
  a.values = solver.eigenvalues();
  a.vectors = solver.eigenvectors();
  return a;
}

namespace {

double cost_of(const SacPoints& points, std::span<const std::size_t> members,
               const Residual& residual, const Eigen::VectorXd& x) {
  double sum = 0;
  for (std::size_t i : members) {
    const double r = residual(x, points.point(i));
    sum += r * r;
  }
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

}  // namespace

Eigen::VectorXd levenberg_marquardt(const SacPoints& points, std::span<const std::size_t> members,
                                    const Residual& residual, Eigen::VectorXd x, int iterations) {
  const Eigen::Index k = x.size();
  double cost = cost_of(points, members, residual, x);
  if (!std::isfinite(cost)) return x;
  double lambda = 1e-3;
  Eigen::VectorXd r0;
  for (int it = 0; it < iterations; ++it) {
    Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(k, k);
    Eigen::VectorXd jtr = Eigen::VectorXd::Zero(k);
    Eigen::VectorXd row(k);
    Eigen::VectorXd xh = x;
    for (std::size_t i : members) {
      const Eigen::Vector3d p = points.point(i);
      const double r = residual(x, p);
      for (Eigen::Index j = 0; j < k; ++j) {
        // Step relative to the parameter's size so metres and radians both get ~1e-7.
        const double h = 1e-7 * std::max(1.0, std::abs(x[j]));
        xh[j] = x[j] + h;
        row[j] = (residual(xh, p) - r) / h;
        xh[j] = x[j];
      }
      jtj.noalias() += row * row.transpose();
      jtr.noalias() += row * r;
    }
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * (jtj.diagonal().array() + 1e-12).matrix();
      const Eigen::VectorXd step = a.ldlt().solve(-jtr);
      if (!step.allFinite()) break;
      const Eigen::VectorXd candidate = x + step;
      const double c = cost_of(points, members, residual, candidate);
      if (c < cost) {
        const double gain = cost - c;
        x = candidate;
        cost = c;
        lambda = std::max(lambda / 3, 1e-9);
        improved = true;
        if (gain <= 1e-12 * cost) return x;  // converged: no meaningful decrease left
      } else {
        lambda *= 4;
      }
    }
    if (!improved) break;
  }
  return x;
}

void perpendicular_basis(const Eigen::Vector3d& a, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d helper =
      std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = a.cross(helper).normalized();
  v = a.cross(u);
}

}  // namespace cloudforge::segmentation::detail
