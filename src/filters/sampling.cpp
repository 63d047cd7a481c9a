#include "cloudforge/filters/sampling.hpp"

#include <algorithm>
#include <limits>
#include <string>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/split_mix.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "cloudforge/search/voxel_hash.hpp"
#include "geometric_selection.hpp"
#include "group_average.hpp"

namespace cloudforge {
namespace {

std::vector<std::size_t> finite_indices(const PointCloud& cloud) {
  return filters::detail::indices_where(cloud.size(),
                                        [&](std::size_t i) { return cloud.points[i].allFinite(); });
}

}  // namespace

std::vector<std::size_t> uniform_sample_indices(const PointCloud& cloud,
                                                const UniformSamplingOptions& options) {
  cloud.validate();
  const VoxelLattice lattice{options.voxel_size, options.origin};
  const VoxelHashGrid grid(cloud.points, lattice);
  const Eigen::Vector3d origin =
      options.origin ? Eigen::Vector3d(options.origin->cast<double>()) : Eigen::Vector3d::Zero();
  const double size = options.voxel_size;
  std::vector<Eigen::Vector3d> centres(grid.voxel_count());
  parallel_for(centres.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t v = b; v < e; ++v) {
      const VoxelKey& k = grid.key(v);
      centres[v] = origin + size * Eigen::Vector3d(static_cast<double>(k.x) + 0.5,
                                                   static_cast<double>(k.y) + 0.5,
                                                   static_cast<double>(k.z) + 0.5);
    }
  });
  std::vector<std::uint32_t> storage;
  const auto groups = filters::detail::groups_from_rows(grid.order(), grid.offsets(), 1, storage);
  return filters::detail::nearest_to_targets(cloud, groups, centres);
}

PointCloud uniform_sample(const PointCloud& cloud, const UniformSamplingOptions& options) {
  return cloud.select(uniform_sample_indices(cloud, options));
}

std::vector<std::size_t> random_sample_indices(const PointCloud& cloud,
                                               const RandomSamplingOptions& options) {
  cloud.validate();
  std::vector<std::size_t> pool = finite_indices(cloud);
  if (options.count >= pool.size()) return pool;
  // Partial Fisher-Yates: the first `count` slots become a uniform sample without replacement.
  SplitMix64 rng(options.seed);
  for (std::size_t k = 0; k < options.count; ++k) {
    const std::size_t j = k + static_cast<std::size_t>(rng.below(pool.size() - k));
    std::swap(pool[k], pool[j]);
  }
  pool.resize(options.count);
  std::sort(pool.begin(), pool.end());
  return pool;
}

PointCloud random_sample(const PointCloud& cloud, const RandomSamplingOptions& options) {
  return cloud.select(random_sample_indices(cloud, options));
}

std::vector<std::size_t> farthest_point_sample_indices(const PointCloud& cloud,
                                                       const FarthestPointOptions& options,
                                                       const Progress& progress) {
  cloud.validate();
  const std::size_t n = cloud.size();
  const auto& pts = cloud.points;
  // Squared distance to the nearest selected point; -1 marks non-finite points (never chosen).
  std::vector<float> nearest(n);
  std::size_t finite = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool ok = pts[i].allFinite();
    nearest[i] = ok ? std::numeric_limits<float>::infinity() : -1.0f;
    finite += ok ? 1 : 0;
  }
  if (finite == 0) return {};
  std::size_t first_finite = 0;
  while (nearest[first_finite] < 0.0f) ++first_finite;
  const std::size_t start = options.start_index.value_or(first_finite);
  if (start >= n || !pts[start].allFinite()) {
    throw InvalidArgument("start_index", std::to_string(start) +
                                             " is not a finite point of the cloud (" +
                                             std::to_string(n) + " points)");
  }
  const std::size_t want = std::min(options.count, finite);
  std::vector<std::size_t> picked;
  picked.reserve(want);
  std::size_t current = start;
  using Best = std::pair<float, std::size_t>;  // (distance, index): larger distance, lower index
  auto better = [](const Best& a, const Best& b) {
    return a.first != b.first ? (a.first > b.first ? a : b) : (a.second < b.second ? a : b);
  };
  const std::size_t report_every = std::max<std::size_t>(1, want / 100);
  while (picked.size() < want) {
    progress.check_cancelled();
    if (picked.size() % report_every == 0) {
      progress.update(static_cast<double>(picked.size()) / static_cast<double>(want),
                      "farthest-point sampling");
    }
    picked.push_back(current);
    nearest[current] = -1.0f;
    if (picked.size() == want) break;
    const Eigen::Vector3f c = pts[current];
    const Best best = parallel_reduce(
        n, std::size_t{1} << 14, Best{-1.0f, n},
        [&](std::size_t lo, std::size_t hi) {
          Best b{-1.0f, n};
          for (std::size_t i = lo; i < hi; ++i) {
            float& d = nearest[i];
            if (d < 0) continue;
            d = std::min(d, squared_distance(pts[i], c));
            if (d > b.first) b = {d, i};
          }
          return b;
        },
        better);
    current = best.second;
  }
  progress.update(1.0, "farthest-point sampling");
  return picked;
}

PointCloud farthest_point_sample(const PointCloud& cloud, const FarthestPointOptions& options,
                                 const Progress& progress) {
  return cloud.select(farthest_point_sample_indices(cloud, options, progress));
}

std::vector<std::size_t> every_nth_indices(const PointCloud& cloud,
                                           const EveryNthOptions& options) {
  if (options.n == 0) throw InvalidArgument("n", "must be >= 1");
  cloud.validate();
  std::vector<std::size_t> out;
  for (std::size_t i = options.offset; i < cloud.size(); i += options.n) {
    if (cloud.points[i].allFinite()) out.push_back(i);
    if (options.n > cloud.size() - i) break;  // the next index would pass the end (or wrap)
  }
  return out;
}

PointCloud every_nth(const PointCloud& cloud, const EveryNthOptions& options) {
  return cloud.select(every_nth_indices(cloud, options));
}

}  // namespace cloudforge
