#pragma once
// Cropping by an oriented box and by a polygonal prism.
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

struct CropBoxOptions {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(-1);  // metres, box corner in the box frame
  Eigen::Vector3f max = Eigen::Vector3f::Constant(1);   // metres, box corner in the box frame
  // Box frame to cloud frame (rigid): a point p is tested at pose.inverse() * p. Identity: an
  // axis-aligned box.
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  bool negative = false;        // keep the points outside the box instead
  bool keep_organized = false;  // keep the input layout; points not kept get NaN coordinates
};

struct CropPrismOptions {
  // metres; at least 3 vertices in order around the polygon, roughly coplanar. Its plane passes
  // through their mean with the Newell normal, which points where the polygon is seen
  // counter-clockwise (right-hand rule).
  std::vector<Eigen::Vector3f> polygon;
  float height_min = 0;   // metres, signed distance from the plane along its normal, inclusive
  float height_max = 1;   // metres, inclusive; >= height_min
  bool negative = false;  // keep the points outside the prism instead
  bool keep_organized = false;  // keep the input layout; points not kept get NaN coordinates
};

// Indices (ascending) of the finite points inside the box (min <= pose^-1 p <= max on every axis,
// inclusive), or outside it when negative; NaN points never pass. O(n), in parallel. Throws
// InvalidArgument("min"/"max") for non-finite corners or min > max on an axis, ("pose") for a
// non-finite pose.
std::vector<std::size_t> crop_box_indices(const PointCloud& cloud, const CropBoxOptions& options);
// The kept points with every attribute (unorganized, or the input layout when keep_organized).
PointCloud crop_box(const PointCloud& cloud, const CropBoxOptions& options);

// Indices (ascending) of the finite points whose projection along the plane normal falls inside
// the polygon (even-odd rule) and whose signed height above the plane is within [height_min,
// height_max]; outside the prism when negative. O(n * vertices), in parallel. Throws
// InvalidArgument("polygon") for fewer than 3 vertices, non-finite ones or zero area,
// ("height_min") for non-finite heights or height_min > height_max.
std::vector<std::size_t> crop_prism_indices(const PointCloud& cloud,
                                            const CropPrismOptions& options);
// The kept points with every attribute (unorganized, or the input layout when keep_organized).
PointCloud crop_prism(const PointCloud& cloud, const CropPrismOptions& options);

}  // namespace cloudforge
