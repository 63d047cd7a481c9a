// Principal curvatures: a least-squares fit of the shape operator per point.
#include "cloudforge/features/principal_curvatures.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "features/feature_common.hpp"

namespace cloudforge {

PrincipalCurvatures estimate_principal_curvatures(const PointCloud& cloud,
                                                  const PrincipalCurvatureOptions& options,
                                                  const Progress& progress) {
  features::detail::check_feature_input(cloud, options.neighborhood);
  const std::size_t n = cloud.size();
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  PrincipalCurvatures r;
  r.k1.assign(n, kNaN);
  r.k2.assign(n, kNaN);
  r.direction1.assign(n, Eigen::Vector3f::Constant(kNaN));
  const std::span<const Eigen::Vector3f> points(cloud.points);
  const auto& normals = cloud.normals;
  features::detail::for_each_neighborhood(
      points, options.neighborhood, progress, 0.0, 1.0,
      [&](std::size_t p, std::span<const Neighbor> hood) {
        if (!is_finite(points[p]) || !normals[p].allFinite()) return;
        const Eigen::Vector3d nq = normals[p].cast<double>().normalized();
        const Eigen::Vector3d u = nq.unitOrthogonal(), v = nq.cross(u);
        const Eigen::Vector3d q = points[p].cast<double>();
        // Normal equations of  a du + b dv = gu,  b du + c dv = gv  in (a, b, c).
        Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
        Eigen::Vector3d atb = Eigen::Vector3d::Zero();
        double scale = 0;
        for (const Neighbor& nb : hood) {
          if (nb.index == p || !normals[nb.index].allFinite()) continue;
          Eigen::Vector3d nj = normals[nb.index].cast<double>().normalized();
          if (nj.dot(nq) < 0) nj = -nj;
          const Eigen::Vector3d d = points[nb.index].cast<double>() - q, g = nj - nq;
          const double du = d.dot(u), dv = d.dot(v), gu = g.dot(u), gv = g.dot(v);
          const Eigen::Vector3d r1(du, dv, 0), r2(0, du, dv);
          ata += r1 * r1.transpose() + r2 * r2.transpose();
          atb += r1 * gu + r2 * gv;
          scale += du * du + dv * dv;
        }
        if (!(scale > 0)) return;
        // The tangent offsets must span the plane: the normal matrix' conditioning tells.
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> check(ata, Eigen::EigenvaluesOnly);
        if (!(check.eigenvalues()(0) > 1e-9 * check.eigenvalues()(2))) return;
        const Eigen::Vector3d abc = ata.ldlt().solve(atb);
        Eigen::Matrix2d s;
        s << abc(0), abc(1), abc(1), abc(2);
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
        es.computeDirect(s);
        const Eigen::Vector2d e1 = es.eigenvectors().col(1);
        r.k1[p] = static_cast<float>(es.eigenvalues()(1));
        r.k2[p] = static_cast<float>(es.eigenvalues()(0));
        r.direction1[p] = (e1.x() * u + e1.y() * v).normalized().cast<float>();
      });
  for (std::size_t i = 0; i < n; ++i) r.invalid += std::isnan(r.k1[i]) ? 1 : 0;
  return r;
}

PrincipalCurvatures add_principal_curvatures(PointCloud& cloud,
                                             const PrincipalCurvatureOptions& options,
                                             const Progress& progress) {
  PrincipalCurvatures r = estimate_principal_curvatures(cloud, options, progress);
  const std::size_t n = cloud.size();
  auto k1 = cloud.extra.add("k1", ScalarType::Float32, 1, n).as<float>();
  auto k2 = cloud.extra.add("k2", ScalarType::Float32, 1, n).as<float>();
  auto d = cloud.extra.add("k1_direction", ScalarType::Float32, 3, n).as<float>();
  for (std::size_t i = 0; i < n; ++i) {
    k1[i] = r.k1[i];
    k2[i] = r.k2[i];
    for (int c = 0; c < 3; ++c) d[i * 3 + static_cast<std::size_t>(c)] = r.direction1[i][c];
  }
  return r;
}

}  // namespace cloudforge
