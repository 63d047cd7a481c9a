#pragma once
// Concatenation of clouds (or meshes) into one.
#include <span>
#include <string>
#include <vector>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

// All points of `clouds` in order, unorganized. An optional array (normals, colours, intensity) or
// extra field is kept only when every input has it (extra fields also need the same type and
// count). The sensor pose and the origin are the first cloud's; points of a cloud with another
// origin are re-expressed relative to it (offset added in double). O(total points).
PointCloud concatenate(std::span<const PointCloud* const> clouds);

struct MergeResult {
  PointCloud cloud;
  std::vector<std::string> notes;  // each array filled in for inputs lacking it, or dropped
};

// All points of `clouds` in order, unorganized, keeping the UNION of their arrays: points of an
// input without an array get NaN (normals, intensity, floating-point fields), 0 (integer
// fields, such as labels) or black (colours), each such fill noted. An extra field whose type or
// count differs between inputs is dropped (noted). The sensor pose is the first cloud's.
// O(total points).
MergeResult merge_clouds(std::span<const PointCloud* const> clouds);

struct MeshMergeResult {
  TriangleMesh mesh;
  std::vector<std::string> notes;
};

// The meshes' vertices merged as merge_clouds() does, triangles re-indexed; per-corner UVs are
// kept when every mesh with triangles has them (else dropped, noted). O(total size).
MeshMergeResult merge_meshes(std::span<const TriangleMesh* const> meshes);

}  // namespace cloudforge
