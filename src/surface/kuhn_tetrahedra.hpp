#pragma once
// The Kuhn (Freudenthal) split of the unit cube into six tetrahedra and, for each tetrahedron
// and each of the 16 above/below patterns of its corners, the faces of its iso-surface piece.
// Derived at first use from the tetrahedra's geometry (kuhn_tetrahedra.cpp), not typed in.
#include <array>
#include <cstdint>

namespace cloudforge::surface::detail {

// Cube corner c is at (c & 1, (c >> 1) & 1, (c >> 2) & 1).
inline constexpr int corner_offset(int corner, int axis) {
  return (corner >> axis) & 1;
}

// An edge of the tetrahedral grid inside one cube: from corner `corner` along direction mask
// `direction` (1..7: the axes it steps along, bit 0 x); its far end is corner | direction.
struct GridEdge {
  std::uint8_t corner = 0;
  std::uint8_t direction = 0;
};

// The iso-surface piece of one tetrahedron for one pattern: 0 edges (none), 3 (a triangle) or
// 4 (a quad, in cyclic order). Either way the order is counter-clockwise seen from above iso.
struct TetCase {
  std::uint8_t count = 0;
  std::array<std::uint8_t, 4> edges{};  // indices into KuhnTables::edges[tet]
};

struct KuhnTables {
  // Tetrahedron t's corners 0 = v0 < v1 < v2 < v3 = 7, each adding one axis to the previous.
  std::array<std::array<std::uint8_t, 4>, 6> corners{};
  // Its six edges, as corner pairs (i < j) and as grid edges.
  std::array<std::array<std::array<std::uint8_t, 2>, 6>, 6> edge_corners{};
  std::array<std::array<GridEdge, 6>, 6> edges{};
  // cases[t][m]: bit k of m set = tetrahedron corner k is below iso.
  std::array<std::array<TetCase, 16>, 6> cases{};
};

const KuhnTables& kuhn_tables();

}  // namespace cloudforge::surface::detail
