#pragma once
// The points inside a prism over a planar polygon (PCL's ExtractPolygonalPrismData): the objects
// standing on a table, given the table's hull and a height range above it.
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"

namespace cloudforge {

struct PolygonalPrismOptions {
  // Metres: the base polygon's vertices in order (at least 3, finite), on or near the plane.
  std::vector<Eigen::Vector3f> polygon;
  // true: the base is the convex hull of `polygon` on the plane (2D monotone chain), so
  // `polygon` may be any points of the plane, e.g. a table's inliers.
  bool convex_hull = false;
  // a x + b y + c z + d = 0; heights are signed along (a, b, c). Unset: the least-squares plane
  // of `polygon`, its normal facing `viewpoint` (PCL's rule).
  std::optional<Eigen::Vector4d> plane;
  // Metres; only for a fitted plane. Unset: the cloud's sensor position (sensor_pose).
  std::optional<Eigen::Vector3f> viewpoint;
  double height_min = 0;    // metres, signed distance to the plane (finite)
  double height_max = 0.5;  // metres, >= height_min; both ends are inside
};

struct PolygonalPrismResult {
  std::vector<std::size_t> indices;   // the points inside, ascending
  Eigen::Vector4d plane;              // the plane used, with a unit normal
  std::vector<Eigen::Vector3f> base;  // the polygon used (the hull with convex_hull), on the plane
};

// Finite points whose signed height above the plane is in [height_min, height_max] and whose
// projection onto the plane falls inside the base polygon (even-odd rule, so a non-convex
// polygon works). O(n * polygon size), parallel, deterministic. Throws InvalidArgument for an
// empty cloud, fewer than 3 (or non-finite) polygon points, a polygon without area, a plane
// without a normal or a bad height range; Cancelled on progress.cancel.
PolygonalPrismResult estimate_polygonal_prism(const PointCloud& cloud,
                                              const PolygonalPrismOptions& options,
                                              const Progress& progress = {});

}  // namespace cloudforge
