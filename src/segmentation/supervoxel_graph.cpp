#include "segmentation/supervoxel_graph.hpp"

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <utility>

#include <Eigen/Eigenvalues>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"

namespace cloudforge::segmentation::detail {
namespace {

VoxelHashGrid make_grid(const PointCloud& cloud, float voxel_size) {
  try {
    return VoxelHashGrid(cloud.points, VoxelLattice{voxel_size, Eigen::Vector3f::Zero()});
  } catch (const InvalidArgument& e) {
    if (e.option() != "voxel_size") throw;
    throw InvalidArgument("voxel_resolution",
                          "too small for the cloud's extent (a voxel index passes 2^62)");
  }
}

VoxelKey shifted(const VoxelKey& k, int dx, int dy, int dz) {
  return {k.x + dx, k.y + dy, k.z + dz};
}

// Mean position, colour and (cloud) normal of each voxel's points, summed in index order.
void average_points(const PointCloud& cloud, VoxelGraph& g, std::vector<std::uint8_t>& estimate) {
  const bool colors = cloud.has_colors();
  const bool normals = cloud.has_normals();
  parallel_for(g.size(), 64, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rgb = Eigen::Vector3d::Zero();
      Eigen::Vector3f normal = Eigen::Vector3f::Zero();
      const std::span<const std::uint32_t> points = g.grid.points_of(v);
      for (const std::uint32_t i : points) {
        xyz += cloud.points[i].cast<double>();
        if (colors) rgb += Eigen::Vector3d(cloud.colors[i].r, cloud.colors[i].g, cloud.colors[i].b);
        if (normals && cloud.normals[i].allFinite()) normal += cloud.normals[i];
      }
      const double count = static_cast<double>(points.size());
      VoxelFeature& f = g.voxels[v];
      f.xyz = (xyz / count).cast<float>();
      f.rgb = (rgb / count).cast<float>();
      const float length = normal.norm();
      if (length > 0 && std::isfinite(length)) f.normal = normal / length;
      estimate[v] = !(length > 0 && std::isfinite(length));
      g.centroids[v] = f.xyz;
    }
  });
}

// The occupied 26-neighbours of every voxel, as compressed rows: one binary search per (x, y)
// column of the 3 x 3 around it (keys are sorted by x, then y, then z).
void link_neighbours(VoxelGraph& g) {
  const std::span<const VoxelKey> keys = g.grid.keys();
  std::vector<std::array<std::uint32_t, 26>> found(g.size());
  std::vector<std::uint8_t> count(g.size(), 0);
  parallel_for(g.size(), 64, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      const VoxelKey& k = keys[v];
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          const VoxelKey low = shifted(k, dx, dy, -1);
          for (auto it = std::lower_bound(keys.begin(), keys.end(), low);
               it != keys.end() && it->x == low.x && it->y == low.y && it->z <= k.z + 1; ++it) {
            const auto u = static_cast<std::uint32_t>(it - keys.begin());
            if (u != v) found[v][count[v]++] = u;
          }
        }
      }
      std::sort(found[v].begin(), found[v].begin() + count[v]);
    }
  });
  g.offsets.assign(g.size() + 1, 0);
  for (std::size_t v = 0; v < g.size(); ++v) g.offsets[v + 1] = g.offsets[v] + count[v];
  g.adjacent.resize(g.offsets.back());
  for (std::size_t v = 0; v < g.size(); ++v) {
    std::copy(found[v].begin(), found[v].begin() + count[v], g.adjacent.begin() + g.offsets[v]);
  }
}

// The plane normal of the centroids of v, its neighbours and theirs (each once; PCL counts
// repeats), facing the viewpoint.
Eigen::Vector3f estimated_normal(const VoxelGraph& g, std::size_t v,
                                 const Eigen::Vector3f& viewpoint,
                                 std::vector<std::uint32_t>& near) {
  // The 2-ring lies in the 5 x 5 x 5 voxels around v: a bit per cell marks the ones listed.
  const VoxelKey& centre = g.grid.key(v);
  std::bitset<125> seen;
  near.clear();
  const auto visit = [&](std::uint32_t u) {
    const VoxelKey& k = g.grid.key(u);
    const auto cell = static_cast<std::size_t>((k.x - centre.x + 2) * 25 +
                                               (k.y - centre.y + 2) * 5 + (k.z - centre.z + 2));
    if (!seen[cell]) {
      seen[cell] = true;
      near.push_back(u);
    }
  };
  visit(static_cast<std::uint32_t>(v));
  for (const std::uint32_t u : g.neighbours(v)) {
    visit(u);
    for (const std::uint32_t w : g.neighbours(u)) visit(w);
  }
  if (near.size() < 3) return Eigen::Vector3f::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const std::uint32_t u : near) mean += g.voxels[u].xyz.cast<double>();
  mean /= static_cast<double>(near.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const std::uint32_t u : near) {
    const Eigen::Vector3d d = g.voxels[u].xyz.cast<double>() - mean;
    covariance += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(covariance);
  Eigen::Vector3f normal = solver.eigenvectors().col(0).cast<float>().normalized();
  if (!normal.allFinite()) return Eigen::Vector3f::Zero();
  if ((viewpoint - g.voxels[v].xyz).dot(normal) < 0) normal = -normal;
  return normal;
}

}  // namespace

VoxelGraph build_voxel_graph(const PointCloud& cloud, float voxel_size,
                             const Eigen::Vector3f& viewpoint, const Progress& progress) {
  if (cloud.has_colors() && cloud.colors.size() != cloud.size()) {
    throw InvalidArgument("colors", "must hold one colour per point");
  }
  if (cloud.has_normals() && cloud.normals.size() != cloud.size()) {
    throw InvalidArgument("normals", "must hold one normal per point");
  }
  VoxelGraph g{make_grid(cloud, voxel_size), {}, {}, {}, {}};
  g.voxels.resize(g.grid.voxel_count());
  g.centroids.resize(g.size());
  std::vector<std::uint8_t> estimate(g.size(), 1);
  average_points(cloud, g, estimate);
  progress.check_cancelled();
  link_neighbours(g);
  progress.update(0.5, "voxels linked");
  progress.check_cancelled();
  parallel_for(g.size(), 64, [&](std::size_t begin, std::size_t end) {
    std::vector<std::uint32_t> near;
    for (std::size_t v = begin; v < end; ++v) {
      if (estimate[v]) g.voxels[v].normal = estimated_normal(g, v, viewpoint, near);
    }
  });
  progress.update(1.0, "voxel normals");
  progress.check_cancelled();
  return g;
}

}  // namespace cloudforge::segmentation::detail
