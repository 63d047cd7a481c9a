#include "cloudforge/stats/mesh_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"

namespace cloudforge {
namespace {

// Quantile q of sorted values, interpolated between neighbours.
double quantile(const std::vector<double>& sorted, double q) {
  const double position = q * static_cast<double>(sorted.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double f = position - static_cast<double>(below);
  return sorted[below] + f * (sorted[above] - sorted[below]);
}

// Mean of the finite entries, summed in fixed chunks so the bits do not depend on threads.
double finite_mean(const std::vector<double>& values, std::size_t& finite) {
  struct Partial {
    double sum = 0;
    std::size_t n = 0;
  };
  const Partial total = parallel_reduce(
      values.size(), 4096, Partial{},
      [&](std::size_t b, std::size_t e) {
        Partial p;
        for (std::size_t i = b; i < e; ++i) {
          if (std::isfinite(values[i])) p.sum += values[i], ++p.n;
        }
        return p;
      },
      [](Partial a, const Partial& b) {
        return Partial{a.sum + b.sum, a.n + b.n};
      });
  finite = total.n;
  return total.n > 0 ? total.sum / static_cast<double>(total.n) : 0.0;
}

}  // namespace

std::vector<double> point_to_mesh_distances(const PointCloud& cloud, const TriangleMesh& mesh) {
  return point_to_mesh_distances(cloud, TriangleBvh(mesh));
}

std::vector<double> point_to_mesh_distances(const PointCloud& cloud, const TriangleBvh& bvh) {
  std::vector<double> out(cloud.size(), std::numeric_limits<double>::quiet_NaN());
  parallel_for(cloud.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (!is_finite(cloud.points[i])) continue;
      const Eigen::Vector3d p = cloud.origin + cloud.points[i].cast<double>();
      out[i] = std::sqrt(bvh.closest_point(p).squared_distance);
    }
  });
  return out;
}

DistanceSummary summarize_distances(std::span<const double> distances) {
  std::vector<double> sorted;
  sorted.reserve(distances.size());
  DistanceSummary s;
  double sum = 0, sum2 = 0;
  for (double d : distances) {
    if (std::isnan(d)) continue;
    sorted.push_back(d);
    sum += d;
    sum2 += d * d;
  }
  s.count = sorted.size();
  if (s.count == 0) return s;
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(s.count);
  s.mean = sum / n;
  s.rms = std::sqrt(sum2 / n);
  s.median = quantile(sorted, 0.5);
  s.p95 = quantile(sorted, 0.95);
  s.max = sorted.back();
  return s;
}

ChamferResult chamfer_to_mesh(const PointCloud& cloud, const TriangleMesh& mesh,
                              const ChamferOptions& options) {
  if (options.mesh_samples == 0) throw InvalidArgument("mesh_samples", "must be > 0");
  ChamferResult r;
  r.points = count_finite(cloud);
  if (r.points == 0) throw InvalidArgument("cloud", "has no finite point");
  const TriangleBvh bvh(mesh);
  std::size_t finite = 0;
  r.cloud_to_mesh = finite_mean(point_to_mesh_distances(cloud, bvh), finite);

  // Samples go into the cloud's shifted frame, where the kd-tree lives.
  PointCloud samples = sample_mesh_surface(mesh, options.mesh_samples, options.seed);
  for (auto& p : samples.points) p = (p.cast<double>() - cloud.origin).cast<float>();
  const KdTree tree(cloud.points);
  const NeighborLists nearest = tree.search_all(samples.points, Neighborhood::knn(1));
  std::vector<double> to_cloud(samples.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto n = nearest.of(i);
    if (!n.empty()) to_cloud[i] = std::sqrt(static_cast<double>(n[0].squared_distance));
  }
  r.mesh_to_cloud = finite_mean(to_cloud, finite);
  r.chamfer = 0.5 * (r.cloud_to_mesh + r.mesh_to_cloud);
  return r;
}

}  // namespace cloudforge
