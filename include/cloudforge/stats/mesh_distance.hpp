#pragma once
// How far a cloud lies from a reference mesh: per-point distances to the surface, their summary
// and a symmetric (chamfer) measure. Ground truth for registration and reconstruction tests.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/search/triangle_bvh.hpp"

namespace cloudforge {

// Distance (metres) from each point's true coordinates (cloud.origin + point) to the nearest
// point of the surface, index-aligned with cloud.points: non-finite points get NaN (skip them,
// as summarize_distances does). Parallel, deterministic. Builds a TriangleBvh (InvalidArgument
// for meshes it refuses), then O(n log triangles).
std::vector<double> point_to_mesh_distances(const PointCloud& cloud, const TriangleMesh& mesh);
// The same against a tree already built from the mesh.
std::vector<double> point_to_mesh_distances(const PointCloud& cloud, const TriangleBvh& bvh);

struct DistanceSummary {
  std::size_t count = 0;  // finite distances summarized (NaN entries are skipped)
  double mean = 0;        // metres; every statistic is 0 when count is 0
  double rms = 0;         // root mean square
  double median = 0;      // the 0.5 quantile
  double p95 = 0;         // the 0.95 quantile
  double max = 0;
};

// Quantiles interpolate linearly between order statistics (position q * (count - 1) in the
// sorted values, numpy's default). Sums in input order: deterministic. O(n log n).
DistanceSummary summarize_distances(std::span<const double> distances);

struct ChamferOptions {
  std::size_t mesh_samples = 100000;  // points sampled on the surface for the mesh -> cloud half
  std::uint64_t seed = 1;             // of those samples (sample_mesh_surface)
};

struct ChamferResult {
  double cloud_to_mesh = 0;  // metres, mean distance of the finite points to the surface
  double mesh_to_cloud = 0;  // metres, mean distance of the surface samples to the nearest point
  double chamfer = 0;        // (cloud_to_mesh + mesh_to_cloud) / 2
  std::size_t points = 0;    // finite points of the cloud
};

// A symmetric distance between a cloud and a mesh: cloud_to_mesh (exact point-to-surface) says
// how far the points stray from the surface, mesh_to_cloud (area-uniform samples to their
// nearest cloud point, kd-tree) how much of the surface the cloud misses, so a partial scan
// scores worse than a complete one even when every point lies on the mesh. mesh_to_cloud is not 0
// even for a perfect cloud: it grows with the cloud's point spacing. Throws InvalidArgument for a
// cloud without finite points, mesh_samples 0 or a mesh TriangleBvh refuses. Deterministic.
ChamferResult chamfer_to_mesh(const PointCloud& cloud, const TriangleMesh& mesh,
                              const ChamferOptions& options = {});

}  // namespace cloudforge
