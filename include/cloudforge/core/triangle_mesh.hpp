#pragma once
// Indexed triangle mesh with optional per-vertex normals/colours and per-corner UVs.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/attributes.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge {

using Triangle = std::array<std::uint32_t, 3>;

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Triangle> triangles;              // counter-clockwise seen from outside
  std::vector<Eigen::Vector3f> vertex_normals;  // empty or vertices.size()
  std::vector<Rgb8> vertex_colors;              // empty or vertices.size()
  std::vector<Eigen::Vector2f> triangle_uvs;    // empty or 3 * triangles.size() (one per corner)
  AttributeMap vertex_extra;                    // other named per-vertex fields

  bool empty() const { return vertices.empty(); }
  // Throws InvalidArgument on an index out of range or a mis-sized optional array.
  void validate() const;
  // The vertices (with normals, colours, extra fields) as a point cloud: copied from an lvalue,
  // moved out of an rvalue (std::move(mesh).to_point_cloud(): the mesh's vertex arrays are left
  // empty, its triangles and UVs untouched).
  PointCloud to_point_cloud() const&;
  PointCloud to_point_cloud() &&;
  bool identical_to(const TriangleMesh& other) const;
};

// Removes the vertices no triangle uses, with their normals, colours and extra fields, and
// renumbers the triangles (order kept). Returns, per old vertex, its new index or UINT32_MAX
// when it was dropped, so a caller can compact arrays of its own. O(vertices + triangles).
std::vector<std::uint32_t> drop_unused_vertices(TriangleMesh& mesh);

// Per-vertex normals as the area-weighted mean of incident face normals (NaN for isolated
// vertices).
std::vector<Eigen::Vector3f> estimate_vertex_normals(const TriangleMesh& mesh);

}  // namespace cloudforge
