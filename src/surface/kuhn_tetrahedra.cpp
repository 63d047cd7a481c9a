// The Kuhn split and its case tables. A face's orientation is decided on the edge midpoints: the
// interpolated vertices of a piece slide along the same edges, which never flips it, so the
// midpoints' orientation is the orientation of every piece of that case.
#include "surface/kuhn_tetrahedra.hpp"

#include <algorithm>
#include <bit>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cloudforge::surface::detail {
namespace {

Eigen::Vector3d corner_position(int corner) {
  return {static_cast<double>(corner_offset(corner, 0)),
          static_cast<double>(corner_offset(corner, 1)),
          static_cast<double>(corner_offset(corner, 2))};
}

struct TetGeometry {
  const KuhnTables& tables;
  int tet;

  Eigen::Vector3d vertex(int k) const { return corner_position(tables.corners[tet][k]); }
  std::uint8_t edge(int a, int b) const {
    if (a > b) std::swap(a, b);
    for (std::uint8_t e = 0; e < 6; ++e) {
      if (tables.edge_corners[tet][e][0] == a && tables.edge_corners[tet][e][1] == b) return e;
    }
    return 0;  // unreachable: every pair of corners is an edge
  }
  Eigen::Vector3d midpoint(std::uint8_t e) const {
    return 0.5 * (vertex(tables.edge_corners[tet][e][0]) + vertex(tables.edge_corners[tet][e][1]));
  }
};

TetCase derive_case(const TetGeometry& g, unsigned below) {
  TetCase out;
  const int n_below = std::popcount(below);
  if (n_below == 0 || n_below == 4) return out;
  // Direction from the corners below iso to those above: faces must point along it.
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  std::array<int, 4> low{}, high{};
  int nl = 0, nh = 0;
  for (int k = 0; k < 4; ++k) {
    if ((below >> k) & 1U) {
      lo += g.vertex(k);
      low[nl++] = k;
    } else {
      hi += g.vertex(k);
      high[nh++] = k;
    }
  }
  const Eigen::Vector3d up = hi / double(nh) - lo / double(nl);
  if (n_below == 2) {
    const int i = low[0], j = low[1], k = high[0], l = high[1];
    std::array<std::uint8_t, 4> q{g.edge(i, k), g.edge(i, l), g.edge(j, l), g.edge(j, k)};
    const Eigen::Vector3d normal =
        (g.midpoint(q[2]) - g.midpoint(q[0])).cross(g.midpoint(q[3]) - g.midpoint(q[1]));
    if (normal.dot(up) < 0) std::swap(q[1], q[3]);
    out.count = 4;
    out.edges = q;
    return out;
  }
  // One corner on its own side: the triangle on its three edges.
  const int lone = n_below == 1 ? low[0] : high[0];
  const std::array<int, 3> rest = n_below == 1 ? std::array<int, 3>{high[0], high[1], high[2]}
                                               : std::array<int, 3>{low[0], low[1], low[2]};
  std::array<std::uint8_t, 4> t{g.edge(lone, rest[0]), g.edge(lone, rest[1]), g.edge(lone, rest[2]),
                                0};
  const Eigen::Vector3d normal =
      (g.midpoint(t[1]) - g.midpoint(t[0])).cross(g.midpoint(t[2]) - g.midpoint(t[0]));
  if (normal.dot(up) < 0) std::swap(t[1], t[2]);
  out.count = 3;
  out.edges = t;
  return out;
}

KuhnTables derive_tables() {
  KuhnTables tables;
  std::array<int, 3> axes{0, 1, 2};
  int tet = 0;
  do {
    auto& c = tables.corners[tet];
    c[0] = 0;
    c[1] = static_cast<std::uint8_t>(1 << axes[0]);
    c[2] = static_cast<std::uint8_t>(c[1] | (1 << axes[1]));
    c[3] = 7;
    int e = 0;
    for (std::uint8_t i = 0; i < 4; ++i) {
      for (auto j = static_cast<std::uint8_t>(i + 1); j < 4; ++j, ++e) {
        tables.edge_corners[tet][e] = {i, j};
        // Corners along the chain are nested bit sets: the edge steps along the added axes.
        tables.edges[tet][e] = {c[i], static_cast<std::uint8_t>(c[i] ^ c[j])};
      }
    }
    const TetGeometry geometry{tables, tet};
    for (unsigned m = 0; m < 16; ++m) tables.cases[tet][m] = derive_case(geometry, m);
    ++tet;
  } while (std::next_permutation(axes.begin(), axes.end()));
  return tables;
}

}  // namespace

const KuhnTables& kuhn_tables() {
  static const KuhnTables tables = derive_tables();
  return tables;
}

}  // namespace cloudforge::surface::detail
