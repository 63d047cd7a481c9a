#include "cloudforge/segmentation/supervoxels.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "segmentation/radius_pass.hpp"
#include "segmentation/supervoxel_graph.hpp"
#include "segmentation/supervoxel_growth.hpp"

namespace cloudforge {
namespace {

using segmentation::detail::Growth;
using segmentation::detail::SupervoxelWeights;
using segmentation::detail::VoxelGraph;

constexpr std::size_t kMaxRefinements = 100;

void validate(const PointCloud& cloud, const SupervoxelOptions& o) {
  segmentation::detail::check_cloud_size(cloud.size());
  segmentation::detail::checked_radius(o.voxel_resolution, "voxel_resolution");
  segmentation::detail::checked_radius(o.seed_resolution, "seed_resolution");
  if (o.seed_resolution < o.voxel_resolution) {
    throw InvalidArgument("seed_resolution", "must be >= voxel_resolution (metres)");
  }
  const auto check_weight = [](double w, const char* name) {
    if (!(w >= 0) || !std::isfinite(w)) throw InvalidArgument(name, "must be finite and >= 0");
  };
  check_weight(o.color_importance, "color_importance");
  check_weight(o.spatial_importance, "spatial_importance");
  check_weight(o.normal_importance, "normal_importance");
  if (o.color_importance == 0 && o.spatial_importance == 0 && o.normal_importance == 0) {
    throw InvalidArgument("spatial_importance",
                          "colour, spatial and normal importance are all 0: one must be > 0");
  }
  if (o.refinement_iterations > kMaxRefinements) {
    throw InvalidArgument("refinement_iterations", "must be <= 100");
  }
}

// Seed voxels, in ascending seed-cell key order: per occupied cell, the voxel nearest its
// centre, kept when more than `min_voxels` voxels lie within seed / 2 of it (PCL's rule), each
// voxel once. Sets `dropped` to the cells that failed the count.
std::vector<std::uint32_t> choose_seeds(const VoxelGraph& g, const KdTree& voxel_tree, float seed,
                                        float voxel, std::size_t& dropped) {
  const VoxelHashGrid cells(g.centroids, VoxelLattice{seed, Eigen::Vector3f::Zero()});
  const float radius = 0.5f * seed;
  const double min_voxels =
      0.05 * std::numbers::pi * double(radius) * radius / (double(voxel) * voxel);
  std::vector<std::uint32_t> nearest(cells.voxel_count(), 0);
  std::vector<std::uint8_t> dense(cells.voxel_count(), 0);
  parallel_for(cells.voxel_count(), 16, [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> found;
    for (std::size_t c = begin; c < end; ++c) {
      const VoxelKey& k = cells.key(c);
      const Eigen::Vector3f centre =
          (Eigen::Vector3d(double(k.x), double(k.y), double(k.z)).array() + 0.5)
              .matrix()
              .cast<float>() *
          seed;
      voxel_tree.knn(centre, 1, found);
      nearest[c] = found[0].index;
      voxel_tree.within_unsorted(g.centroids[nearest[c]], radius, found);
      dense[c] = static_cast<double>(found.size()) > min_voxels;
    }
  });
  std::vector<std::uint8_t> taken(g.size(), 0);
  std::vector<std::uint32_t> seeds;
  dropped = 0;
  for (std::size_t c = 0; c < nearest.size(); ++c) {
    if (!dense[c]) {
      ++dropped;
    } else if (!taken[nearest[c]]) {
      taken[nearest[c]] = 1;
      seeds.push_back(nearest[c]);
    }
  }
  return seeds;
}

std::uint8_t channel(float v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

// The public result: live supervoxels renumbered in order, per-point labels, adjacency.
Supervoxels collect(const PointCloud& cloud, const VoxelGraph& g, const Growth& growth) {
  Supervoxels out;
  out.voxel_count = g.size();
  std::vector<std::int32_t> renumber(growth.centres.size(), -1);
  for (std::size_t s = 0; s < growth.centres.size(); ++s) {
    if (!growth.alive[s]) continue;
    renumber[s] = static_cast<std::int32_t>(out.centroids.size());
    const segmentation::detail::VoxelFeature& c = growth.centres[s];
    out.centroids.push_back(c.xyz);
    out.normals.push_back(c.normal);
    if (cloud.has_colors())
      out.colors.push_back({channel(c.rgb.x()), channel(c.rgb.y()), channel(c.rgb.z())});
  }
  const auto label_of = [&](std::size_t v) {
    const std::int32_t o = growth.owner[v];
    return o < 0 ? -1 : renumber[static_cast<std::size_t>(o)];
  };
  out.clusters.labels.assign(cloud.size(), -1);
  for (std::size_t v = 0; v < g.size(); ++v) {
    for (const std::uint32_t i : g.grid.points_of(v)) out.clusters.labels[i] = label_of(v);
  }
  out.clusters.indices = cluster_indices_from_labels(out.clusters.labels);
  for (std::size_t v = 0; v < g.size(); ++v) {
    const std::int32_t a = label_of(v);
    for (const std::uint32_t u : g.neighbours(v)) {
      const std::int32_t b = label_of(u);
      if (u > v && a >= 0 && b >= 0 && a != b)
        out.adjacency.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(out.adjacency.begin(), out.adjacency.end());
  out.adjacency.erase(std::unique(out.adjacency.begin(), out.adjacency.end()), out.adjacency.end());
  return out;
}

}  // namespace

Supervoxels estimate_supervoxels(const PointCloud& cloud, const SupervoxelOptions& options,
                                 const Progress& progress) {
  validate(cloud, options);
  const auto voxel = static_cast<float>(options.voxel_resolution);
  const auto seed = static_cast<float>(options.seed_resolution);
  const VoxelGraph g = segmentation::detail::build_voxel_graph(
      cloud, voxel, cloud.sensor_pose.translation(), progress.part(0, 0.3));
  const KdTree voxel_tree(g.centroids);
  std::size_t dropped = 0;
  const std::vector<std::uint32_t> seeds =
      g.size() ? choose_seeds(g, voxel_tree, seed, voxel, dropped) : std::vector<std::uint32_t>{};
  progress.update(0.4, "seeds chosen");
  progress.check_cancelled();

  const SupervoxelWeights weights{
      static_cast<float>(options.color_importance / (255.0 * 255.0)),
      static_cast<float>(options.spatial_importance / (3.0 * double(seed) * seed)),
      static_cast<float>(options.normal_importance)};
  // PCL's depth: int(1.8 seed / voxel) levels, the seed being the first.
  const double levels = std::floor(1.8 * options.seed_resolution / options.voxel_resolution);
  const auto rounds = static_cast<std::size_t>(std::min(levels, 1e9)) - 1;
  Growth growth = segmentation::detail::plant_seeds(g, seeds);
  const std::size_t passes = options.refinement_iterations + 1;
  for (std::size_t pass = 0; pass < passes; ++pass) {
    if (pass > 0) segmentation::detail::reseed(g, voxel_tree, growth);
    const double from = 0.4 + 0.5 * static_cast<double>(pass) / static_cast<double>(passes);
    segmentation::detail::expand(g, weights, rounds, growth,
                                 progress.part(from, from + 0.5 / static_cast<double>(passes)));
  }
  std::size_t unseeded = 0;
  if (options.label_every_voxel)
    unseeded = segmentation::detail::fill_unreached(g, weights, growth);
  Supervoxels out = collect(cloud, g, growth);
  out.clusters.dropped = dropped;
  out.unseeded_supervoxels = unseeded;
  progress.update(1.0, "supervoxels labelled");
  return out;
}

Supervoxels add_supervoxels(PointCloud& cloud, const SupervoxelOptions& options,
                            const Progress& progress) {
  Supervoxels result = estimate_supervoxels(cloud, options, progress);
  add_cluster_labels(cloud, result.clusters.labels, "supervoxel_id");
  return result;
}

}  // namespace cloudforge
