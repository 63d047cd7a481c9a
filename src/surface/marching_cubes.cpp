// Marching tetrahedra on the Kuhn split: first one vertex per crossed grid edge (numbered slice
// by slice, so the numbering is fixed before any face is made), then each cube's six
// tetrahedra look their pieces up in the derived tables and name the vertices of their edges.
#include "cloudforge/surface/marching_cubes.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "surface/kuhn_tetrahedra.hpp"

namespace cloudforge {
namespace {

using surface::detail::corner_offset;

struct Lattice {
  std::size_t nx, ny, nz, slice;
  std::size_t step(unsigned direction_or_corner) const {  // index offset of a 0/1 step
    return corner_offset(static_cast<int>(direction_or_corner), 0) +
           nx * corner_offset(static_cast<int>(direction_or_corner), 1) +
           slice * corner_offset(static_cast<int>(direction_or_corner), 2);
  }
};

// Bit d - 1 set: the edge from sample (x, y, z) along direction mask d crosses iso.
std::uint8_t crossings(const ScalarGrid& grid, const Lattice& l, double iso, std::size_t x,
                       std::size_t y, std::size_t z) {
  const std::size_t p = x + l.nx * (y + l.ny * z);
  const float v = grid.values[p];
  if (std::isnan(v)) return 0;
  const bool below = v < iso;
  std::uint8_t mask = 0;
  for (unsigned d = 1; d < 8; ++d) {
    if (x + corner_offset(static_cast<int>(d), 0) >= l.nx ||
        y + corner_offset(static_cast<int>(d), 1) >= l.ny ||
        z + corner_offset(static_cast<int>(d), 2) >= l.nz) {
      continue;
    }
    const float w = grid.values[p + l.step(d)];
    if (!std::isnan(w) && (w < iso) != below)
      mask = static_cast<std::uint8_t>(mask | 1U << (d - 1));
  }
  return mask;
}

struct EdgeVertices {
  std::vector<std::uint8_t> crossing;  // per sample, as crossings()
  std::vector<std::uint32_t> first;    // per sample: the id of its first crossing's vertex

  std::uint32_t id(std::size_t sample, unsigned direction) const {
    const unsigned before = crossing[sample] & ((1U << (direction - 1)) - 1);
    return first[sample] + static_cast<std::uint32_t>(std::popcount(before));
  }
};

EdgeVertices place_vertices(const ScalarGrid& grid, const Lattice& l, double iso,
                            std::vector<Eigen::Vector3f>& vertices) {
  EdgeVertices ev;
  ev.crossing.resize(grid.size());
  ev.first.resize(grid.size());
  std::vector<std::size_t> per_slice(l.nz + 1, 0);
  parallel_for(l.nz, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t z = b; z < e; ++z) {
      std::size_t count = 0;
      for (std::size_t y = 0; y < l.ny; ++y) {
        for (std::size_t x = 0; x < l.nx; ++x) {
          const std::uint8_t m = crossings(grid, l, iso, x, y, z);
          ev.crossing[x + l.nx * (y + l.ny * z)] = m;
          count += static_cast<std::size_t>(std::popcount(m));
        }
      }
      per_slice[z + 1] = count;
    }
  });
  for (std::size_t z = 0; z < l.nz; ++z) per_slice[z + 1] += per_slice[z];
  if (per_slice[l.nz] > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("grid", "the surface has " + std::to_string(per_slice[l.nz]) +
                                      " vertices, more than 32-bit indices address");
  }
  vertices.resize(per_slice[l.nz]);
  parallel_for(l.nz, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t z = b; z < e; ++z) {
      auto next = static_cast<std::uint32_t>(per_slice[z]);
      for (std::size_t p = z * l.slice; p < (z + 1) * l.slice; ++p) {
        ev.first[p] = next;
        const std::size_t x = p % l.nx, y = (p / l.nx) % l.ny;
        const double v = grid.values[p];
        for (unsigned d = 1; d < 8; ++d) {
          if (((ev.crossing[p] >> (d - 1)) & 1U) == 0) continue;
          const double t = (iso - v) / (static_cast<double>(grid.values[p + l.step(d)]) - v);
          const Eigen::Vector3d at(
              static_cast<double>(x) + t * corner_offset(static_cast<int>(d), 0),
              static_cast<double>(y) + t * corner_offset(static_cast<int>(d), 1),
              static_cast<double>(z) + t * corner_offset(static_cast<int>(d), 2));
          vertices[next++] = (grid.origin + grid.voxel_size * at).cast<float>();
        }
      }
    }
  });
  return ev;
}

// The faces of the cubes whose low corner is on sample slice z; true when a tetrahedron was
// skipped for an unknown sample.
bool cube_slice(const ScalarGrid& grid, const Lattice& l, double iso, const EdgeVertices& ev,
                const std::vector<Eigen::Vector3f>& vertices, std::size_t z,
                std::vector<Triangle>& out) {
  const auto& tables = surface::detail::kuhn_tables();
  bool skipped = false;
  for (std::size_t y = 0; y + 1 < l.ny; ++y) {
    for (std::size_t x = 0; x + 1 < l.nx; ++x) {
      const std::size_t base = x + l.nx * (y + l.ny * z);
      unsigned below = 0, unknown = 0;
      for (unsigned c = 0; c < 8; ++c) {
        const float v = grid.values[base + l.step(c)];
        below |= static_cast<unsigned>(v < iso) << c;
        unknown |= static_cast<unsigned>(std::isnan(v)) << c;
      }
      if (unknown == 0 && (below == 0 || below == 255)) continue;
      for (int t = 0; t < 6; ++t) {
        const auto& corners = tables.corners[t];
        unsigned m = 0, u = 0;
        for (int k = 0; k < 4; ++k) {
          m |= ((below >> corners[k]) & 1U) << k;
          u |= (unknown >> corners[k]) & 1U;
        }
        if (u != 0) {
          skipped = true;
          continue;
        }
        const surface::detail::TetCase& piece = tables.cases[t][m];
        if (piece.count == 0) continue;
        std::array<std::uint32_t, 4> v{};
        for (int k = 0; k < piece.count; ++k) {
          const surface::detail::GridEdge& edge = tables.edges[t][piece.edges[k]];
          v[k] = ev.id(base + l.step(edge.corner), edge.direction);
        }
        if (piece.count == 3) {
          out.push_back({v[0], v[1], v[2]});
        } else if ((vertices[v[0]] - vertices[v[2]]).squaredNorm() <=
                   (vertices[v[1]] - vertices[v[3]]).squaredNorm()) {
          out.push_back({v[0], v[1], v[2]});  // the quad split along its shorter diagonal
          out.push_back({v[0], v[2], v[3]});
        } else {
          out.push_back({v[0], v[1], v[3]});
          out.push_back({v[1], v[2], v[3]});
        }
      }
    }
  }
  return skipped;
}

}  // namespace

TriangleMesh marching_cubes(const ScalarGrid& grid, double iso) {
  if (!std::isfinite(iso)) throw InvalidArgument("iso", "must be finite");
  grid.validate();
  TriangleMesh mesh;
  const Lattice l{grid.dims[0], grid.dims[1], grid.dims[2], grid.dims[0] * grid.dims[1]};
  if (l.nx < 2 || l.ny < 2 || l.nz < 2) return mesh;  // no cubes
  const EdgeVertices ev = place_vertices(grid, l, iso, mesh.vertices);

  std::vector<std::vector<Triangle>> slices(l.nz - 1);
  std::vector<std::uint8_t> skipped(l.nz - 1, 0);
  parallel_for(l.nz - 1, 1, [&](std::size_t b, std::size_t e) {
    for (std::size_t z = b; z < e; ++z) {
      skipped[z] = cube_slice(grid, l, iso, ev, mesh.vertices, z, slices[z]);
    }
  });
  std::size_t faces = 0;
  for (const auto& s : slices) faces += s.size();
  mesh.triangles.reserve(faces);
  for (const auto& s : slices) mesh.triangles.insert(mesh.triangles.end(), s.begin(), s.end());
  for (std::uint8_t s : skipped) {
    if (s != 0) {
      drop_unused_vertices(mesh);  // crossed edges whose every tetrahedron had an unknown sample
      break;
    }
  }
  return mesh;
}

}  // namespace cloudforge
