#include "cloudforge/segmentation/polygonal_prism.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge {
namespace {

using Point2 = Eigen::Vector2d;

void validate(const PointCloud& cloud, const PolygonalPrismOptions& o) {
  if (cloud.empty()) throw InvalidArgument("cloud", "is empty: there is nothing to segment");
  if (o.polygon.size() < 3) throw InvalidArgument("polygon", "needs at least 3 points");
  for (const auto& p : o.polygon) {
    if (!p.allFinite()) throw InvalidArgument("polygon", "has a non-finite point");
  }
  if (!std::isfinite(o.height_min)) throw InvalidArgument("height_min", "must be finite metres");
  if (!std::isfinite(o.height_max) || o.height_max < o.height_min) {
    throw InvalidArgument("height_max", "must be finite metres >= height_min");
  }
  if (o.plane && (!o.plane->allFinite() || !(o.plane->head<3>().norm() > 0))) {
    throw InvalidArgument("plane", "must be finite with a non-zero normal (a, b, c)");
  }
  if (o.viewpoint && !o.viewpoint->allFinite()) {
    throw InvalidArgument("viewpoint", "must be finite metres");
  }
}

// The least-squares plane of the points, its normal facing the viewpoint.
Eigen::Vector4d fit_plane(const std::vector<Eigen::Vector3f>& points,
                          const Eigen::Vector3d& viewpoint) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p.cast<double>();
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - centroid;
    covariance += d * d.transpose();
  }
  Eigen::Vector3d normal =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvectors().col(0);
  if (normal.dot(viewpoint - centroid) < 0) normal = -normal;
  return {normal.x(), normal.y(), normal.z(), -normal.dot(centroid)};
}

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain: the hull counter-clockwise, collinear points dropped.
std::vector<Point2> convex_hull(std::vector<Point2> p) {
  std::sort(p.begin(), p.end(), [](const Point2& a, const Point2& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  std::vector<Point2> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k > 1 ? k - 1 : k);
  return hull;
}

double signed_area(const std::vector<Point2>& polygon) {
  double twice = 0;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    twice += polygon[j].x() * polygon[i].y() - polygon[i].x() * polygon[j].y();
  }
  return twice / 2;
}

// Even-odd rule: a ray toward +x crosses the boundary an odd number of times.
bool inside(const std::vector<Point2>& polygon, const Point2& q) {
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

}  // namespace

PolygonalPrismResult estimate_polygonal_prism(const PointCloud& cloud,
                                              const PolygonalPrismOptions& options,
                                              const Progress& progress) {
  validate(cloud, options);
  PolygonalPrismResult result;
  const Eigen::Vector3d viewpoint =
      options.viewpoint.value_or(Eigen::Vector3f(cloud.sensor_pose.translation())).cast<double>();
  result.plane = options.plane ? *options.plane : fit_plane(options.polygon, viewpoint);
  result.plane /= result.plane.head<3>().norm();
  const Eigen::Vector3d normal = result.plane.head<3>();
  // An orthonormal frame of the plane, around its point nearest the origin.
  const Eigen::Vector3d origin = -result.plane.w() * normal;
  const Eigen::Vector3d u = normal.unitOrthogonal();
  const Eigen::Vector3d v = normal.cross(u);
  const auto on_plane = [&](const Eigen::Vector3d& p) {
    return Point2((p - origin).dot(u), (p - origin).dot(v));
  };
  std::vector<Point2> base;
  for (const auto& p : options.polygon) base.push_back(on_plane(p.cast<double>()));
  if (options.convex_hull) base = convex_hull(base);
  if (base.size() < 3 || !(std::abs(signed_area(base)) > 0)) {
    throw InvalidArgument("polygon", "has no area on the plane");
  }
  for (const Point2& b : base) {
    result.base.push_back((origin + b.x() * u + b.y() * v).cast<float>());
  }

  std::vector<std::uint8_t> keep(cloud.size(), 0);
  parallel_for(cloud.size(), 4096, [&](std::size_t begin, std::size_t end) {
    progress.check_cancelled();
    for (std::size_t i = begin; i < end; ++i) {
      if (!cloud.points[i].allFinite()) continue;
      const Eigen::Vector3d p = cloud.points[i].cast<double>();
      const double height = normal.dot(p) + result.plane.w();
      if (height < options.height_min || height > options.height_max) continue;
      keep[i] = inside(base, on_plane(p)) ? 1 : 0;
    }
  });
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (keep[i]) result.indices.push_back(i);
  }
  progress.update(1.0, "prism extracted");
  return result;
}

}  // namespace cloudforge
