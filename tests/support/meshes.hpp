#pragma once
// Analytic triangle meshes for the tests: exact surfaces whose distances, hits and normals are
// known in closed form. Every triangle is counter-clockwise seen from outside.
#include <cstddef>

#include <Eigen/Core>

#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge::test {

// The axis-aligned box [lo, hi] as 12 triangles (two per face).
TriangleMesh box_mesh(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi);

// An icosahedron about the origin with its vertices at `radius`, each face split into four
// `subdivisions` times (20 * 4^subdivisions triangles), new vertices pushed onto the sphere.
TriangleMesh icosphere(int subdivisions, float radius);

// The square [-half, half]^2 in the plane z = 0 (normal +z), as a cells x cells grid of pairs.
TriangleMesh square_grid_mesh(float half, int cells);

}  // namespace cloudforge::test
