#pragma once
// Planar regions of an organized cloud (a depth image), PCL's OrganizedMultiPlaneSegmentation as
// the anchor: per-pixel normals, 4-connected regions of neighbours whose normals and plane
// offsets agree, and per region a least-squares plane, its boundary pixels and a labels image.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/features/integral_normals.hpp"

namespace cloudforge {

struct OrganizedPlaneOptions {
  std::size_t min_inliers = 1000;    // pixels; smaller regions are not reported (> 0)
  double angular_threshold_deg = 3;  // degrees; neighbours whose normals differ more are not
                                     // joined ((0, 90])
  double distance_threshold = 0.02;  // metres (at 1 m depth when depth_scaled_distance);
                                     // neighbours whose plane offsets -n.p differ more are not
                                     // joined (finite, > 0)
  // PCL's rule: the offset limit is distance_threshold * depth^2 (depth: z in the sensor frame
  // of the pair's right or lower pixel), as depth-camera noise grows with depth^2; false: the
  // same limit at every depth.
  bool depth_scaled_distance = true;
  double max_curvature = 0.01;    // unitless; regions whose surface variation (smallest
                                  // eigenvalue / sum) is larger are not planes ((0, 1/3])
  IntegralNormalOptions normals;  // how the normals are estimated when the cloud has none
};

struct OrganizedPlane {
  std::array<double, 4> coefficients{};  // [nx ny nz d]: n . x + d = 0, |n| = 1, n facing the
                                         // sensor
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // metres
  double curvature = 0;                                // the region's surface variation
  std::vector<std::size_t> inliers;                    // pixel indices (v * width + u), ascending
  std::vector<std::size_t> boundary;  // inliers with a 4-neighbour outside the region, ascending
};

struct OrganizedPlanesResult {
  std::vector<OrganizedPlane> planes;  // largest first (ties: the earlier first pixel)
  std::vector<std::int32_t> labels;    // per pixel: the index of its plane, or -1
};

// Regions grow over 4-neighbours from the pixels in raster order; two neighbours (both finite,
// with finite normals oriented toward the sensor) join when their normals are within
// angular_threshold_deg and their offsets -n.p within the distance limit. Regions with at least
// min_inliers pixels and a curvature within max_curvature become planes. Uses cloud.normals when
// present, else integral-image normals. Deterministic. Throws InvalidArgument for an unorganized
// or empty cloud and bad options; Cancelled. O(pixels). On the same normals the regions are
// PCL's (bench/compare_region_growing.sh), but PCL keeps regions of more than min_inliers pixels
// with a curvature below max_curvature, and takes the depth as the cloud frame's z.
OrganizedPlanesResult segment_organized_planes(const PointCloud& cloud,
                                               const OrganizedPlaneOptions& options = {},
                                               const Progress& progress = {});

}  // namespace cloudforge
