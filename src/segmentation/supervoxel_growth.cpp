#include "segmentation/supervoxel_growth.hpp"

#include <cmath>
#include <limits>

#include "cloudforge/core/parallel.hpp"

namespace cloudforge::segmentation::detail {
namespace {

constexpr float kFar = std::numeric_limits<float>::max();

// Each live supervoxel's voxels (ascending), as compressed rows over the owner array.
void voxels_by_owner(const Growth& growth, std::vector<std::uint32_t>& start,
                     std::vector<std::uint32_t>& items) {
  start.assign(growth.centres.size() + 1, 0);
  for (const std::int32_t o : growth.owner) {
    if (o >= 0) ++start[static_cast<std::size_t>(o) + 1];
  }
  for (std::size_t s = 0; s < growth.centres.size(); ++s) start[s + 1] += start[s];
  items.resize(start.back());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t v = 0; v < growth.owner.size(); ++v) {
    if (growth.owner[v] >= 0)
      items[fill[static_cast<std::size_t>(growth.owner[v])]++] = static_cast<std::uint32_t>(v);
  }
}

}  // namespace

float supervoxel_distance(const VoxelFeature& centre, const VoxelFeature& voxel,
                          const SupervoxelWeights& w) {
  const float dn = 1.0f - std::abs(centre.normal.dot(voxel.normal));
  return std::sqrt(w.color * (centre.rgb - voxel.rgb).squaredNorm() +
                   w.spatial * (centre.xyz - voxel.xyz).squaredNorm() + w.normal * dn * dn);
}

Growth plant_seeds(const VoxelGraph& g, const std::vector<std::uint32_t>& seeds) {
  Growth growth;
  growth.owner.assign(g.size(), -1);
  growth.distance.assign(g.size(), kFar);
  growth.claimed.assign(g.size(), 0);
  growth.alive.assign(seeds.size(), 1);
  growth.centres.reserve(seeds.size());
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    growth.owner[seeds[s]] = static_cast<std::int32_t>(s);
    growth.distance[seeds[s]] = 0;
    growth.centres.push_back(g.voxels[seeds[s]]);
  }
  return growth;
}

void expand(const VoxelGraph& g, const SupervoxelWeights& w, std::size_t rounds, Growth& growth,
            const Progress& progress) {
  std::vector<std::uint32_t> start, items;
  for (std::size_t round = 1; round <= rounds; ++round) {
    progress.check_cancelled();
    const auto stamp = static_cast<std::uint32_t>(round);
    voxels_by_owner(growth, start, items);
    bool took = false;
    // In supervoxel order, each grows from the voxels it held when the round began and still
    // holds, stealing neighbours nearer to it than to their owner (PCL's expand()).
    for (std::size_t s = 0; s < growth.centres.size(); ++s) {
      if (!growth.alive[s]) continue;
      const auto self = static_cast<std::int32_t>(s);
      const VoxelFeature& centre = growth.centres[s];
      for (std::uint32_t k = start[s]; k < start[s + 1]; ++k) {
        const std::uint32_t v = items[k];
        if (growth.owner[v] != self || growth.claimed[v] == stamp) continue;
        for (const std::uint32_t u : g.neighbours(v)) {
          if (growth.owner[u] == self) continue;
          const float d = supervoxel_distance(centre, g.voxels[u], w);
          if (!(d < growth.distance[u])) continue;
          growth.distance[u] = d;
          growth.owner[u] = self;
          growth.claimed[u] = stamp;
          took = true;
        }
      }
    }
    update_centres(g, growth);
    progress.update(static_cast<double>(round) / static_cast<double>(rounds), "supervoxels grown");
    if (!took) break;
  }
}

void update_centres(const VoxelGraph& g, Growth& growth) {
  const std::size_t count = growth.centres.size();
  std::vector<Eigen::Vector3d> xyz(count, Eigen::Vector3d::Zero()), rgb = xyz;
  std::vector<Eigen::Vector3f> normal(count, Eigen::Vector3f::Zero());
  std::vector<std::uint32_t> size(count, 0);
  for (std::size_t v = 0; v < g.size(); ++v) {
    if (growth.owner[v] < 0) continue;
    const auto s = static_cast<std::size_t>(growth.owner[v]);
    xyz[s] += g.voxels[v].xyz.cast<double>();
    rgb[s] += g.voxels[v].rgb.cast<double>();
    normal[s] += g.voxels[v].normal;
    ++size[s];
  }
  for (std::size_t s = 0; s < count; ++s) {
    if (size[s] == 0) {
      growth.alive[s] = 0;
      continue;
    }
    const double n = static_cast<double>(size[s]);
    VoxelFeature& c = growth.centres[s];
    c.xyz = (xyz[s] / n).cast<float>();
    c.rgb = (rgb[s] / n).cast<float>();
    const float length = normal[s].norm();
    c.normal = length > 0 ? Eigen::Vector3f(normal[s] / length) : Eigen::Vector3f::Zero();
  }
}

void reseed(const VoxelGraph& g, const KdTree& voxel_tree, Growth& growth) {
  std::vector<std::uint32_t> nearest(growth.centres.size(), 0);
  parallel_for(nearest.size(), 64, [&](std::size_t begin, std::size_t end) {
    std::vector<Neighbor> found;
    for (std::size_t s = begin; s < end; ++s) {
      voxel_tree.knn(growth.centres[s].xyz, 1, found);
      if (!found.empty()) nearest[s] = found[0].index;
    }
  });
  growth.owner.assign(g.size(), -1);
  growth.distance.assign(g.size(), kFar);
  growth.claimed.assign(g.size(), 0);
  for (std::size_t s = 0; s < nearest.size(); ++s) {
    if (!growth.alive[s]) continue;
    if (growth.owner[nearest[s]] >= 0) {
      growth.alive[s] = 0;
      continue;
    }
    growth.owner[nearest[s]] = static_cast<std::int32_t>(s);
    growth.distance[nearest[s]] = 0;
  }
}

std::size_t fill_unreached(const VoxelGraph& g, const SupervoxelWeights& w, Growth& growth) {
  // Rounds read the owners as they were when the round began: order-free, so parallel.
  std::vector<std::int32_t> next;
  for (bool joined = true; joined;) {
    next = growth.owner;
    parallel_for(g.size(), 256, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v) {
        if (growth.owner[v] >= 0) continue;
        float best = kFar;
        for (const std::uint32_t u : g.neighbours(v)) {
          const std::int32_t o = growth.owner[u];
          if (o < 0) continue;
          const float d =
              supervoxel_distance(growth.centres[static_cast<std::size_t>(o)], g.voxels[v], w);
          if (d < best || (d == best && o < next[v]) || next[v] < 0) {
            best = d;
            next[v] = o;
          }
        }
        growth.distance[v] = best;
      }
    });
    joined = next != growth.owner;
    growth.owner.swap(next);
  }
  // What is left has no owned neighbour: whole connected groups no seed reached.
  std::size_t made = 0;
  std::vector<std::uint32_t> queue;
  for (std::size_t v = 0; v < g.size(); ++v) {
    if (growth.owner[v] >= 0) continue;
    const auto label = static_cast<std::int32_t>(growth.centres.size());
    growth.centres.push_back(g.voxels[v]);
    growth.alive.push_back(1);
    ++made;
    queue.assign(1, static_cast<std::uint32_t>(v));
    growth.owner[v] = label;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      for (const std::uint32_t u : g.neighbours(queue[head])) {
        if (growth.owner[u] >= 0) continue;
        growth.owner[u] = label;
        queue.push_back(u);
      }
    }
  }
  update_centres(g, growth);
  return made;
}

}  // namespace cloudforge::segmentation::detail
