#pragma once
// What the mesh module's algorithms share: input checks, the vertex -> faces index, building the
// output mesh from the faces kept, and carrying per-vertex attributes through merges.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge::mesh::detail {

// Throws InvalidArgument (option `what`) for an index out of range, a mis-sized attribute array,
// a non-finite vertex or, when need_faces, a mesh without triangles.
void check_mesh(const TriangleMesh& mesh, std::string_view what, bool need_faces);

// The faces around each vertex (compressed rows, faces in ascending order).
struct VertexFaces {
  std::vector<std::uint32_t> offsets;  // vertices + 1
  std::vector<std::uint32_t> faces;
  explicit VertexFaces(const TriangleMesh& mesh);
  std::span<const std::uint32_t> of(std::size_t v) const {
    return {faces.data() + offsets[v], offsets[v + 1] - offsets[v]};
  }
};

// A mesh of `faces` (indices into source's vertices) holding only the vertices they use, in
// ascending index order, with their normals, colours and extra fields. When source has UVs and
// source_faces (the source face of each kept face, corners in the same order) is given, the UVs
// come along; otherwise the result has none.
TriangleMesh keep_faces(const TriangleMesh& source, const std::vector<Triangle>& faces,
                        std::span<const std::uint32_t> source_faces = {});

// attributes[into] = (1 - t) * attributes[into] + t * attributes[other] for the normals
// (renormalised), colours (rounded) and extra fields (integers rounded) of `mesh`.
void blend_vertex_attributes(TriangleMesh& mesh, std::uint32_t into, std::uint32_t other, double t);

// The per-vertex attributes of `mesh` averaged over clusters: result vertex c gets the mean of
// the vertices v with cluster[v] == c (normals renormalised). Vertices are left for the caller.
void average_vertex_attributes(const TriangleMesh& mesh, std::span<const std::uint32_t> cluster,
                               std::size_t clusters, TriangleMesh& out);

// Twice the area times the unit normal: (b - a) x (c - a).
inline Eigen::Vector3d area_normal(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& c) {
  return (b - a).cross(c - a);
}

// 4 sqrt(3) area / (sum of squared edge lengths): 1 for an equilateral triangle, 0 for a sliver.
double triangle_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c);

// The edge {u, v} as one sortable key (smaller index in the high half).
inline std::uint64_t edge_key(std::uint32_t u, std::uint32_t v) {
  return u < v ? (std::uint64_t{u} << 32) | v : (std::uint64_t{v} << 32) | u;
}

}  // namespace cloudforge::mesh::detail
