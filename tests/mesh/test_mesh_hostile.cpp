// What the hostile review of `cloudforge mesh` found: a mesh whose every face repeats a corner
// (simplification crashed), a merge distance below the coordinates' float spacing (cleaning
// hung in the voxel grid).
#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/mesh/clean.hpp"
#include "cloudforge/mesh/simplify_quadric.hpp"
#include "support/meshes.hpp"

namespace cloudforge {
namespace {

TEST(MeshHostile, OnlyDegenerateFacesIsAnErrorNotACrash) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 0, 0}, {1, 1, 2}};
  EXPECT_THROW(simplify_quadric(m, {.target_faces = 1}), InvalidArgument);
}

TEST(MeshHostile, AMergeDistanceBelowFloatSpacingMergesOnlyEqualPositions) {
  TriangleMesh sphere = test::icosphere(3, 1.0f);
  sphere.vertices.push_back(sphere.vertices[5]);  // an exact duplicate, unreferenced
  sphere.triangles[0][0] = static_cast<std::uint32_t>(sphere.vertices.size() - 1);
  const CleanMeshResult r = clean_mesh(sphere, {.merge_distance = 1e-12});  // returns promptly
  EXPECT_EQ(r.merged_vertices, 1u);
  EXPECT_EQ(r.mesh.vertices.size(), sphere.vertices.size() - 1);
}

}  // namespace
}  // namespace cloudforge
