#include "cloudforge/filters/crop.hpp"

#include <cmath>
#include <string>

#include "cloudforge/core/error.hpp"
#include "geometric_selection.hpp"

namespace cloudforge {

std::vector<std::size_t> crop_box_indices(const PointCloud& cloud, const CropBoxOptions& options) {
  if (!options.min.allFinite()) throw InvalidArgument("min", "must be finite (metres)");
  if (!options.max.allFinite()) throw InvalidArgument("max", "must be finite (metres)");
  for (int a = 0; a < 3; ++a) {
    if (options.min[a] > options.max[a]) {
      throw InvalidArgument("min", std::string("must be <= max on every axis (") + "xyz"[a] + ": " +
                                       std::to_string(options.min[a]) + " > " +
                                       std::to_string(options.max[a]) + ")");
    }
  }
  if (!options.pose.matrix().allFinite()) throw InvalidArgument("pose", "must be finite");
  cloud.validate();
  const Eigen::Isometry3f to_box = options.pose.inverse();
  const Eigen::Vector3f lo = options.min, hi = options.max;
  const bool negative = options.negative;
  if (cloud.has_origin()) {  // the box is in true coordinates: test origin + p in double
    const Eigen::Isometry3d to_box_d = to_box.cast<double>();
    const Eigen::Array3d lo_d = lo.cast<double>(), hi_d = hi.cast<double>();
    return filters::detail::indices_where(cloud.size(), [&](std::size_t i) {
      const Eigen::Vector3f& p = cloud.points[i];
      if (!p.allFinite()) return false;
      const Eigen::Array3d q = (to_box_d * (cloud.origin + p.cast<double>())).array();
      const bool inside = (q >= lo_d).all() && (q <= hi_d).all();
      return inside != negative;
    });
  }
  return filters::detail::indices_where(cloud.size(), [&](std::size_t i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) return false;
    const Eigen::Vector3f q = to_box * p;
    const bool inside = (q.array() >= lo.array()).all() && (q.array() <= hi.array()).all();
    return inside != negative;
  });
}

PointCloud crop_box(const PointCloud& cloud, const CropBoxOptions& options) {
  return filters::detail::keep_points(cloud, crop_box_indices(cloud, options),
                                      options.keep_organized);
}

std::vector<std::size_t> crop_prism_indices(const PointCloud& cloud,
                                            const CropPrismOptions& options) {
  const auto& poly = options.polygon;
  if (poly.size() < 3) {
    throw InvalidArgument("polygon",
                          "needs at least 3 vertices, got " + std::to_string(poly.size()));
  }
  for (const auto& v : poly) {
    if (!v.allFinite()) throw InvalidArgument("polygon", "vertices must be finite (metres)");
  }
  if (!std::isfinite(options.height_min) || !std::isfinite(options.height_max)) {
    throw InvalidArgument("height_min", "heights must be finite (metres)");
  }
  if (options.height_min > options.height_max) {
    throw InvalidArgument("height_min", "must be <= height_max (" +
                                            std::to_string(options.height_min) + " > " +
                                            std::to_string(options.height_max) + ")");
  }
  cloud.validate();
  // The plane: through the vertices' mean, Newell normal (a least-squares normal for a planar
  // polygon, oriented by the winding).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Eigen::Vector3d a = poly[k].cast<double>(),
                          b = poly[(k + 1) % poly.size()].cast<double>();
    normal += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                              (a.x() - b.x()) * (a.y() + b.y()));
    centre += a;
  }
  centre /= static_cast<double>(poly.size());
  const double area2 = normal.norm();  // twice the projected area
  double extent = 0;
  for (const auto& v : poly) extent = std::max(extent, (v.cast<double>() - centre).norm());
  if (!(area2 > 1e-12 * extent * extent) || extent == 0) {
    throw InvalidArgument("polygon", "is degenerate (zero area)");
  }
  normal /= area2;
  // An orthonormal basis (u, v) of the plane; polygon vertices in plane coordinates.
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  std::vector<Eigen::Vector2d> flat(poly.size());
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Eigen::Vector3d d = poly[k].cast<double>() - centre;
    flat[k] = {d.dot(u), d.dot(v)};
  }
  const double hmin = options.height_min, hmax = options.height_max;
  const bool negative = options.negative;
  return filters::detail::indices_where(cloud.size(), [&](std::size_t i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) return false;
    const Eigen::Vector3d d = cloud.origin + p.cast<double>() - centre;  // true coordinates
    const double h = d.dot(normal);
    bool inside = false;
    if (h >= hmin && h <= hmax) {
      const double x = d.dot(u), y = d.dot(v);
      // Crossing number: count edges straddling the horizontal line through (x, y) to its right.
      for (std::size_t k = 0, j = flat.size() - 1; k < flat.size(); j = k++) {
        const Eigen::Vector2d& a = flat[k];
        const Eigen::Vector2d& b = flat[j];
        if ((a.y() > y) != (b.y() > y) &&
            x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) {
          inside = !inside;
        }
      }
    }
    return inside != negative;
  });
}

PointCloud crop_prism(const PointCloud& cloud, const CropPrismOptions& options) {
  return filters::detail::keep_points(cloud, crop_prism_indices(cloud, options),
                                      options.keep_organized);
}

}  // namespace cloudforge
