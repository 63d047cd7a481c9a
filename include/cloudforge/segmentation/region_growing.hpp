#pragma once
// Region growing (PCL's RegionGrowing and RegionGrowingRGB): smooth surfaces grown from the
// flattest points by normal angle and curvature, and regions of similar colour merged by colour
// and distance.
#include <cstddef>
#include <limits>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/segmentation/cluster_labels.hpp"

namespace cloudforge {

struct RegionGrowingOptions {
  std::size_t k = 30;  // nearest neighbours examined per point, itself included (>= 2)
  // Degrees in (0, 90]: a neighbour joins when its normal is within this angle of the current
  // point's, either sign (PCL's smoothness threshold, radians there; default 30 as PCL's).
  double smoothness_deg = 30;
  // A joined point whose curvature is above this joins but grows no further (>= 0, PCL's 0.05).
  double curvature_threshold = 0.05;
  std::size_t min_cluster_size = 1;  // points; smaller regions are dropped
  std::size_t max_cluster_size = std::numeric_limits<std::size_t>::max();  // larger: dropped
};

// Regions of the points with finite coordinates, normals and curvature (the others get -1),
// grown breadth-first over k-nearest neighbour lists from seeds taken in ascending curvature
// (ties by index). Regions are numbered in the order they were grown, as PCL's. Needs
// cloud.normals and the float32 field "curvature" (features.normals stores both). Memory
// 8 * k bytes per point (the neighbour lists, found in parallel); growing is sequential and
// deterministic. Throws InvalidArgument for bad options, an empty cloud or missing normals or
// curvature, Cancelled on progress.cancel. On the same normals the regions are PCL's where no
// two points tie in curvature and no neighbour ties with the k-th nearest (PCL orders those ties
// as std::sort and FLANN happen to; bench/compare_region_growing.sh).
Clusters estimate_region_growing(const PointCloud& cloud, const RegionGrowingOptions& options = {},
                                 const Progress& progress = {});

struct ColorRegionGrowingOptions {
  // RGB units (Euclidean over 0..255 channels): a neighbour joins when its colour is at most
  // this far from the current point's (PCL's point colour threshold, default 35).
  double point_color_threshold = 35;
  // RGB units: neighbouring regions merge when their mean colours are nearer than this (10).
  double region_color_threshold = 10;
  // Metres (> 0): regions are neighbours when two of their points are at most this far apart
  // among region_neighbors nearest (PCL's distance threshold, default 0.05).
  double distance_threshold = 0.05;
  std::size_t k = 30;                  // nearest neighbours examined per point while growing
  std::size_t region_neighbors = 100;  // nearest points per point (and regions per region)
                                       // scanned for neighbouring regions (>= k)
  // Points: a merged region smaller than this is merged into its nearest neighbouring region;
  // regions still smaller are dropped (>= 1).
  std::size_t min_cluster_size = 1;
  std::size_t max_cluster_size = std::numeric_limits<std::size_t>::max();  // larger: dropped
};

// PCL's RegionGrowingRGB without its optional normal tests: regions grown in index order over
// neighbours of similar colour, then neighbouring regions with similar mean colour (channel
// means rounded down) merged in region order, then small regions merged into their nearest
// neighbour. Points with non-finite coordinates get -1. Needs cloud.colors. Memory 8 *
// region_neighbors bytes per point. Deterministic. Throws InvalidArgument for bad options, an
// empty cloud or a cloud without colours, Cancelled on progress.cancel. The regions are PCL's
// where no neighbour ties with the k-th or region_neighbors-th nearest, nor two regions in
// distance (bench/compare_region_growing.sh).
Clusters estimate_color_region_growing(const PointCloud& cloud,
                                       const ColorRegionGrowingOptions& options = {},
                                       const Progress& progress = {});

}  // namespace cloudforge
