#pragma once
// Face and vertex normals of a triangle mesh, area-weighted.
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge {

// The unit normal of each face by its winding (counter-clockwise = towards the viewer); NaN for
// faces without area. Throws InvalidArgument for an index out of range.
std::vector<Eigen::Vector3f> estimate_face_normals(const TriangleMesh& mesh);

// The area of each face (square metres). Throws InvalidArgument for an index out of range.
std::vector<double> face_areas(const TriangleMesh& mesh);

// Stores estimate_vertex_normals (the area-weighted mean of the faces around each vertex; NaN
// for vertices without a face of non-zero area) as mesh.vertex_normals and returns them. Throws
// InvalidArgument for an index out of range.
const std::vector<Eigen::Vector3f>& add_vertex_normals(TriangleMesh& mesh);

}  // namespace cloudforge
