#pragma once
// How close two shapes are, each a cloud or a mesh: distances both ways, Chamfer, Hausdorff,
// F-score at a threshold (Tanks and Temples style) and normal consistency. Distances to a mesh
// are exact point-to-surface; a mesh's own points are uniform samples of its surface, so no
// sample-to-sample floor hides real differences (`cloudforge compare`).
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/stats/mesh_distance.hpp"

namespace cloudforge {

// One side of a comparison: a cloud (its finite points, its normals when it has them) or a mesh
// (its surface). Exactly one is set; neither is owned.
struct ShapeRef {
  const PointCloud* cloud = nullptr;
  const TriangleMesh* mesh = nullptr;
};

struct CompareOptions {
  std::size_t mesh_samples = 100000;  // points drawn uniformly over a mesh side (> 0)
  std::uint64_t seed = 1;             // of those samples
  // Metres (>= 0), the F-score's distance; 0 = 0.5% of the larger bounding-box diagonal.
  double threshold = 0;
};

// From the points of one side (a cloud's finite points, or a mesh's samples) to the other side.
struct DirectedDistance {
  // Metres, per point: a cloud side's are index-aligned with its points (NaN where not finite).
  std::vector<double> distances;
  DistanceSummary summary;
  double within_threshold = 0;  // fraction of the points within the threshold
  // Mean |n . n'| between a point's normal and the other side's at the nearest point, over the
  // points where both have one (a mesh's are its face normals); NaN when none do.
  double normal_consistency = std::numeric_limits<double>::quiet_NaN();
  bool sampled = false;  // the points are samples of a mesh
};

struct Comparison {
  DirectedDistance a_to_b, b_to_a;
  double chamfer = 0;    // metres, (a_to_b mean + b_to_a mean) / 2
  double hausdorff = 0;  // metres, the larger of the two maxima
  double threshold = 0;  // metres, the F-score's distance used
  double precision = 0;  // a_to_b.within_threshold: how much of A lies on B
  double recall = 0;     // b_to_a.within_threshold: how much of B A covers
  double fscore = 0;     // 2 P R / (P + R), 0 when both are 0
  // Mean of the directions' normal consistency where both are known (one where only one is).
  double normal_consistency = std::numeric_limits<double>::quiet_NaN();
};

// Compares `a` with `b` (true coordinates: a cloud's origin is added). Parallel, the same bits
// whatever the thread count. InvalidArgument for a side with neither or both set, a cloud
// without finite points, a mesh without area, mesh_samples 0 or a bad threshold.
// O((n + m) log(n + m)).
Comparison compare_shapes(const ShapeRef& a, const ShapeRef& b, const CompareOptions& options = {});

// Distances (metres) from `points`' true coordinates to the side `to`, index-aligned (NaN where
// not finite): e.g. a mesh's vertices, to colour them by their distance to a reference.
std::vector<double> distances_to_shape(const PointCloud& points, const ShapeRef& to);

}  // namespace cloudforge
