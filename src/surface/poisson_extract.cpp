// Surface following on the finest lattice: the finest level's crossed cells first (values from
// its solution), then, breadth first from the faces where the surface leaves them, cells whose
// corners are evaluated from coarser depths. A tetrahedral-grid edge belongs to the cube at its
// low end, which numbers its vertices; faces name them through that cube, as marching_cubes does.
#include "surface/poisson_extract.hpp"

#include <bit>
#include <deque>
#include <unordered_map>
#include <unordered_set>

#include "cloudforge/core/parallel.hpp"
#include "surface/kuhn_tetrahedra.hpp"
#include "surface/poisson_solver.hpp"

namespace cloudforge::surface::detail {
namespace {

struct Cube {
  std::uint64_t code = 0;
  std::array<float, 8> value{};
};

unsigned below_mask(const Cube& cube, float iso) {
  unsigned m = 0;
  for (unsigned k = 0; k < 8; ++k) m |= static_cast<unsigned>(cube.value[k] < iso) << k;
  return m;
}

// Calls f(neighbour coordinates) across each face of the cube whose corners straddle iso.
template <typename F>
void for_crossed_faces(const std::array<std::uint32_t, 3>& c, unsigned below, std::uint32_t n,
                       const F& f) {
  for (int axis = 0; axis < 3; ++axis) {
    for (unsigned side = 0; side < 2; ++side) {
      unsigned face = 0, count = 0;
      for (unsigned k = 0; k < 8; ++k) {
        if (((k >> axis) & 1U) != side) continue;
        face += (below >> k) & 1U;
        ++count;
      }
      if (face == 0 || face == count) continue;
      if (side == 0 && c[axis] == 0) continue;
      if (side == 1 && c[axis] + 1 >= n) continue;
      std::array<std::uint32_t, 3> next = c;
      next[axis] = side ? c[axis] + 1 : c[axis] - 1;
      f(next);
    }
  }
}

std::vector<Cube> follow_surface(const std::vector<Level>& levels,
                                 const std::vector<std::uint64_t>& sample_cells, float iso) {
  const Level& fine = levels.back();
  const std::uint32_t n = 1U << fine.depth;
  std::vector<Cube> all(fine.cells.size());
  std::vector<std::uint8_t> crossed(fine.cells.size(), 0);
  parallel_for(fine.cells.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      all[i].code = fine.cells[i];
      for (int k = 0; k < 8; ++k) all[i].value[k] = fine.solution[fine.cell_corners[i][k]];
      const unsigned m = below_mask(all[i], iso);
      crossed[i] = m != 0 && m != 255;
    }
  });
  std::vector<Cube> cubes;
  std::deque<std::uint64_t> queue;
  std::unordered_set<std::uint64_t> visited;
  const auto visit = [&](const std::array<std::uint32_t, 3>& c) {
    const std::uint64_t code = morton_encode(c[0], c[1], c[2]);
    if (fine.cell_index.find(code) != CodeMap::kMissing) return;  // the finest level has it
    if (visited.insert(code).second) queue.push_back(code);
  };
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!crossed[i]) continue;
    cubes.push_back(all[i]);
    for_crossed_faces(morton_decode(all[i].code), below_mask(all[i], iso), n, visit);
  }
  // Where the finest depth was not refined, the samples' own cells seed the surface.
  for (std::uint64_t code : sample_cells) {
    const auto c = morton_decode(code);
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = -1; side <= 1; side += 2) {
        std::array<std::uint32_t, 3> next = c;
        next[axis] = static_cast<std::uint32_t>(static_cast<int>(c[axis]) + side);
        if (next[axis] < n) visit(next);
      }
    }
    visit(c);
  }
  std::unordered_map<std::uint64_t, float> cache;
  const auto value = [&](const std::array<std::uint32_t, 3>& q) {
    const std::uint64_t code = morton_encode(q[0], q[1], q[2]);
    const std::uint32_t i = fine.corner_index.find(code);
    if (i != CodeMap::kMissing) return fine.solution[i];
    const auto it = cache.find(code);
    if (it != cache.end()) return it->second;
    const float v = evaluate_corner(levels, fine.depth, q);
    cache.emplace(code, v);
    return v;
  };
  while (!queue.empty()) {
    Cube cube{queue.front(), {}};
    queue.pop_front();
    const auto c = morton_decode(cube.code);
    for (std::uint32_t k = 0; k < 8; ++k) {
      cube.value[k] = value({c[0] + (k & 1), c[1] + (k >> 1 & 1), c[2] + (k >> 2)});
    }
    const unsigned m = below_mask(cube, iso);
    if (m == 0 || m == 255) continue;
    cubes.push_back(cube);
    for_crossed_faces(c, m, n, visit);
  }
  return cubes;
}

// Where the cube's trilinear function crosses iso on the edge from corner 0 along `step`: exact
// on the axes (linear there), bisected on the diagonals, where the function is not linear.
float edge_root(const std::array<float, 8>& value, const Eigen::Vector3f& step, float iso) {
  const float
      v0 = value[0],
      v1 = value[static_cast<std::size_t>(int(step.x()) | int(step.y()) << 1 | int(step.z()) << 2)];
  if (step.sum() == 1) return (iso - v0) / (v1 - v0);
  const auto at = [&](float t) {
    const auto w = trilinear_weights(t * step);
    float f = 0;
    for (int k = 0; k < 8; ++k) f += w[k] * value[k];
    return f - iso;
  };
  float lo = 0, hi = 1;
  const bool rising = v1 > v0;
  for (int it = 0; it < 16; ++it) {
    const float mid = (lo + hi) / 2;
    if ((at(mid) < 0) == rising) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return (lo + hi) / 2;
}

}  // namespace

IsoSurface extract_iso_surface(const std::vector<Level>& levels,
                               const std::vector<std::uint64_t>& sample_cells, float iso) {
  const std::vector<Cube> cubes = follow_surface(levels, sample_cells, iso);
  const float n = static_cast<float>(1U << levels.back().depth);
  std::vector<std::uint64_t> codes(cubes.size());
  for (std::size_t i = 0; i < cubes.size(); ++i) codes[i] = cubes[i].code;
  CodeMap index;
  index.build(codes);
  // Crossed edges from each cube's low corner (bit d - 1 for direction d).
  std::vector<std::uint8_t> own(cubes.size());
  std::vector<std::uint32_t> first(cubes.size() + 1, 0);
  for (std::size_t i = 0; i < cubes.size(); ++i) {
    const bool low = cubes[i].value[0] < iso;
    unsigned m = 0;
    for (unsigned d = 1; d < 8; ++d)
      m |= static_cast<unsigned>((cubes[i].value[d] < iso) != low) << (d - 1);
    own[i] = static_cast<std::uint8_t>(m);
    first[i + 1] = first[i] + static_cast<std::uint32_t>(std::popcount(m));
  }
  IsoSurface out;
  out.vertices.resize(first.back());
  parallel_for(cubes.size(), 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const auto c = morton_decode(cubes[i].code);
      const Eigen::Vector3f base(static_cast<float>(c[0]), static_cast<float>(c[1]),
                                 static_cast<float>(c[2]));
      std::uint32_t next = first[i];
      for (unsigned d = 1; d < 8; ++d) {
        if (((own[i] >> (d - 1)) & 1U) == 0) continue;
        const Eigen::Vector3f step(float(d & 1), float(d >> 1 & 1), float(d >> 2));
        const float t = edge_root(cubes[i].value, step, iso);
        out.vertices[next++] = (base + t * step) / n;
      }
    }
  });
  const auto& tables = kuhn_tables();
  constexpr std::size_t kBlock = 4096;
  std::vector<std::vector<Triangle>> blocks((cubes.size() + kBlock - 1) / kBlock);
  parallel_for(blocks.size(), 1, [&](std::size_t bb, std::size_t be) {
    for (std::size_t blk = bb; blk < be; ++blk) {
      auto& faces = blocks[blk];
      for (std::size_t i = blk * kBlock; i < std::min(cubes.size(), (blk + 1) * kBlock); ++i) {
        const unsigned below = below_mask(cubes[i], iso);
        const auto c = morton_decode(cubes[i].code);
        for (int t = 0; t < 6; ++t) {
          unsigned m = 0;
          for (int k = 0; k < 4; ++k) m |= ((below >> tables.corners[t][k]) & 1U) << k;
          const TetCase& piece = tables.cases[t][m];
          if (piece.count == 0) continue;
          std::array<std::uint32_t, 4> v{};
          bool missing = false;
          for (int k = 0; k < piece.count; ++k) {
            const GridEdge& edge = tables.edges[t][piece.edges[k]];
            std::uint32_t owner = static_cast<std::uint32_t>(i);
            if (edge.corner != 0) {
              owner = index.find(morton_encode(c[0] + (edge.corner & 1U),
                                               c[1] + (edge.corner >> 1 & 1U),
                                               c[2] + (edge.corner >> 2)));
            }
            if (owner == CodeMap::kMissing) {
              missing = true;  // the edge's cube lies outside the followed surface (cube border)
              break;
            }
            const unsigned before = own[owner] & ((1U << (edge.direction - 1)) - 1);
            v[k] = first[owner] + static_cast<std::uint32_t>(std::popcount(before));
          }
          if (missing) continue;
          if (piece.count == 3) {
            faces.push_back({v[0], v[1], v[2]});
          } else if ((out.vertices[v[0]] - out.vertices[v[2]]).squaredNorm() <=
                     (out.vertices[v[1]] - out.vertices[v[3]]).squaredNorm()) {
            faces.push_back({v[0], v[1], v[2]});
            faces.push_back({v[0], v[2], v[3]});
          } else {
            faces.push_back({v[0], v[1], v[3]});
            faces.push_back({v[1], v[2], v[3]});
          }
        }
      }
    }
  });
  std::size_t total = 0;
  for (const auto& f : blocks) total += f.size();
  out.triangles.reserve(total);
  for (const auto& f : blocks) out.triangles.insert(out.triangles.end(), f.begin(), f.end());
  return out;
}

}  // namespace cloudforge::surface::detail
