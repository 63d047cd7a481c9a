#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "cloudforge/core/error.hpp"
#include "cloudforge/search/all_points_knn.hpp"
#include "cloudforge/segmentation/region_growing.hpp"
#include "segmentation/radius_pass.hpp"
#include "segmentation/region_labels.hpp"

namespace cloudforge {
namespace {

using Rgb = std::array<std::uint32_t, 3>;

void validate(const PointCloud& cloud, const ColorRegionGrowingOptions& o) {
  segmentation::detail::check_cloud_size(cloud.size());
  const auto check_color = [](double v, const char* name) {
    if (!(v >= 0) || !std::isfinite(v))
      throw InvalidArgument(name, "must be in [0, 442] RGB units");
  };
  check_color(o.point_color_threshold, "point_color_threshold");
  check_color(o.region_color_threshold, "region_color_threshold");
  segmentation::detail::checked_radius(o.distance_threshold, "distance_threshold");
  if (o.k < 2) throw InvalidArgument("k", "must be >= 2 neighbours (the point included)");
  if (o.region_neighbors < o.k) throw InvalidArgument("region_neighbors", "must be >= k");
  if (o.min_cluster_size < 1) throw InvalidArgument("min_cluster_size", "must be >= 1 point");
  if (o.max_cluster_size < o.min_cluster_size) {
    throw InvalidArgument("max_cluster_size", "must be >= min_cluster_size");
  }
  if (!cloud.has_colors()) {
    throw InvalidArgument("colors", "the cloud has none: colour region growing needs them");
  }
  if (cloud.colors.size() != cloud.size()) {
    throw InvalidArgument("colors", "must hold one colour per point");
  }
}

float color_distance2(const Rgb& a, const Rgb& b) {
  float sum = 0;
  for (int c = 0; c < 3; ++c) {
    const float d = static_cast<float>(a[c]) - static_cast<float>(b[c]);
    sum += d * d;
  }
  return sum;
}

Rgb rgb(const Rgb8& c) {
  return {c.r, c.g, c.b};
}

// Regions grown in index order over the first k neighbours of similar colour.
std::int32_t grow(const PointCloud& cloud, const NeighborLists& lists, std::size_t k, float limit2,
                  std::vector<std::int32_t>& region) {
  std::vector<std::uint32_t> queue;
  std::int32_t regions = 0;
  for (std::size_t seed = 0; seed < cloud.size(); ++seed) {
    if (region[seed] >= 0 || !cloud.points[seed].allFinite()) continue;
    queue.assign(1, static_cast<std::uint32_t>(seed));
    region[seed] = regions;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::uint32_t current = queue[head];
      const std::span<const Neighbor> hood = lists.of(current);
      for (std::size_t j = 0; j < hood.size() && j < k; ++j) {
        const std::uint32_t nb = hood[j].index;
        if (region[nb] >= 0) continue;
        if (color_distance2(rgb(cloud.colors[current]), rgb(cloud.colors[nb])) > limit2) continue;
        region[nb] = regions;
        queue.push_back(nb);
      }
    }
    ++regions;
  }
  return regions;
}

// Per region: its nearest neighbouring regions (squared distance of their closest listed points,
// at most `keep` of them, nearest first).
std::vector<std::vector<std::pair<float, std::int32_t>>> region_neighbours(
    const NeighborLists& lists, const std::vector<std::int32_t>& region, std::size_t regions,
    std::size_t keep) {
  std::vector<std::vector<std::pair<float, std::int32_t>>> out(regions);
  for (std::size_t i = 0; i < region.size(); ++i) {
    if (region[i] < 0) continue;
    auto& list = out[static_cast<std::size_t>(region[i])];
    for (const Neighbor& nb : lists.of(i)) {
      const std::int32_t other = region[nb.index];
      if (other != region[i] && other >= 0) list.emplace_back(nb.squared_distance, other);
    }
  }
  for (auto& list : out) {
    // The nearest distance per region, then the `keep` nearest regions.
    std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) {
      return a.second != b.second ? a.second < b.second : a.first < b.first;
    });
    list.erase(std::unique(list.begin(), list.end(),
                           [](const auto& a, const auto& b) { return a.second == b.second; }),
               list.end());
    std::sort(list.begin(), list.end());
    if (list.size() > keep) list.resize(keep);
  }
  return out;
}

}  // namespace

Clusters estimate_color_region_growing(const PointCloud& cloud,
                                       const ColorRegionGrowingOptions& options,
                                       const Progress& progress) {
  validate(cloud, options);
  const std::size_t n = cloud.size();
  // The kNN graph's search (KdTree::knn's lists, ties by index, several times faster).
  const NeighborLists lists =
      knn_all(cloud.points, options.region_neighbors, progress.part(0, 0.5));
  progress.update(0.5, "neighbours found");
  progress.check_cancelled();

  std::vector<std::int32_t> segment(n, -1);
  const auto point_limit2 =
      static_cast<float>(options.point_color_threshold * options.point_color_threshold);
  const auto segments =
      static_cast<std::size_t>(grow(cloud, lists, options.k, point_limit2, segment));
  progress.update(0.7, "regions grown");

  // Mean colour per segment, channel means rounded down (PCL's integer means).
  std::vector<Rgb> sum(segments, Rgb{0, 0, 0});
  std::vector<std::uint32_t> size(segments, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (segment[i] < 0) continue;
    const auto s = static_cast<std::size_t>(segment[i]);
    const Rgb c = rgb(cloud.colors[i]);
    for (int ch = 0; ch < 3; ++ch) sum[s][ch] += c[ch];
    ++size[s];
  }
  for (std::size_t s = 0; s < segments; ++s) {
    for (int ch = 0; ch < 3; ++ch) sum[s][ch] /= size[s];
  }
  const auto near = region_neighbours(lists, segment, segments, options.region_neighbors);

  // Merge by colour, in segment order: a segment's close, similar, still unassigned neighbours
  // join its group.
  const auto distance2 =
      static_cast<float>(options.distance_threshold * options.distance_threshold);
  const auto region_limit2 =
      static_cast<float>(options.region_color_threshold * options.region_color_threshold);
  std::vector<std::int32_t> group(segments, -1);
  std::int32_t groups = 0;
  for (std::size_t s = 0; s < segments; ++s) {
    if (group[s] < 0) group[s] = groups++;
    for (const auto& [d2, other] : near[s]) {
      if (d2 > distance2 || group[static_cast<std::size_t>(other)] >= 0) continue;
      if (color_distance2(sum[s], sum[static_cast<std::size_t>(other)]) < region_limit2) {
        group[static_cast<std::size_t>(other)] = group[s];
      }
    }
  }

  // Small groups join the group of their nearest neighbouring segment, in group order.
  std::vector<std::size_t> group_size(static_cast<std::size_t>(groups), 0);
  std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(groups));
  for (std::size_t s = 0; s < segments; ++s) {
    group_size[static_cast<std::size_t>(group[s])] += size[s];
    members[static_cast<std::size_t>(group[s])].push_back(s);
  }
  for (std::size_t g = 0; g < members.size(); ++g) {
    if (group_size[g] == 0 || group_size[g] >= options.min_cluster_size) continue;
    std::pair<float, std::int32_t> best{std::numeric_limits<float>::max(), -1};
    for (const std::size_t s : members[g]) {
      for (const auto& entry : near[s]) {
        if (group[static_cast<std::size_t>(entry.second)] != static_cast<std::int32_t>(g)) {
          best = std::min(best, entry);
        }
      }
    }
    if (best.second < 0) continue;
    const auto target = static_cast<std::size_t>(group[static_cast<std::size_t>(best.second)]);
    for (const std::size_t s : members[g]) group[s] = static_cast<std::int32_t>(target);
    members[target].insert(members[target].end(), members[g].begin(), members[g].end());
    members[g].clear();
    group_size[target] += group_size[g];
    group_size[g] = 0;
  }

  std::vector<std::int32_t> label(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (segment[i] >= 0) label[i] = group[static_cast<std::size_t>(segment[i])];
  }
  progress.update(1.0, "regions merged");
  return segmentation::detail::keep_regions(label, static_cast<std::size_t>(groups),
                                            options.min_cluster_size, options.max_cluster_size);
}

}  // namespace cloudforge
