#include "cloudforge/registration/information.hpp"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/search/kdtree.hpp"

namespace cloudforge {
namespace {

// d(Exp(delta) x)/d(rotation part) at delta = 0 is -[x]x.
Eigen::Matrix3d minus_cross(const Eigen::Vector3d& x) {
  Eigen::Matrix3d m;
  m << 0, x.z(), -x.y(), -x.z(), 0, x.x(), x.y(), -x.x(), 0;
  return m;
}

Matrix6d pair_information(const Eigen::Vector3d& q, const Eigen::Vector3f* normal) {
  Eigen::Matrix<double, 3, 6> g;
  g << minus_cross(q), Eigen::Matrix3d::Identity();
  if (normal == nullptr) return g.transpose() * g;
  const Eigen::Matrix<double, 1, 6> row = normal->cast<double>().transpose() * g;
  return row.transpose() * row;
}

}  // namespace

Matrix6d estimate_information_matrix(const PointCloud& source, const PointCloud& target,
                                     const Eigen::Isometry3d& source_to_target,
                                     double max_correspondence_distance,
                                     InformationResidual residual) {
  if (!(max_correspondence_distance > 0) || !std::isfinite(max_correspondence_distance)) {
    throw InvalidArgument("max_correspondence_distance", "must be a finite distance > 0 metres");
  }
  if (auto why = not_rigid(source_to_target.matrix())) {
    throw InvalidArgument("source_to_target", "is not rigid: " + *why);
  }
  const bool to_plane = residual == InformationResidual::PointToPlane;
  if (to_plane && !target.has_normals()) {
    throw InvalidArgument("target",
                          "point-to-plane information needs target normals "
                          "(compute them with features' estimate_normals)");
  }
  std::vector<Eigen::Vector3f> moved(source.size());
  for (std::size_t i = 0; i < source.size(); ++i) {
    moved[i] = (source_to_target * source.points[i].cast<double>()).cast<float>();
  }
  const KdTree tree(target.points);
  const NeighborLists nearest = tree.search_all(moved, Neighborhood::knn(1));
  const double max2 = max_correspondence_distance * max_correspondence_distance;
  // Fixed chunks summed left to right: the same bits whatever the thread count.
  return parallel_reduce(
      moved.size(), 4096, Matrix6d(Matrix6d::Zero()),
      [&](std::size_t b, std::size_t e) {
        Matrix6d sum = Matrix6d::Zero();
        for (std::size_t i = b; i < e; ++i) {
          const auto n = nearest.of(i);
          if (n.empty() || !(n[0].squared_distance <= max2)) continue;
          const Eigen::Vector3f* normal = to_plane ? &target.normals[n[0].index] : nullptr;
          if (normal != nullptr && !is_finite(*normal)) continue;
          sum += pair_information(target.points[n[0].index].cast<double>(), normal);
        }
        return sum;
      },
      [](const Matrix6d& a, const Matrix6d& b) -> Matrix6d { return a + b; });
}

Matrix6d point_to_point_information(std::span<const Eigen::Vector3f> q) {
  return parallel_reduce(
      q.size(), 4096, Matrix6d(Matrix6d::Zero()),
      [&](std::size_t b, std::size_t e) {
        Matrix6d sum = Matrix6d::Zero();
        for (std::size_t i = b; i < e; ++i) sum += pair_information(q[i].cast<double>(), nullptr);
        return sum;
      },
      [](const Matrix6d& a, const Matrix6d& b) -> Matrix6d { return a + b; });
}

DegenerateDirections degenerate_directions(const Matrix6d& information, double relative_threshold) {
  if (!information.allFinite()) throw InvalidArgument("information", "must be finite");
  if (!(relative_threshold >= 0 && relative_threshold < 1)) {
    throw InvalidArgument("relative_threshold", "must be in [0, 1)");
  }
  const Matrix6d symmetric = 0.5 * (information + information.transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(symmetric);
  DegenerateDirections out;
  out.eigenvalues = solver.eigenvalues();
  const double largest = out.eigenvalues(5);
  for (int k = 0; k < 6; ++k) {
    if (out.eigenvalues(k) <= relative_threshold * largest) {
      Vector6d v = solver.eigenvectors().col(k);
      // A sign rule, so the same matrix always reports the same vector.
      Eigen::Index biggest = 0;
      v.cwiseAbs().maxCoeff(&biggest);
      if (v(biggest) < 0) v = -v;
      out.directions.push_back(v);
    }
  }
  return out;
}

}  // namespace cloudforge
