#pragma once
// What the mesh tests measure: edge use (closed, manifold, consistently wound), areas, volumes,
// and a cube whose faces are fine grids.
#include <cstdint>
#include <map>
#include <tuple>
#include <utility>

#include <Eigen/Geometry>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge::test {

// How many faces use each undirected edge (smaller index first).
inline std::map<std::pair<std::uint32_t, std::uint32_t>, int> edge_uses(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const Triangle& t : m.triangles) {
    for (int c = 0; c < 3; ++c) ++uses[std::minmax(t[c], t[(c + 1) % 3])];
  }
  return uses;
}

// Every edge has exactly two faces, which traverse it in opposite directions.
inline bool closed_and_oriented(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const Triangle& t : m.triangles) {
    for (int c = 0; c < 3; ++c) {
      if (++directed[{t[c], t[(c + 1) % 3]}] > 1) return false;
    }
  }
  for (const auto& [edge, uses] : edge_uses(m)) {
    if (uses != 2) return false;
  }
  return true;
}

inline double surface_area(const TriangleMesh& m) {
  double area = 0;
  for (const Triangle& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>();
    area += 0.5 *
            (m.vertices[t[1]].cast<double>() - a).cross(m.vertices[t[2]].cast<double>() - a).norm();
  }
  return area;
}

// Signed volume enclosed by a closed, outward-wound mesh (divergence theorem).
inline double enclosed_volume(const TriangleMesh& m) {
  double volume = 0;
  for (const Triangle& t : m.triangles) {
    volume += m.vertices[t[0]].cast<double>().dot(
                  m.vertices[t[1]].cast<double>().cross(m.vertices[t[2]].cast<double>())) /
              6;
  }
  return volume;
}

// The cube [-1, 1]^3 with every face an n x n grid of square pairs, vertices shared, wound
// outward: 12 n^2 triangles.
inline TriangleMesh cube_grid(int n) {
  TriangleMesh m;
  std::map<std::tuple<int, int, int>, std::uint32_t> index;
  const auto vertex = [&](int i, int j, int k) {
    const auto key = std::make_tuple(i, j, k);
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    const auto id = static_cast<std::uint32_t>(m.vertices.size());
    const float s = 2.0f / static_cast<float>(n);
    m.vertices.emplace_back(-1 + s * float(i), -1 + s * float(j), -1 + s * float(k));
    index.emplace(key, id);
    return id;
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      for (int u = 0; u < n; ++u) {
        for (int w = 0; w < n; ++w) {
          // Corner (u, w) of the face's grid: axis b = axis + 1 runs with u, c = axis + 2 with w,
          // and e_b x e_c = e_axis, so this order faces +axis.
          const auto at = [&](int du, int dw) {
            int c[3];
            c[axis] = side * n;
            c[(axis + 1) % 3] = u + du;
            c[(axis + 2) % 3] = w + dw;
            return vertex(c[0], c[1], c[2]);
          };
          const std::uint32_t q[4] = {at(0, 0), at(1, 0), at(1, 1), at(0, 1)};
          if (side == 1) {
            m.triangles.push_back({q[0], q[1], q[2]});
            m.triangles.push_back({q[0], q[2], q[3]});
          } else {
            m.triangles.push_back({q[0], q[2], q[1]});
            m.triangles.push_back({q[0], q[3], q[2]});
          }
        }
      }
    }
  }
  return m;
}

}  // namespace cloudforge::test
