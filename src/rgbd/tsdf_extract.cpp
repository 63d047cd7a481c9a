// Surface extraction from the hashed volume: marching tetrahedra on the Kuhn split (the tables
// of surface/marching_cubes), with cubes spanning block borders. First one vertex per crossed
// voxel edge, numbered block by block in sorted key order (so the numbering is fixed before any
// face is made and is the same whatever the thread count), then each cube's six tetrahedra name
// the vertices of their edges, shared with every neighbouring cube.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/rgbd/tsdf_volume.hpp"
#include "rgbd/tsdf_store.hpp"
#include "surface/kuhn_tetrahedra.hpp"

namespace cloudforge {
namespace {

using rgbd::detail::Block;
using rgbd::detail::BlockKey;
using rgbd::detail::kSide;
using rgbd::detail::kVoxels;
using rgbd::detail::voxel_index;
using surface::detail::corner_offset;

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// The blocks in sorted key order, each with its 7 neighbours on the + sides (corner mask c:
// offset (c & 1, c >> 1 & 1, c >> 2 & 1) blocks; kNone when not allocated).
struct SortedBlocks {
  std::vector<const Block*> blocks;
  std::vector<BlockKey> keys;
  std::vector<std::array<std::uint32_t, 8>> neighbours;
};

SortedBlocks sort_blocks(const TsdfVolume::Store& store) {
  SortedBlocks s;
  const std::vector<std::uint32_t> order = store.sorted_order();
  std::vector<std::uint32_t> rank(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    rank[order[i]] = static_cast<std::uint32_t>(i);
    s.blocks.push_back(store.blocks[order[i]].get());
    s.keys.push_back(store.keys[order[i]]);
  }
  s.neighbours.resize(order.size());
  parallel_for(order.size(), 64, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      for (int c = 0; c < 8; ++c) {
        const BlockKey k{s.keys[i].x + corner_offset(c, 0), s.keys[i].y + corner_offset(c, 1),
                         s.keys[i].z + corner_offset(c, 2)};
        const auto it = store.index.find(k);
        s.neighbours[i][c] = it == store.index.end() ? kNone : rank[it->second];
      }
    }
  });
  return s;
}

// Voxel (x, y, z) of block i, each coordinate in 0..kSide (kSide: the next block's first).
struct VoxelRef {
  std::uint32_t block = kNone;
  int index = 0;
};

VoxelRef locate(const SortedBlocks& s, std::size_t i, int x, int y, int z) {
  const int c = (x / kSide) | (y / kSide) << 1 | (z / kSide) << 2;
  return {s.neighbours[i][c], voxel_index(x % kSide, y % kSide, z % kSide)};
}

struct Crossings {
  std::vector<std::array<std::uint8_t, kVoxels>> mask;    // bit d - 1: edge along d crosses 0
  std::vector<std::array<std::uint32_t, kVoxels>> first;  // id of each voxel's first vertex

  std::uint32_t id(const VoxelRef& v, unsigned direction) const {
    const unsigned before = mask[v.block][v.index] & ((1U << (direction - 1)) - 1);
    return first[v.block][v.index] + static_cast<std::uint32_t>(std::popcount(before));
  }
};

// One vertex per voxel edge along the directions in `directions` (bit d - 1 for mask d) whose
// two ends are observed and on either side of zero.
Crossings place_vertices(const SortedBlocks& s, unsigned directions, double vl, bool colour,
                         std::vector<Eigen::Vector3f>& points, std::vector<Rgb8>& colours) {
  const std::size_t n = s.blocks.size();
  Crossings cr;
  cr.mask.resize(n);
  cr.first.resize(n);
  std::vector<std::size_t> per_block(n + 1, 0);
  parallel_for(n, 16, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Block& block = *s.blocks[i];
      std::size_t count = 0;
      for (int v = 0; v < kVoxels; ++v) {
        std::uint8_t m = 0;
        if (block.weight[v] > 0) {
          const int x = v % kSide, y = (v / kSide) % kSide, z = v / (kSide * kSide);
          const bool below = block.tsdf[v] < 0;
          for (unsigned d = 1; d < 8; ++d) {
            if (((directions >> (d - 1)) & 1U) == 0) continue;
            const VoxelRef r = locate(s, i, x + corner_offset(int(d), 0),
                                      y + corner_offset(int(d), 1), z + corner_offset(int(d), 2));
            if (r.block == kNone) continue;
            const Block& other = *s.blocks[r.block];
            if (other.weight[r.index] > 0 && (other.tsdf[r.index] < 0) != below) {
              m = static_cast<std::uint8_t>(m | 1U << (d - 1));
            }
          }
        }
        cr.mask[i][v] = m;
        count += static_cast<std::size_t>(std::popcount(m));
      }
      per_block[i + 1] = count;
    }
  });
  for (std::size_t i = 0; i < n; ++i) per_block[i + 1] += per_block[i];
  if (per_block[n] > kNone) {
    throw InvalidArgument("volume", "the surface has more vertices than 32-bit indices address");
  }
  points.resize(per_block[n]);
  if (colour) colours.resize(per_block[n]);
  parallel_for(n, 16, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Block& block = *s.blocks[i];
      auto next = static_cast<std::uint32_t>(per_block[i]);
      for (int v = 0; v < kVoxels; ++v) {
        cr.first[i][v] = next;
        if (cr.mask[i][v] == 0) continue;
        const int x = v % kSide, y = (v / kSide) % kSide, z = v / (kSide * kSide);
        const Eigen::Vector3d here(s.keys[i].x * kSide + x + 0.5, s.keys[i].y * kSide + y + 0.5,
                                   s.keys[i].z * kSide + z + 0.5);
        const double a = block.tsdf[v];
        for (unsigned d = 1; d < 8; ++d) {
          if (((cr.mask[i][v] >> (d - 1)) & 1U) == 0) continue;
          const Eigen::Vector3i step(corner_offset(int(d), 0), corner_offset(int(d), 1),
                                     corner_offset(int(d), 2));
          const VoxelRef r = locate(s, i, x + step.x(), y + step.y(), z + step.z());
          const Block& other = *s.blocks[r.block];
          const double t = a / (a - static_cast<double>(other.tsdf[r.index]));
          points[next] = (vl * (here + t * step.cast<double>())).cast<float>();
          if (colour) {
            const Rgb8 p = block.colour[v], q = other.colour[r.index];
            auto mix = [t](std::uint8_t lo, std::uint8_t hi) {
              return static_cast<std::uint8_t>(std::lround(lo + t * (double(hi) - lo)));
            };
            colours[next] = {mix(p.r, q.r), mix(p.g, q.g), mix(p.b, q.b)};
          }
          ++next;
        }
      }
    }
  });
  return cr;
}

// The faces of the cubes whose low corner is a voxel of block i.
void block_faces(const SortedBlocks& s, const Crossings& cr, std::size_t i,
                 const std::vector<Eigen::Vector3f>& vertices, std::vector<Triangle>& out) {
  const auto& tables = surface::detail::kuhn_tables();
  for (int v = 0; v < kVoxels; ++v) {
    const int x = v % kSide, y = (v / kSide) % kSide, z = v / (kSide * kSide);
    std::array<VoxelRef, 8> corner;
    unsigned below = 0, unknown = 0;
    for (int c = 0; c < 8; ++c) {
      corner[c] =
          locate(s, i, x + corner_offset(c, 0), y + corner_offset(c, 1), z + corner_offset(c, 2));
      const Block* b = corner[c].block == kNone ? nullptr : s.blocks[corner[c].block];
      if (b == nullptr || !(b->weight[corner[c].index] > 0)) {
        unknown |= 1U << c;
        continue;
      }
      below |= static_cast<unsigned>(b->tsdf[corner[c].index] < 0) << c;
    }
    if (unknown != 0 || below == 0 || below == 255) continue;  // needs every corner observed
    for (int t = 0; t < 6; ++t) {
      unsigned m = 0;
      for (int k = 0; k < 4; ++k) m |= ((below >> tables.corners[t][k]) & 1U) << k;
      const surface::detail::TetCase& piece = tables.cases[t][m];
      if (piece.count == 0) continue;
      std::array<std::uint32_t, 4> id{};
      for (int k = 0; k < piece.count; ++k) {
        const surface::detail::GridEdge& edge = tables.edges[t][piece.edges[k]];
        id[k] = cr.id(corner[edge.corner], edge.direction);
      }
      if (piece.count == 3) {
        out.push_back({id[0], id[1], id[2]});
      } else if ((vertices[id[0]] - vertices[id[2]]).squaredNorm() <=
                 (vertices[id[1]] - vertices[id[3]]).squaredNorm()) {
        out.push_back({id[0], id[1], id[2]});  // the quad split along its shorter diagonal
        out.push_back({id[0], id[2], id[3]});
      } else {
        out.push_back({id[0], id[1], id[3]});
        out.push_back({id[1], id[2], id[3]});
      }
    }
  }
}

}  // namespace

TriangleMesh TsdfVolume::extract_mesh() const {
  TriangleMesh mesh;
  const SortedBlocks s = sort_blocks(*store_);
  if (s.blocks.empty()) return mesh;
  const Crossings cr = place_vertices(s, 0x7F, options_.voxel_length, options_.with_color,
                                      mesh.vertices, mesh.vertex_colors);
  std::vector<std::vector<Triangle>> faces(s.blocks.size());
  parallel_for(s.blocks.size(), 16, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) block_faces(s, cr, i, mesh.vertices, faces[i]);
  });
  std::size_t total = 0;
  for (const auto& f : faces) total += f.size();
  mesh.triangles.reserve(total);
  for (const auto& f : faces) mesh.triangles.insert(mesh.triangles.end(), f.begin(), f.end());
  drop_unused_vertices(mesh);  // crossed edges whose every cube had an unobserved corner
  return mesh;
}

PointCloud TsdfVolume::extract_points() const {
  PointCloud cloud;
  const SortedBlocks s = sort_blocks(*store_);
  // Directions 1, 2 and 4: the x, y and z edges.
  place_vertices(s, 0b1011, options_.voxel_length, options_.with_color, cloud.points, cloud.colors);
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  cloud.height = 1;
  return cloud;
}

}  // namespace cloudforge
