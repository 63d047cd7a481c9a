#pragma once
// The points of one cloud that another does not explain (PCL's SegmentDifferences): change
// detection between two scans, or what an object adds to an empty scene.
#include <cstddef>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/progress.hpp"

namespace cloudforge {

struct SegmentDifferencesOptions {
  double distance = 0.01;  // metres (finite, > 0): points of A farther than this from B are kept
};

struct SegmentDifferencesResult {
  std::vector<std::size_t> indices;  // into A, ascending: the finite points farther than distance
};

// The finite points of `a` whose nearest finite point of `b` is farther than options.distance
// (a point exactly at the distance is explained, as PCL's strict test). One parallel
// nearest-neighbour search per point of a, bounded by the distance. Deterministic. Throws
// InvalidArgument for a bad distance or when either cloud has no finite point, Cancelled on
// progress.cancel.
SegmentDifferencesResult estimate_segment_differences(const PointCloud& a, const PointCloud& b,
                                                      const SegmentDifferencesOptions& options = {},
                                                      const Progress& progress = {});

}  // namespace cloudforge
