#pragma once
// What the hull and 2.5D Delaunay tests check on a mesh: closedness, winding, random points.
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge::test {

// Directed edge -> uses; a closed, consistently wound mesh has each edge once each way.
inline bool closed_and_consistent(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> use;
  for (const auto& t : m.triangles) {
    for (int e = 0; e < 3; ++e) ++use[{t[e], t[(e + 1) % 3]}];
  }
  for (const auto& [edge, count] : use) {
    if (count != 1) return false;
    const auto back = use.find({edge.second, edge.first});
    if (back == use.end() || back->second != 1) return false;
  }
  return true;
}

// Unnormalised face normal (its length is twice the area), in double.
inline Eigen::Vector3d face_normal(const TriangleMesh& m, const Triangle& t) {
  const Eigen::Vector3d a = m.vertices[t[0]].cast<double>();
  return (m.vertices[t[1]].cast<double>() - a).cross(m.vertices[t[2]].cast<double>() - a);
}

inline Eigen::Vector3d face_centroid(const TriangleMesh& m, const Triangle& t) {
  return (m.vertices[t[0]].cast<double>() + m.vertices[t[1]].cast<double>() +
          m.vertices[t[2]].cast<double>()) /
         3;
}

// n seeded points uniform on the sphere of `radius` about `centre`.
inline std::vector<Eigen::Vector3f> sphere_surface(std::size_t n, double radius,
                                                   const Eigen::Vector3d& centre,
                                                   std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss;
  std::vector<Eigen::Vector3f> out;
  while (out.size() < n) {
    const Eigen::Vector3d d(gauss(rng), gauss(rng), gauss(rng));
    if (d.norm() < 1e-6) continue;
    out.push_back((centre + radius * d.normalized()).cast<float>());
  }
  return out;
}

}  // namespace cloudforge::test
