#include "registration/icp_cloud.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/filters/voxel_grid.hpp"

namespace cloudforge::registration::detail {
namespace {

constexpr double kPlaneEpsilon = 1e-3;  // GICP: a local covariance's normal variance vs 1 in-plane

bool needs_colors(const IcpOptions& o) {
  return o.metric == IcpMetric::Colored;
}

// Local covariances of every point from its nearest neighbours, with the eigenvalues replaced by
// (eps, 1, 1): each point becomes a small disc along its surface (Segal et al.'s regularisation).
std::vector<Eigen::Matrix3d> plane_covariances(const std::vector<Eigen::Vector3f>& points,
                                               std::size_t k) {
  const KdTree tree(points);
  const NeighborLists hoods = tree.search_all(points, Neighborhood::knn(k));
  std::vector<Eigen::Matrix3d> out(points.size());
  parallel_for(points.size(), 256, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const auto hood = hoods.of(i);
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& n : hood) mean += points[n.index].cast<double>();
      mean /= static_cast<double>(hood.size());
      Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
      for (const auto& n : hood) {
        const Eigen::Vector3d d = points[n.index].cast<double>() - mean;
        c += d * d.transpose();
      }
      if (hood.size() < 3) {
        out[i] = Eigen::Matrix3d::Identity();
        continue;
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);
      const Eigen::Matrix3d u = eig.eigenvectors();  // ascending eigenvalues: column 0 = normal
      out[i] = u * Eigen::Vector3d(kPlaneEpsilon, 1, 1).asDiagonal() * u.transpose();
    }
  });
  return out;
}

// The intensity gradient of every point within its tangent plane, by least squares over its
// neighbours' intensity differences (Park et al. 2017, eq. 10; the gradient is kept orthogonal
// to the normal by solving in a tangent basis).
std::vector<Eigen::Vector3d> tangent_gradients(const IcpCloud& c, std::size_t k) {
  const NeighborLists hoods = c.tree->search_all(c.points, Neighborhood::knn(k));
  std::vector<Eigen::Vector3d> out(c.points.size(), Eigen::Vector3d::Zero());
  parallel_for(c.points.size(), 256, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Eigen::Vector3d n = c.normals[i].cast<double>();
      const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
      Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
      Eigen::Vector2d y = Eigen::Vector2d::Zero();
      for (const auto& nb : hoods.of(i)) {
        if (nb.index == i) continue;
        const Eigen::Vector3d d = (c.points[nb.index] - c.points[i]).cast<double>();
        const Eigen::Vector2d uv(u.dot(d), v.dot(d));
        a += uv * uv.transpose();
        y += uv * (static_cast<double>(c.intensity[nb.index]) - c.intensity[i]);
      }
      if (std::abs(a.determinant()) < 1e-18) continue;  // too few or collinear neighbours
      const Eigen::Vector2d g = a.ldlt().solve(y);
      out[i] = g[0] * u + g[1] * v;
    }
  });
  return out;
}

}  // namespace

bool needs_source_normals(const IcpOptions& o) {
  return o.metric == IcpMetric::Symmetric || o.max_normal_angle_deg < 180;
}

bool needs_target_normals(const IcpOptions& o) {
  return o.metric == IcpMetric::PointToPlane || o.metric == IcpMetric::Symmetric ||
         o.metric == IcpMetric::Colored || o.max_normal_angle_deg < 180;
}

IcpCloud prepare_icp_cloud(const PointCloud& cloud, double voxel_size, const IcpOptions& options,
                           bool is_target, const std::string& which) {
  const bool want_normals =
      is_target ? needs_target_normals(options) : needs_source_normals(options);
  const std::string metric_name(name_of<IcpMetric>(kIcpMetricNames, options.metric));
  if (want_normals && !cloud.has_normals() && !options.estimate_normals) {
    throw InvalidArgument(which, "has no normals, which " + metric_name +
                                     " ICP needs: compute them first (features.normals, "
                                     "`cloudforge normals`)");
  }
  if (needs_colors(options) && !cloud.has_colors()) {
    throw InvalidArgument(which, "has no colours, which colored ICP needs");
  }
  PointCloud level = voxel_size > 0
                         ? voxel_downsample(cloud, {.voxel_size = static_cast<float>(voxel_size)})
                         : PointCloud{};
  const bool estimate = want_normals && !cloud.has_normals();
  if (estimate) {
    if (voxel_size <= 0) level = cloud;
    add_normals(level, {.neighborhood = Neighborhood::knn(20)});  // faces level.sensor_pose
  }
  const PointCloud& c = voxel_size > 0 || estimate ? level : cloud;
  // A target's own normals are kept even when the metric does not need them: the result's
  // unconstrained directions come from them.
  const bool keep_normals = want_normals || (is_target && c.has_normals());
  IcpCloud out;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    if (!is_finite(c.points[i])) continue;
    if (want_normals && !is_finite(c.normals[i])) continue;
    out.points.push_back(c.points[i]);
    if (keep_normals) out.normals.push_back(c.normals[i]);
    if (needs_colors(options)) {
      const Rgb8 rgb = c.colors[i];
      out.intensity.push_back((static_cast<float>(rgb.r) + rgb.g + rgb.b) / (3 * 255.0f));
    }
  }
  if (out.points.size() < 3) {
    throw InvalidArgument(which, "needs at least 3 finite points" +
                                     std::string(want_normals ? " with finite normals" : "") +
                                     ", has " + std::to_string(out.points.size()));
  }
  if (is_target) out.tree = std::make_unique<KdTree>(out.points);
  if (options.metric == IcpMetric::Generalized) {
    out.covariances = plane_covariances(out.points, options.covariance_neighbors);
  }
  if (is_target && needs_colors(options)) {
    out.gradients = tangent_gradients(out, options.gradient_neighbors);
  }
  return out;
}

}  // namespace cloudforge::registration::detail
